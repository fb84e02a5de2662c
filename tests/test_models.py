"""MJCF models: compile, step cleanly, named elements, pinned sizes, physical parameters."""

import mujoco
import numpy as np
import pytest
from scipy.stats import qmc

from hopper_envs._assets import assets_root, load_model, model_path
from hopper_envs.physics import TailedHopperPhysics

SCENES = sorted(p.relative_to(assets_root()).as_posix() for p in assets_root().glob("*/scene.xml"))


@pytest.mark.parametrize("scene", SCENES)
def test_scene_steps_one_second_under_noise_without_warnings(scene):
    model = load_model(scene)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    noise = qmc.Halton(d=max(1, model.nu), seed=0).random(int(1.0 / model.opt.timestep))
    lo, hi = model.actuator_ctrlrange.T
    for u in noise:
        data.ctrl[:] = lo + (hi - lo) * u[: model.nu]
        mujoco.mj_step(model, data)
    assert all(w.number == 0 for w in data.warning), [w.number for w in data.warning]
    assert np.isfinite(data.qpos).all()


@pytest.mark.parametrize("scene", SCENES)
def test_every_element_is_named(scene):
    model = load_model(scene)
    for kind, count in [(mujoco.mjtObj.mjOBJ_BODY, model.nbody),
                        (mujoco.mjtObj.mjOBJ_JOINT, model.njnt),
                        (mujoco.mjtObj.mjOBJ_GEOM, model.ngeom),
                        (mujoco.mjtObj.mjOBJ_SITE, model.nsite),
                        (mujoco.mjtObj.mjOBJ_ACTUATOR, model.nu),
                        (mujoco.mjtObj.mjOBJ_SENSOR, model.nsensor),
                        (mujoco.mjtObj.mjOBJ_CAMERA, model.ncam)]:
        start = 1 if kind == mujoco.mjtObj.mjOBJ_BODY else 0  # the world body
        for i in range(start, count):
            assert mujoco.mj_id2name(model, kind, i), f"unnamed {kind.name} {i} in {scene}"
    assert model.ncam >= 2


def test_tailed_hopper_sizes_are_pinned():
    model = load_model("tailed_hopper/scene.xml")
    assert (model.nq, model.nv, model.nu, model.nsensor, model.nkey) == (7, 7, 3, 4, 3)
    names = [model.joint(i).name for i in range(model.njnt)]
    assert names == ["rootx", "rootz", "rooty", "hip", "leg", "tail", "tail_slide"]
    assert [model.actuator(i).name for i in range(model.nu)] == ["hip", "tail", "tail_slide"]


def test_locking_joints_removes_them_and_their_actuators_and_keeps_keyframes():
    full = load_model("tailed_hopper/scene.xml")
    model = load_model("tailed_hopper/scene.xml", ["rootx", "rooty", "hip", "tail_slide"])
    assert [model.joint(i).name for i in range(model.njnt)] == ["rootz", "leg", "tail"]
    assert [model.actuator(i).name for i in range(model.nu)] == ["tail"]
    for key in ("stand", "drop"):
        full_q = dict(zip([full.joint(i).name for i in range(full.njnt)], full.key(key).qpos))
        np.testing.assert_array_equal(model.key(key).qpos,
                                      [full_q[n] for n in ("rootz", "leg", "tail")])
    with pytest.raises(ValueError, match="locked_joints"):
        load_model("tailed_hopper/scene.xml", ["no_such_joint"])


def test_missing_model_file_names_the_argument():
    with pytest.raises(FileNotFoundError, match="xml_file='nope/scene.xml'"):
        model_path("nope/scene.xml")


def test_tailed_hopper_parameters_match_the_readme_sources():
    model = load_model("tailed_hopper/scene.xml")
    p = TailedHopperPhysics(model, mujoco.MjData(model))
    assert p.leg_stiffness() == 6000.0  # seed sec. 6: two legs of 3000 N/m
    assert 0.02 <= p.leg_compression_limit() <= 0.04  # seed sec. 6: 0.02-0.04 m
    # Penn Jerboa: tail inertia above 50 % of the body's, leg inertia below 2 %.
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    torso = model.body("torso").id
    body_inertia = model.body_inertia[torso][1]
    hip = data.xpos[torso]
    pivot = data.xpos[model.body("tail").id]

    def inertia_about(point, bodies):
        total = 0.0
        for name in bodies:
            b = model.body(name).id
            r = data.xipos[b] - point
            total += model.body_inertia[b][1] + model.body_mass[b] * (r[0] ** 2 + r[2] ** 2)
        return total

    assert inertia_about(pivot, ["tail", "tail_mass"]) > 0.5 * body_inertia
    assert inertia_about(hip, ["leg", "foot"]) < 0.02 * body_inertia


def test_stand_keyframe_is_a_static_equilibrium():
    model = load_model("tailed_hopper/scene.xml", ["rootx", "rooty", "hip", "tail_slide", "tail"])
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("stand").id)
    z0 = data.qpos[model.joint("rootz").qposadr[0]]
    for _ in range(int(0.5 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    assert abs(data.qpos[model.joint("rootz").qposadr[0]] - z0) < 1e-4  # m
    assert abs(data.qpos[model.joint("leg").qposadr[0]] - model.key("stand").qpos[1]) < 1e-4


@pytest.mark.parametrize("scene", SCENES)
def test_every_model_keeps_the_analytic_models_gravity(scene):
    """The analytic models (``hopper_envs.analytic.GRAVITY``) assume MuJoCo's default
    gravity; every env and accessor reads the model's own through ``gravity()``."""
    from hopper_envs.analytic import GRAVITY
    from hopper_envs.physics import RabbitPhysics, Tail3DPhysics

    model = load_model(scene)
    np.testing.assert_array_equal(model.opt.gravity, [0.0, 0.0, -GRAVITY])
    physics = {"tailed_hopper": TailedHopperPhysics, "tail3d": Tail3DPhysics,
               "rabbit": RabbitPhysics}[scene.split("/")[0]]
    assert physics(model, mujoco.MjData(model)).gravity() == GRAVITY
