"""Accessors against hand-computed values at keyframes."""

import mujoco
import pytest

from hopper_envs._assets import load_model
from hopper_envs.physics import TailedHopperPhysics


@pytest.fixture
def physics():
    model = load_model("tailed_hopper/scene.xml")
    data = mujoco.MjData(model)
    return TailedHopperPhysics(model, data)


def _at(physics, key):
    m, d = physics.model, physics.data
    mujoco.mj_resetDataKeyframe(m, d, m.key(key).id)
    mujoco.mj_forward(m, d)
    return physics


def test_heights_at_keyframes(physics):
    p = _at(physics, "drop")
    assert p.torso_height() == pytest.approx(0.08)
    assert p.leg_deflection() == 0.0
    assert not p.foot_in_contact()
    # foot bottom is at the ground when the torso is at its touchdown height (0)
    foot_bottom = p.data.site("foot").xpos[2] - p.model.geom("foot").size[0]
    assert foot_bottom == pytest.approx(0.08, abs=1e-9)
    p = _at(physics, "stand")
    assert p.standing_height() == pytest.approx(-0.0043)
    assert p.torso_height() == pytest.approx(p.standing_height())


def test_masses_and_lengths(physics):
    assert physics.total_mass() == pytest.approx(2.376)
    assert physics.sprung_mass() == pytest.approx(2.376 - 0.006)
    assert physics.tail_mass() == pytest.approx(0.35)
    assert physics.tail_length() == pytest.approx(0.30)
    assert physics.actuator_limit("tail") == 10.0


def test_energy_apex_estimate_is_exact_in_flight(physics):
    p = _at(physics, "drop")
    p.data.qvel[p.model.joint("rootz").dofadr[0]] = 1.2  # m/s upwards
    assert p.energy_apex_estimate() == pytest.approx(0.08 + 1.2**2 / (2 * 9.81))


def test_locked_joints_read_zero():
    model = load_model("tailed_hopper/scene.xml", ["rootx", "rooty", "hip", "tail_slide"])
    p = TailedHopperPhysics(model, mujoco.MjData(model))
    assert not p.has_joint("rooty") and p.body_pitch() == 0.0 and p.hip_angle() == 0.0
