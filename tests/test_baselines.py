"""Baseline promises and the residual wrapper."""

import gymnasium as gym
import numpy as np
import pytest

from hopper_envs import baselines
import hopper_envs
from hopper_envs.baselines import EnergyPumpingController, make_baseline
from hopper_envs.envs.vertical_hop import episode_metrics as vertical_hop
from hopper_envs.wrappers import ResidualWrapper

KEYS = ("target_height", "last_apex_height", "apex_event", "time", "hop_count")


def _run_baseline(fraction, seed):
    env = gym.make("hopper_envs/VerticalHop-v0")
    u = env.unwrapped
    env.reset(seed=seed, options=u.command_options(fraction))
    controller = make_baseline("hopper_envs/VerticalHop-v0", u)
    steps, terminated, truncated = [], False, False
    while not (terminated or truncated):
        _, _, terminated, truncated, info = env.step(controller.act(u))
        steps.append({k: info[k] for k in KEYS})
    return steps, terminated


@pytest.mark.parametrize("fraction", [0.0, 0.5, 1.0])
def test_energy_pumping_holds_the_commanded_apex_within_ten_percent(fraction):
    steps, terminated = _run_baseline(fraction, seed=10_000 + int(fraction * 10))
    metrics = vertical_hop(steps, not terminated)
    assert not terminated
    assert metrics["hops"] >= 25  # it keeps hopping for the whole 10 s
    assert metrics["apex_error_rel"] <= 0.10, metrics


def test_energy_pumping_raises_the_hop_when_the_command_rises():
    low, _ = _run_baseline(0.0, seed=1)
    high, _ = _run_baseline(1.0, seed=1)
    mean = lambda s: np.mean([x["last_apex_height"] for x in s  # noqa: E731
                              if x["apex_event"] and x["time"] > 2])
    assert mean(high) > 2 * mean(low)


def test_feedforward_cycle_follows_eq_75():
    env = gym.make("hopper_envs/VerticalHop-v0")
    c = EnergyPumpingController(env.unwrapped)
    standing = env.unwrapped.physics.standing_height()
    # a higher apex needs a larger bottom compression, and both are positive
    small, large = (c.feedforward_cycle(h, standing) for h in (0.04, 0.10))
    assert 0 < small < large < env.unwrapped.physics.leg_compression_limit()


def test_controller_never_writes_the_state():
    env = gym.make("hopper_envs/VerticalHop-v0")
    env.reset(seed=0)
    u = env.unwrapped
    c = make_baseline("hopper_envs/VerticalHop-v0", u)
    for _ in range(200):
        qpos, qvel = u.data.qpos.copy(), u.data.qvel.copy()
        a = c.act(u)
        np.testing.assert_array_equal(qpos, u.data.qpos)
        np.testing.assert_array_equal(qvel, u.data.qvel)
        assert a.shape == env.action_space.shape and np.all(np.abs(a) <= 1)
        env.step(a)


def test_unknown_env_has_no_baseline():
    with pytest.raises(ValueError, match="env_id"):
        make_baseline("hopper_envs/Nope-v0", None)


def test_baselines_do_not_import_torch_or_sb3():
    import subprocess
    import sys

    code = ("import sys, baselines, hopper_envs; "
            "bad = [m for m in ('torch', 'stable_baselines3') if m in sys.modules]; "
            "sys.exit(1 if bad else 0)")
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0
    assert baselines.__all__


def _trajectory(env, policy, seed, n=2000):
    obs, _ = env.reset(seed=seed)
    out = []
    for _ in range(n):
        obs, r, term, trunc, info = env.step(policy(env, obs))
        out.append(np.concatenate([obs, [r]]))
    return np.array(out)


def test_residual_with_zero_scale_reproduces_the_baseline_bit_for_bit():
    plain = gym.make("hopper_envs/VerticalHop-v0")
    controller = make_baseline("hopper_envs/VerticalHop-v0", plain.unwrapped)
    wrapped = gym.make("hopper_envs/VerticalHop-v0")
    residual = ResidualWrapper(wrapped, make_baseline("hopper_envs/VerticalHop-v0",
                                                      wrapped.unwrapped), scale=0.0)
    rng = np.random.default_rng(0)

    def baseline_policy(env, obs):
        return controller.act(env.unwrapped)

    def random_residual(env, obs):
        return rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)

    controller.reset()
    a = _trajectory(plain, baseline_policy, seed=4)
    b = _trajectory(residual, random_residual, seed=4)
    np.testing.assert_array_equal(a, b)


def test_residual_with_nonzero_scale_changes_the_action():
    env = gym.make("hopper_envs/VerticalHop-v0")
    residual = ResidualWrapper(env, make_baseline("hopper_envs/VerticalHop-v0",
                                                  env.unwrapped), scale=0.5)
    residual.reset(seed=0)
    *_, info = residual.step(np.ones(1, np.float32))
    assert info["action_total"][0] == pytest.approx(min(1.0, info["action_baseline"][0] + 0.5))


@pytest.mark.parametrize("scale", [-0.1, float("nan"), "big"])
def test_residual_rejects_bad_scale(scale):
    env = gym.make("hopper_envs/VerticalHop-v0")
    with pytest.raises(ValueError, match="scale"):
        ResidualWrapper(env, make_baseline("hopper_envs/VerticalHop-v0", env.unwrapped), scale)


def test_residual_rejects_nan_before_the_controller_runs():
    env = gym.make("hopper_envs/VerticalHop-v0")
    residual = ResidualWrapper(env, make_baseline("hopper_envs/VerticalHop-v0",
                                                  env.unwrapped), 0.3)
    residual.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        residual.step(np.array([np.nan], np.float32))


@pytest.mark.parametrize("env_id", [e for e in hopper_envs.ENV_IDS
                                    if hopper_envs.TASKS[e].baseline])
def test_every_baseline_follows_the_controller_protocol(env_id):
    import inspect

    env = gym.make(env_id)
    env.reset(seed=0)
    controller = make_baseline(env_id, env.unwrapped)
    assert isinstance(controller, baselines.Controller)
    parameters = list(inspect.signature(controller.act).parameters.values())
    assert [p.name for p in parameters] == ["env"]
    assert parameters[0].default is inspect.Parameter.empty
    controller.reset()
    action = controller.act(env.unwrapped)
    assert action.dtype == np.float32 and action.shape == env.action_space.shape
