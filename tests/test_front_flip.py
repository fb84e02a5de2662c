"""FrontFlip-v0: flight mechanics of the flip (sec. 8-9), the flip bookkeeping, the
baseline's promise. The generic battery in test_envs.py covers the env's surface."""

import math

import gymnasium as gym
import mujoco
import numpy as np
import pytest

from hopper_envs._assets import load_model
from hopper_envs.analytic import flip as flip_math
from hopper_envs.envs.flip_tracker import OFF, PENDING, TWO_PI, UPRIGHT, FlipTracker
from hopper_envs.physics.tailed_hopper import TailedHopperPhysics

ENV = "hopper_envs/FrontFlip-v0"


def _airborne(locked=(), seed=0, spin=8.0):
    """The full model high in the air, spinning at ``spin`` rad/s, joints moving."""
    model = load_model("tailed_hopper/scene.xml", locked)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("stand").id)
    physics = TailedHopperPhysics(model, data)
    data.qpos[model.jnt_qposadr[model.joint("rootz").id]] = 1.0
    rng = np.random.default_rng(seed)
    data.qvel[:] = rng.uniform(-1.0, 1.0, model.nv)
    data.qvel[model.jnt_dofadr[model.joint("rooty").id]] = spin
    mujoco.mj_forward(model, data)
    return model, data, physics


def test_flight_angular_momentum_about_the_com_is_conserved_with_zero_torques():
    model, data, physics = _airborne()
    before = physics.pitch_angular_momentum()
    assert abs(before) > 0.05
    for _ in range(int(0.2 / model.opt.timestep)):  # 0.2 s: the joints hit limits, damp
        mujoco.mj_step(model, data)
        assert not physics.foot_in_contact()
    assert physics.pitch_angular_momentum() == pytest.approx(before, rel=1e-3)


def test_retracting_the_tail_in_flight_speeds_the_rotation_by_the_inertia_ratio():
    # hip and tail held rigid (the 6 g foot on its spring barely moves): the slide moves
    model, data, physics = _airborne(locked=("hip", "tail"), spin=6.0)
    data.qvel[:] = 0.0
    data.qvel[model.jnt_dofadr[model.joint("rooty").id]] = 6.0
    mujoco.mj_forward(model, data)
    rate_before, inertia_stance = physics.body_pitch_rate(), physics.pitch_inertia()
    data.ctrl[model.actuator("tail_slide").id] = 60.0  # full retraction force
    for _ in range(int(0.15 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    assert physics.tail_retraction() == pytest.approx(0.2, abs=2e-3)
    assert abs(physics.tail_retraction_rate()) < 1e-2
    inertia_flight = physics.pitch_inertia()
    predicted = rate_before / flip_math.takeoff_rate(1.0, inertia_stance, inertia_flight)
    assert physics.body_pitch_rate() == pytest.approx(predicted, rel=0.02)
    assert inertia_flight / inertia_stance < 0.5  # the sizing of the model README


def test_pitch_inertia_is_the_com_inertia_of_the_mass_matrix():
    """Cross-check of the Schur-complement formula against the bodies' own inertias."""
    model, data, physics = _airborne(locked=("hip", "tail"))
    com = data.subtree_com[model.body("torso").id]
    total = 0.0
    for b in range(1, model.nbody):
        offset = data.xipos[b] - com
        rotation = data.ximat[b].reshape(3, 3)
        inertia = rotation @ np.diag(model.body_inertia[b]) @ rotation.T
        total += inertia[1, 1] + model.body_mass[b] * (offset[0] ** 2 + offset[2] ** 2)
    assert physics.pitch_inertia() == pytest.approx(total, rel=1e-9)


def test_the_model_is_sized_for_the_flip():
    """Eq. (78)-(79), (106)-(109) corrected, (75): the hip's 20 N m covers the thrust torque
    with retraction but not without; the spring absorbs the flip hop's landing."""
    env = gym.make(ENV).unwrapped
    from hopper_envs.baselines.flip import FlipController, FlipGains

    controller = FlipController(env)
    sizing = controller.plan(FlipGains().flip_height)
    hip = env.physics.actuator_limit("hip")
    assert sizing.torque < 0.8 * hip < hip < sizing.torque_without_retraction
    assert sizing.takeoff_rate < sizing.flight_rate  # (106): slower before take-off
    p = env.physics
    assert flip_math.max_hop_height(p.sprung_mass(), p.leg_stiffness(),
                                    p.leg_compression_limit()) > 1.5 * FlipGains().flip_height
    assert flip_math.flight_time(0.1) == pytest.approx(2 * math.sqrt(2 * 0.1 / 9.81))


def test_one_full_rotation_is_counted_once_across_the_wrap():
    tracker = FlipTracker()
    tracker.start(0.0, in_flight=False)
    tracker.update(0.0, 0.0, in_flight=True, apex_event=False)  # lift-off
    pitches = np.linspace(0.0, TWO_PI + 0.05, 200)
    wrapped = np.angle(np.exp(1j * pitches))  # what an orientation-derived angle reads
    assert np.abs(np.diff(wrapped)).max() > 6.0  # it jumps at +-pi
    gained = sum(tracker.update(p, 20.0, True, False) for p in pitches)
    assert gained == pytest.approx(TWO_PI)  # the ratchet pays one turn, capped
    tracker.update(TWO_PI + 0.05, 0.0, in_flight=False, apex_event=False)  # touchdown
    assert tracker.landing_event and tracker.landing_state == UPRIGHT
    assert tracker.landing_error == pytest.approx(0.05)
    tracker.update(TWO_PI + 0.05, 0.0, in_flight=False, apex_event=False)
    assert not tracker.landing_event  # counted once
    for _ in range(3):
        assert not tracker.success
        tracker.update(TWO_PI, 0.0, in_flight=True, apex_event=True)
    assert tracker.success and tracker.max_rotation == pytest.approx(TWO_PI + 0.05)


def test_rocking_earns_no_rotation_and_short_or_crooked_flights_are_not_flips():
    tracker = FlipTracker()
    tracker.start(0.0, in_flight=True)
    gained = 0.0
    for _ in range(10):  # +0.3 rad in flight, back in stance
        gained += tracker.update(0.3, 5.0, True, False)
        gained += tracker.update(0.0, -5.0, False, False)
    assert gained == pytest.approx(0.3) and tracker.landing_state == PENDING
    tracker.update(0.0, 0.0, True, False)
    tracker.update(TWO_PI - 0.5, 0.0, True, False)
    tracker.update(TWO_PI - 0.5, 0.0, False, False)
    assert tracker.landing_state == PENDING  # 2 pi - 0.5 is not a flip
    tracker.update(TWO_PI - 0.5, 0.0, True, False)  # lift off 0.5 rad short of upright
    tracker.update(2 * TWO_PI - 0.5, 0.0, True, False)  # a full turn in this flight
    tracker.update(2 * TWO_PI - 0.5, 0.0, False, False)  # ... landing 0.5 rad off
    assert tracker.landing_state == OFF and not tracker.success


def test_no_attitude_limit_in_the_air_but_in_stance():
    env = gym.make(ENV).unwrapped
    env.reset(seed=0)
    data, model = env.data, env.model
    rooty = model.jnt_qposadr[model.joint("rooty").id]
    data.qpos[model.jnt_qposadr[model.joint("rootz").id]] = 0.5
    data.qpos[rooty] = math.pi  # upside down, high in the air
    mujoco.mj_forward(model, data)
    *_, terminated, _, info = env.step(np.zeros(3, np.float32))
    assert not terminated and not info["fallen"]
    assert abs(info["upright_error"]) == pytest.approx(math.pi, abs=0.05)
    env.reset(seed=0)
    hip = model.jnt_qposadr[model.joint("hip").id]
    for _ in range(60):  # land on a vertical leg with the body pitched by 0.85 rad
        data.qpos[rooty], data.qpos[hip] = 0.85, -0.85
        data.qvel[model.jnt_dofadr[model.joint("rooty").id]] = 0.0
        *_, terminated, _, info = env.step(np.zeros(3, np.float32))
        if terminated:
            break
    assert terminated and info["fallen"] and info["phase"] != "flight"


def test_cumulative_pitch_in_the_observation_never_jumps():
    from hopper_envs.baselines.flip import FlipController

    env = gym.make(ENV).unwrapped
    obs, _ = env.reset(seed=0)
    controller = FlipController(env)
    pitch = [obs[env.observation_index["body_pitch"]]]
    for _ in range(1500):
        obs, _, terminated, _, info = env.step(controller.act(env))
        pitch.append(obs[env.observation_index["body_pitch"]])
        if terminated:
            break
    pitch = np.array(pitch)
    assert pitch.max() > TWO_PI - 0.35  # it flipped ...
    assert np.abs(np.diff(pitch)).max() < 0.1  # ... with no wrap (2 ms steps, < 30 rad/s)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_flip_baseline_flips_lands_and_hops_on(seed):
    from hopper_envs.baselines.flip import FlipController

    env = gym.make(ENV)
    controller = FlipController(env.unwrapped)
    env.reset(seed=seed)
    while True:
        _, _, terminated, truncated, info = env.step(controller.act(env.unwrapped))
        if info["success"] or terminated or truncated:
            break
    assert info["success"], info
    assert controller.log and controller.log[0]["takeoff_momentum"] > 0.4


def test_flip_env_has_no_command():
    env = gym.make(ENV)
    with pytest.raises(ValueError, match="reset options"):
        env.reset(options={"target_speed": 0.5})
    assert env.unwrapped.command_options(0.5) == {}


@pytest.mark.parametrize("kwargs, name", [
    ({"landing_tolerance": 0.0}, "landing_tolerance"),
    ({"rotation_weight": -1.0}, "rotation_weight"),
    ({"fall_pitch": float("nan")}, "fall_pitch"),
])
def test_bad_flip_arguments_name_the_argument(kwargs, name):
    with pytest.raises(ValueError, match=name):
        gym.make(ENV, **kwargs)


def test_forward_hop_keeps_its_10_nm_hip_limit_and_rejects_more_than_the_motor():
    env = gym.make("hopper_envs/ForwardHop-v0").unwrapped
    assert env.physics.actuator_limit("hip") == 10.0
    assert gym.make(ENV).unwrapped.physics.actuator_limit("hip") == 20.0
    with pytest.raises(ValueError, match="hip_torque_limit"):
        gym.make("hopper_envs/ForwardHop-v0", hip_torque_limit=25.0)


def test_fall_penalty_is_paid_once_on_the_fall_and_in_the_vector_env():
    kwargs = {"fall_penalty": 30.0}
    env = gym.make(ENV, **kwargs)
    venv = gym.make_vec(ENV, num_envs=2, **kwargs)
    env.reset(seed=3)
    venv.reset(seed=3)
    action = np.array([1.0, 0.0, 0.0], dtype=np.float32)  # full hip torque: falls
    for _ in range(2000):
        _, reward, terminated, truncated, info = env.step(action)
        _, vreward, _, _, vinfo = venv.step(np.stack([action] * 2))
        assert vreward[0] == reward and vinfo["reward_fall"][0] == info["reward_fall"]
        if terminated or truncated:
            break
        assert info["reward_fall"] == 0.0
    assert terminated and info["fallen"] and info["reward_fall"] == -30.0
    assert reward == sum(v for k, v in info.items() if k.startswith("reward_"))
    with pytest.raises(ValueError, match="fall_penalty"):
        gym.make(ENV, fall_penalty=-1.0)


def test_the_default_fall_penalty_leaves_the_rewards_as_they_were():
    # reward_fall is 0 at the default: the reward is the sum of the other terms, bit for bit
    env = gym.make(ENV)
    env.reset(seed=1)
    action = np.array([1.0, 0.0, 0.0], dtype=np.float32)
    for _ in range(2000):
        _, reward, terminated, truncated, info = env.step(action)
        others = [v for k, v in info.items() if k.startswith("reward_") and k != "reward_fall"]
        assert info["reward_fall"] == 0.0 and reward == sum(others)
        if terminated or truncated:
            break
    assert terminated and info["fallen"]
