"""Observations from named fields: ``ObservationLayout`` and every env's layout."""

import math
import re

import gymnasium as gym
import numpy as np
import pytest

import hopper_envs
from hopper_envs.envs.base import ObservationLayout, ObsField

LAYOUT = ObservationLayout(
    ("height", "m"), ObsField("joints", ("rad", "m"), ("hip", "slide")), ("flag", "0/1"),
    ObsField("rates", "rad/s", ("hip_rate", "slide_rate")), ("command", "m/s"))


def test_a_layout_gives_structure_index_units_and_size_in_declared_order():
    assert LAYOUT.names == ("height", "hip", "slide", "flag", "hip_rate", "slide_rate",
                            "command")
    assert LAYOUT.index == {name: i for i, name in enumerate(LAYOUT.names)}
    assert list(LAYOUT.index) == list(LAYOUT.names)
    # Gymnasium v5's observation_structure: each field's size, in order
    assert LAYOUT.structure == {"height": 1, "joints": 2, "flag": 1, "rates": 2, "command": 1}
    assert list(LAYOUT.structure) == [f.name for f in LAYOUT.fields]
    assert sum(LAYOUT.structure.values()) == len(LAYOUT)
    assert LAYOUT.units == {"height": "m", "hip": "rad", "slide": "m", "flag": "0/1",
                            "hip_rate": "rad/s", "slide_rate": "rad/s", "command": "m/s"}
    assert len(LAYOUT) == 7


def test_building_by_name_equals_the_positional_array():
    values = {"height": 0.1, "joints": [0.2, -0.3], "flag": 1.0, "rates": [4.0, 5.5],
              "command": 0.7}
    positional = np.array([0.1, 0.2, -0.3, 1.0, 4.0, 5.5, 0.7])
    for order in (list(values), list(reversed(values))):  # keyword order does not matter
        obs = LAYOUT.build(**{k: values[k] for k in order})
        assert obs.dtype == np.float64 and obs.shape == (len(LAYOUT),)
        np.testing.assert_array_equal(obs, positional)
    # every entry sits at its index
    obs = LAYOUT.build(**values)
    assert obs[LAYOUT.index["slide"]] == -0.3 and obs[LAYOUT.index["command"]] == 0.7
    # numpy vectors give the same bits as lists
    same = LAYOUT.build(**{**values, "joints": np.array([0.2, -0.3]), "rates": (4.0, 5.5)})
    assert same.tobytes() == obs.tobytes()


def test_a_missing_or_unknown_field_is_an_error():
    with pytest.raises(TypeError, match="command"):
        LAYOUT.build(height=0.1, joints=[0, 0], flag=0.0, rates=[0, 0])
    with pytest.raises(TypeError, match="extra"):
        LAYOUT.build(height=0.1, joints=[0, 0], flag=0.0, rates=[0, 0], command=0, extra=1)


def test_a_layout_gives_the_indices_of_named_fields_in_the_order_named():
    assert LAYOUT.indices("rates", "height") == (4, 5, 0)
    assert LAYOUT.indices("joints") == (LAYOUT.index["hip"], LAYOUT.index["slide"])
    assert LAYOUT.indices() == ()
    # entries are not fields; the error lists the fields
    with pytest.raises(ValueError, match="no observation field 'hip', 'speed'; fields: "
                                         "height, joints, flag, rates, command"):
        LAYOUT.indices("height", "hip", "speed")


@pytest.mark.parametrize("fields, match", [
    ((("a", "m"), ("a", "m")), "repeat"),
    ((("a", "m"), ObsField("v", "m", ("a", "b"))), "repeat"),
    ((ObsField("v", ("m", "s"), ("x", "y", "z")),), "units"),
    ((("not valid", "m"),), "identifier"),
])
def test_bad_layouts_fail_at_declaration(fields, match):
    with pytest.raises(ValueError, match=match):
        ObservationLayout(*fields)


def _covered_rows(doc: str) -> list[int]:
    """The observation indices the docstring's Observation Space table lists."""
    section = doc.split("## Observation Space", 1)[1].split("\n    ## ", 1)[0]
    rows = []
    for cell in re.findall(r"^\s*\|\s*(\d+(?:-\d+)?)\s*\|", section, flags=re.M):
        low, _, high = cell.partition("-")
        rows.extend(range(int(low), int(high or low) + 1))
    return rows


@pytest.mark.parametrize("env_id", hopper_envs.ENV_IDS)
def test_every_env_builds_its_observation_from_its_layout(env_id):
    env = gym.make(env_id)
    u = env.unwrapped
    layout = type(u).observation_layout
    assert u.observation_structure is layout.structure
    assert u.observation_index is layout.index
    assert sum(u.observation_structure.values()) == env.observation_space.shape[0]
    assert env.observation_space.shape == (len(layout),)
    assert all(layout.units[name] for name in layout.names)
    doc = next(c.__doc__ for c in type(u).__mro__
               if "## Observation Space" in (c.__doc__ or ""))
    assert _covered_rows(doc) == list(range(len(layout)))  # the docs' table covers it
    obs, _ = env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(30):
        obs, *_ = env.step(rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
    np.testing.assert_array_equal(obs, u.observe())
    # named entries hold the named quantities
    idx = u.observation_index
    expected = NAMED[env_id.split("/")[1].split("-")[0]](u)
    for name, value in expected.items():
        assert obs[idx[name]] == value, name
    env.close()


def _hopper(u):
    p = u.physics
    return {"torso_height": p.torso_height(), "torso_z_velocity": p.torso_z_velocity(),
            "leg_deflection": p.leg_deflection(), "leg_rate": p.leg_rate(),
            "tail_angle": p.tail_angle(), "tail_rate": p.tail_rate(),
            "foot_contact": float(p.foot_in_contact())}


def _planar(u):
    p = u.physics
    return {**_hopper(u), "body_pitch": p.body_pitch(), "body_pitch_rate": p.body_pitch_rate(),
            "hip_angle": p.hip_angle(), "hip_rate": p.hip_rate()}


NAMED = {
    "VerticalHop": lambda u: {**_hopper(u), "apex_estimate": u.apex_estimate(),
                              "target_height": u.target_height},
    "ForwardHop": lambda u: {**_planar(u), "stance_duration": u.stance_estimate,
                             "target_speed": u.target_speed},
    "FrontFlip": lambda u: {**_planar(u), "forward_velocity": u.physics.torso_x_velocity(),
                            "tail_retraction": u.physics.tail_retraction(),
                            "flip_angle": u.flip.flight_rotation,
                            "apex_estimate": u.apex_estimate()},
    "TailReorient3D": lambda u: {
        **{f"body_rotation_{i}{j}": u.physics.body_rotation()[i, j] for i in range(3)
           for j in range(3)},
        **dict(zip(("tail_pitch", "tail_yaw", "tail_ext"), u.physics.tail_state())),
        **dict(zip(("attitude_error_x", "attitude_error_y", "attitude_error_z"),
                   u.attitude_error_vector)),
        "time_left": u.time_left},
    "BipedWalkHZD": lambda u: {
        **dict(zip(("hip1", "knee1", "hip2", "knee2"), u.physics.joint_angles())),
        "knee2_rate": u.physics.joint_rates()[3], "torso_pitch": u.physics.torso_pitch(),
        "hip_height": u.physics.hip_height(), "stance_leg": float(u.stance_leg),
        "target_speed": u.target_speed},
}
NAMED["BipedWalkHZDPerturbed"] = NAMED["BipedWalkHZD"]


def test_the_layouts_units_are_si_or_flags():
    known = {"m", "m/s", "rad", "rad/s", "s", "1", "0/1"}
    for env_id in hopper_envs.ENV_IDS:
        layout = type(gym.make(env_id).unwrapped).observation_layout
        assert set(layout.units.values()) <= known, env_id
        assert not any(math.isnan(v) for v in gym.make(env_id).reset(seed=1)[0])
