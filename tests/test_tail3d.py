"""TailReorient3D-v0: flight physics, attitude error, commands, and the baseline's promise."""

import math

import gymnasium as gym
import mujoco
import numpy as np
import pytest

from hopper_envs.baselines import make_baseline
from hopper_envs.envs.tail_reorient import episode_metrics as tail_reorient_3d
from hopper_envs.envs.tail_reorient import quat_from_axis_angle, quat_multiply

ENV = "hopper_envs/TailReorient3D-v0"
KEYS = ("attitude_error", "twist_error", "target_angle", "time")


def _flight(env, controller=None, options=None, seed=0, noise=0.0):
    u = env.unwrapped
    env.reset(seed=seed, options=options)
    rng = np.random.default_rng(seed)
    if controller is not None:
        controller.reset()
    steps, truncated, terminated = [], False, False
    while not (truncated or terminated):
        action = controller.act(u) if controller is not None else np.zeros(3, np.float32)
        action = np.clip(action + noise * rng.uniform(-1, 1, 3), -1, 1).astype(np.float32)
        _, _, terminated, truncated, info = env.step(action)
        steps.append(info)
    return steps, terminated


def test_one_flight_lasts_half_a_second_at_100_hz():
    env = gym.make(ENV)
    assert env.spec.max_episode_steps == env.unwrapped.flight_steps == 50
    assert env.unwrapped.dt == pytest.approx(0.01)
    steps, terminated = _flight(env, options={"target_angle": 0.0})  # hold still: on target
    assert not terminated and len(steps) == 50 and steps[-1]["flight_over"]
    assert steps[-1]["time"] == pytest.approx(0.5)
    terminal = [s["reward_terminal"] for s in steps]
    assert all(t == 0 for t in terminal[:-1]) and terminal[-1] > 0.9 * 50.0
    # the ballistic arc ends at the start height
    assert env.unwrapped.physics.body_position()[2] == pytest.approx(1.5, abs=0.01)


def test_angular_momentum_stays_zero_and_quaternion_unit_through_a_flight():
    env = gym.make(ENV)
    u = env.unwrapped
    controller = make_baseline(ENV, u)
    for seed in range(3):
        steps, _ = _flight(env, controller, {"target_angle": 1.4}, seed=seed, noise=0.3)
        assert max(s["angular_momentum"] for s in steps) < 1e-3  # kg m^2/s
        quat = u.data.qpos[3:7]
        assert abs(np.linalg.norm(quat) - 1.0) < 1e-9
        rotation = u.physics.body_rotation()
        np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-12)


def test_attitude_error_is_geodesic_and_in_the_observation():
    env = gym.make(ENV)
    u = env.unwrapped
    obs, info = env.reset(seed=3, options={"target_angle": 0.7, "target_axis": [0, 2, 0]})
    idx = u.observation_index
    np.testing.assert_allclose(info["target_axis"], [0, 1, 0])
    error = obs[[idx["attitude_error_x"], idx["attitude_error_y"], idx["attitude_error_z"]]]
    # the tail's reset noise has not moved the body yet: the error is the command itself
    np.testing.assert_allclose(error, [0.0, 0.7, 0.0], atol=1e-12)
    assert info["attitude_error"] == pytest.approx(0.7)
    expected = quat_multiply(u.physics.body_quat(), quat_from_axis_angle([0, 1, 0], 0.7))
    np.testing.assert_allclose(u.target_quat, expected)


def _set_attitude(u, quat):
    u.physics.set_body_quat(np.asarray(quat, dtype=float))
    mujoco.mj_forward(u.model, u.data)
    u._update_attitude()
    return u.observe()


def test_observation_is_finite_and_continuous_across_the_pi_wrap():
    """The body turns through a half turn about z_w (where yaw angles wrap at +-pi) and
    through pitch +-pi/2 (Euler gimbal lock) next to its target: observation and error change
    smoothly. The error's norm, the geodesic angle, is continuous even where the error itself
    passes pi (the rotation vector's direction flips there, the far side of the target)."""
    env = gym.make(ENV, random_initial_attitude=False)
    u = env.unwrapped
    env.reset(seed=0, options={"target_angle": 0.0})
    for axis in ([0, 0, 1], [0, 1, 0], [1, 1, 1]):
        axis = np.asarray(axis) / np.linalg.norm(axis)
        for centre in (math.pi, math.pi / 2):
            u.task_state.target_quat = quat_multiply(quat_from_axis_angle(axis, centre),
                                                     quat_from_axis_angle([1, 0, 0], 0.3))
            previous = None
            for angle in np.linspace(centre - 0.05, centre + 0.05, 21):
                obs = _set_attitude(u, quat_from_axis_angle(axis, angle))
                assert np.isfinite(obs).all()
                if previous is not None:
                    assert np.abs(obs - previous).max() < 0.011  # 5 mrad steps
                previous = obs
    u.task_state.target_quat = np.array([1.0, 0.0, 0.0, 0.0])
    errors = []
    for angle in np.linspace(math.pi - 0.05, math.pi + 0.05, 21):
        _set_attitude(u, quat_from_axis_angle([0, 0, 1], angle))
        errors.append(u.attitude_error)
    assert np.abs(np.diff(errors)).max() < 0.006 and max(errors) <= math.pi
    for quat in (quat_from_axis_angle([0, 1, 0], math.pi / 2), [0.0, 1.0, 0.0, 0.0]):
        assert np.isfinite(_set_attitude(u, quat)).all() and 0 <= u.attitude_error <= math.pi


def test_target_axis_option_is_validated_and_the_angle_alone_draws_an_axis():
    env = gym.make(ENV)
    axes = {tuple(env.reset(seed=s, options={"target_angle": 0.3})[1]["target_axis"])
            for s in range(5)}
    assert len(axes) == 5
    for bad in ([0, 0, 0], [1, 2], [np.nan, 0, 1], "x"):
        with pytest.raises(ValueError, match="target_axis"):
            env.reset(options={"target_axis": bad})
    axis = env.reset(seed=0, options={"target_axis": (0, 0, -3)})[1]["target_axis"]
    np.testing.assert_array_equal(axis, [0, 0, -1])


@pytest.mark.parametrize("distribution, check", [
    ("driven", lambda a: abs(a[2]) < 1e-12),
    ("twist", lambda a: abs(abs(a[2]) - 1.0) < 1e-12),
])
def test_axis_distributions(distribution, check):
    env = gym.make(ENV, axis_distribution=distribution)
    for seed in range(5):
        assert check(env.reset(seed=seed)[1]["target_axis"])


@pytest.mark.filterwarnings("ignore:.*render_mode")
@pytest.mark.parametrize("kwargs, name", [
    ({"flight_duration": 0.0}, "flight_duration"),
    ({"max_target_angle": 4.0}, "max_target_angle"),
    ({"axis_distribution": "cube"}, "axis_distribution"),
    ({"random_initial_attitude": 1}, "random_initial_attitude"),
    ({"tail_offset": float("inf")}, "tail_offset"),
    ({"mechanism_ratio": 2.5}, "mechanism_ratio"),
    ({"terminal_tolerance": -1.0}, "terminal_tolerance"),
    ({"attitude_weight": float("nan")}, "attitude_weight"),
])
def test_bad_constructor_arguments_name_the_argument(kwargs, name):
    with pytest.raises(ValueError, match=name):
        gym.make(ENV, **kwargs)


def test_motor_space_actions_drive_the_tail_through_the_mechanism():
    from hopper_envs.analytic.tail3d import tail_from_motor

    env = gym.make(ENV, motor_actions=True, mechanism_ratio=1.0)
    u = env.unwrapped
    env.reset(seed=0)
    action = np.array([0.2, 0.1, 0.5], np.float32)
    for _ in range(30):
        env.step(action)
    pitch, yaw = tail_from_motor(0.2 * 2.4, 0.1 * 2.4, 1.0)
    np.testing.assert_allclose(u.physics.tail_state()[:2], [pitch, yaw], atol=2e-3)


def test_tail_offset_moves_the_pivot():
    env = gym.make(ENV, tail_offset=0.05)
    u = env.unwrapped
    assert u.physics.parameters.tail_offset == 0.05
    steps, terminated = _flight(env, make_baseline(ENV, u), {"target_angle": 0.5}, seed=1)
    assert not terminated and max(s["angular_momentum"] for s in steps) < 1e-3


@pytest.mark.parametrize("distribution, target", [("driven", 0.9), ("sphere", 0.9)])
def test_baseline_reaches_five_degrees(distribution, target):
    """The promise: at least 90 % of flights end within 5 degrees for commands about the
    directly driven axes (x_b-y_b plane), over the whole angle range."""
    env = gym.make(ENV, axis_distribution=distribution)
    u = env.unwrapped
    controller = make_baseline(ENV, u)
    successes = []
    for i, fraction in enumerate(np.linspace(0.05, 1.0, 10)):
        steps, terminated = _flight(env, controller, u.command_options(fraction),
                                    seed=10_000 + i)
        metrics = tail_reorient_3d([{k: s[k] for k in KEYS} for s in steps],
                                   not terminated)
        successes.append(metrics["success"])
    assert np.mean(successes) >= target, successes


def test_baseline_turns_the_body_about_the_tail_axis_by_a_tail_loop():
    env = gym.make(ENV, axis_distribution="twist")
    u = env.unwrapped
    controller = make_baseline(ENV, u)
    steps, _ = _flight(env, controller, {"target_angle": math.radians(80)}, seed=5)
    assert math.degrees(steps[-1]["attitude_error"]) < 5.0
    assert max(abs(s["tail_yaw"]) for s in steps) > 0.3  # it drew a loop


def test_loop_table_matches_the_simulated_twist():
    """One tail loop in MuJoCo turns the body about z_b by what the analytic table says."""
    env = gym.make(ENV, axis_distribution="twist", random_initial_attitude=False)
    u = env.unwrapped
    controller = make_baseline(ENV, u)
    predicted = controller.loop_twist(0.4)
    assert 0.5 < predicted < 1.5  # rad
    simulated = []
    for radius in (0.4,):
        env.reset(seed=0, options={"target_angle": 0.0})
        ext = controller.extension
        for k in range(40):  # extend, then one slow loop (2 s) that the servos track
            env.step(((np.array([0.0, 0.0, ext]) - controller._center) / controller._half)
                     .astype(np.float32))
        quat0 = u.physics.body_quat()
        for k in range(1, 201):
            phase = 2 * math.pi * k / 200
            tail = np.append(controller._loop_path(radius, np.array([phase]))[0], ext)
            env.step(((tail - controller._center) / controller._half).astype(np.float32))
        for _ in range(20):
            env.step(((np.array([0.0, 0.0, ext]) - controller._center) / controller._half)
                     .astype(np.float32))
        error = np.empty(4)
        mujoco.mju_mulQuat(error, np.array([quat0[0], *-quat0[1:]]), u.physics.body_quat())
        simulated.append(2 * math.atan2(error[3], error[0]))
    assert simulated[0] == pytest.approx(predicted, rel=0.05)
