"""ForwardHop-v0 beyond the generic battery: Raibert stepping, speed, flight momentum, DR."""

import dataclasses

import gymnasium as gym
import mujoco
import numpy as np
import pytest

from hopper_envs.baselines.raibert import RaibertController, RaibertGains
from hopper_envs.envs.forward_hop import episode_metrics as forward_hop

ENV = "hopper_envs/ForwardHop-v0"
KEYS = ("target_speed", "x_position", "time", "body_pitch", "hop_count", "forward_speed")


def test_foot_placement_with_zero_speed_gain_is_the_neutral_point():
    env = gym.make(ENV)
    gains = dataclasses.replace(RaibertGains(), k_r=0.0, k_ri=0.0)
    c = RaibertController(env.unwrapped, gains)
    for x_dot, stance in ((0.5, 0.06), (1.0, 0.07), (-0.3, 0.065)):
        assert c.foot_placement(x_dot, 0.8, stance) == pytest.approx(x_dot * stance / 2)


def test_commanded_touchdown_placement_is_reached():
    """With k_r = 0, the foot lands where the controller commanded: x_dot T_s / 2 ahead of
    the centre of mass, within 5 mm."""
    env = gym.make(ENV)
    u = env.unwrapped
    gains = dataclasses.replace(RaibertGains(), k_r=0.0, k_ri=0.0)
    c = RaibertController(u, gains)
    env.reset(seed=3, options={"target_speed": 0.5})
    c.reset()
    errors = []
    commanded = None
    for _ in range(2000):
        if u.hops.phase == "flight":
            p = u.physics
            commanded = c.foot_placement(p.com_velocity()[0], 0.5, u.stance_estimate)
        *_, terminated, _, info = env.step(c.act(u))
        if u.hops.touchdown_event and commanded is not None:
            foot = u.data.site("foot").xpos[0]
            com = u.data.subtree_com[u.model.body("torso").id][0]
            errors.append(foot - com - commanded)
        if terminated:
            break
    assert len(errors) >= 5
    assert np.max(np.abs(errors[2:])) < 0.005, errors


def _baseline_episode(speed, seed, steps=5000):
    env = gym.make(ENV)
    u = env.unwrapped
    c = RaibertController(u)
    env.reset(seed=seed, options={"target_speed": speed})
    c.reset()
    records, terminated, truncated = [], False, False
    while not (terminated or truncated) and len(records) < steps:
        _, _, terminated, truncated, info = env.step(c.act(u))
        records.append({k: info[k] for k in KEYS})
    return records, terminated


@pytest.mark.parametrize("speed", [0.0, 0.5, 1.0])
def test_baseline_speed_converges_to_the_command_from_rest(speed):
    records, terminated = _baseline_episode(speed, seed=31)
    metrics = forward_hop(records, not terminated)
    assert not terminated
    assert metrics["speed_error_mps"] <= 0.1, metrics
    # upright: the body rocks about +-0.3 rad within each hop (RMS about 0.2 rad), well
    # inside the 0.8 rad fall limit; a drifting attitude would exceed this
    assert metrics["pitch_rms_rad"] < 0.3, metrics


def test_flight_angular_momentum_about_the_com_is_conserved_with_zero_torques():
    env = gym.make(ENV)
    u = env.unwrapped
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    m, d = u.model, u.data
    d.qpos[m.joint("rootz").qposadr[0]] = 0.5  # high in the air: no contact in 0.2 s
    d.qvel[:] = rng.uniform(-2, 2, m.nv)
    mujoco.mj_forward(m, d)
    torso = m.body("torso").id

    def angular_momentum():
        mujoco.mj_subtreeVel(m, d)
        return d.subtree_angmom[torso][1]

    start = angular_momentum()
    assert abs(start) > 1e-3  # the test moves something
    for _ in range(100):  # 0.2 s of flight
        env.step(np.zeros(2, np.float32))
        assert u.hops.phase == "flight"
        assert angular_momentum() == pytest.approx(start, rel=1e-3, abs=1e-6)


def test_domain_randomisation_draws_around_the_nominal_and_reports_it():
    env = gym.make(ENV, leg_stiffness_scale_range=(0.8, 1.2), body_mass_scale_range=(0.9, 1.1),
                   tail_mass_scale_range=(0.8, 1.2), friction_range=(0.6, 1.0))
    u = env.unwrapped
    seen = []
    for seed in range(8):
        _, info = env.reset(seed=seed)
        k = u.model.jnt_stiffness[u.model.joint("leg").id]
        assert info["dr_leg_stiffness"] == pytest.approx(k)
        assert 0.8 * 6000 <= k <= 1.2 * 6000
        assert 0.6 <= info["dr_friction"] <= 1.0
        assert u.physics.leg_stiffness() == pytest.approx(k)  # accessor constants refreshed
        seen.append(k)
    assert len(set(seen)) == 8  # fresh draws, around the nominal (never compounding)
    _, info = env.reset(seed=0)
    assert info["dr_leg_stiffness"] == seen[0]


def test_without_randomisation_the_model_stays_nominal():
    env = gym.make(ENV)
    _, info = env.reset(seed=0)
    assert (info["dr_leg_stiffness"], info["dr_body_mass"], info["dr_tail_mass"]) == \
        (6000.0, 2.0, 0.35)


@pytest.mark.parametrize("kwargs", [{"leg_stiffness_scale_range": (1.2, 0.8)},
                                    {"friction_range": (-1.0, 1.0)},
                                    {"body_mass_scale_range": "heavy"}])
def test_bad_randomisation_ranges_name_the_argument(kwargs):
    (name,) = kwargs
    with pytest.raises(ValueError, match=name):
        gym.make(ENV, **kwargs)


def test_falling_over_terminates():
    env = gym.make(ENV)
    u = env.unwrapped
    env.reset(seed=0)
    u.data.qpos[u.model.joint("rooty").qposadr[0]] = 1.2  # rad, beyond fall_pitch
    mujoco.mj_forward(u.model, u.data)
    _, _, terminated, _, info = env.step(np.zeros(2, np.float32))
    assert terminated and info["fallen"] and info["reward_alive"] == 0.0


def test_randomised_episodes_start_from_the_keyframe():
    """Applying a draw recomputes MuJoCo's constants without moving the state."""
    nominal = gym.make(ENV).unwrapped
    randomised = gym.make(ENV, leg_stiffness_scale_range=(0.8, 1.2),
                          body_mass_scale_range=(0.9, 1.1)).unwrapped
    obs_nominal, _ = nominal.reset(seed=3)
    obs_randomised, info = randomised.reset(seed=3)
    assert info["dr_leg_stiffness"] != 6000.0
    height = nominal.observation_index["torso_height"]
    assert abs(obs_randomised[height] - obs_nominal[height]) < 0.03
    assert obs_randomised[height] > 0.05  # the drop keyframe, 0.08 m up, plus noise


def test_fall_penalty_is_paid_once_on_the_fall_and_in_the_vector_env():
    import numpy as np

    kwargs = {"fall_penalty": 100.0}
    env = gym.make("hopper_envs/ForwardHop-v0", **kwargs)
    venv = gym.make_vec("hopper_envs/ForwardHop-v0", num_envs=2, **kwargs)
    env.reset(seed=3)
    venv.reset(seed=3)
    action = np.full(env.action_space.shape, 1.0, dtype=np.float32)  # full hip torque: falls
    for step in range(2000):
        _, reward, terminated, truncated, info = env.step(action)
        _, vreward, vterm, _, vinfo = venv.step(np.stack([action] * 2))
        assert vreward[0] == reward and vinfo["reward_fall"][0] == info["reward_fall"]
        if terminated:
            break
        assert info["reward_fall"] == 0.0
    assert terminated and info["fallen"] and info["reward_fall"] == -100.0
    assert reward == sum(v for k, v in info.items() if k.startswith("reward_"))
    with pytest.raises(ValueError, match="fall_penalty"):
        gym.make("hopper_envs/ForwardHop-v0", fall_penalty=-1.0)
