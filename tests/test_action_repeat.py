"""``--action-repeat``: the ``ActionRepeat`` wrapper a run trains through, and the held
actions its policy is evaluated with, step by step, give the same episodes."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import hopper_envs  # noqa: F401
from hopper_envs.rollout import run_episode, run_episodes
from hopper_envs.wrappers import ActionRepeat, ActionRepeatVector, HeldActions

ENV = "hopper_envs/ForwardHop-v0"


def test_action_repeat_sums_the_rewards_of_the_steps_it_takes():
    env, bare = gym.make(ENV), gym.make(ENV)
    repeated = ActionRepeat(env, 7)
    obs, _ = repeated.reset(seed=3)
    bare.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(1000):  # to the episode's end (random actions fall)
        action = rng.uniform(-1, 1, size=bare.action_space.shape).astype(np.float32)
        total, taken = 0.0, 0
        for _ in range(7):
            o, r, te, tr, _ = bare.step(action)
            total, taken = total + float(r), taken + 1
            if te or tr:
                break
        obs, reward, terminated, truncated, info = repeated.step(action)
        assert np.array_equal(obs, o) and reward == total and info["repeated_steps"] == taken
        assert (terminated, truncated) == (te, tr)
        if te or tr:
            break
    assert te or tr


@pytest.mark.parametrize("repeat", [0, -1, 1.5, True, "2"])
def test_bad_repeats_raise(repeat):
    with pytest.raises(ValueError, match="action_repeat"):
        ActionRepeat(gym.make(ENV), repeat)


def test_held_actions_take_a_new_action_every_repeat_steps():
    held = HeldActions(3, n=2)
    applied = []
    for step in range(7):
        assert held.due().all() == (step % 3 == 0)
        new = np.full((2, 1), float(step)) if held.due().any() else None
        applied.append(held.hold(new)[:, 0].tolist())
    assert [a[0] for a in applied] == [0, 0, 0, 3, 3, 3, 6]
    with pytest.raises(ValueError, match="due"):
        HeldActions(2).hold(None)


@pytest.fixture(scope="module")
def repeat_run(tmp_path_factory):
    """A smoke residual run trained with --action-repeat 5."""
    log = tmp_path_factory.mktemp("runs")
    cmd = [sys.executable, "-m", "train", "--env", ENV, "--algo", "ppo", "--residual",
           "--seed", "4", "--action-repeat", "5", "--timesteps", "1024", "--n-envs", "1",
           "--eval-freq", "1024", "--eval-episodes", "2", "--log-dir", str(log),
           "--run-name", "run", "--no-progress-bar"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300,
                          cwd=Path(__file__).resolve().parents[1])
    assert done.returncode == 0, done.stderr[-3000:]
    return log / "run"


def test_a_held_policy_plays_the_episode_the_wrapper_trains_on(repeat_run):
    from hopper_envs.train.envs import make_env
    from hopper_envs.train.policies import LearnedPolicy

    meta = json.loads((repeat_run / "run.json").read_text())
    assert meta["action_repeat"] == 5
    policy = LearnedPolicy(ENV, repeat_run)
    assert policy.action_repeat == 5
    # the training view: one decision per 5 steps through the wrapper
    wrapped = ActionRepeat(make_env(ENV, {}, True, meta["residual_scale"]), 5)
    obs, _ = wrapped.reset(seed=5000)
    total, decisions = 0.0, 0
    while True:
        obs, reward, terminated, truncated, _ = wrapped.step(policy.loaded.act(obs))
        total, decisions = total + reward, decisions + 1
        if terminated or truncated:
            break
    # evaluation's view: every step, the action held
    episode = run_episode(policy.make_env(), policy, ENV, 5000, {})
    assert np.isclose(episode.episode_return, total, rtol=0, atol=1e-9 * abs(total))
    assert -(-len(episode.steps) // 5) == decisions
    assert np.array_equal(episode.observations[-1], obs)
    # and in batch, to the last bit
    venv = policy.make_vector_env(2)
    batch = run_episodes(venv, policy, ENV, [5000, 5001], [{}, {}])
    assert batch[0].episode_return == episode.episode_return
    assert [s for s in batch[0].steps] == episode.steps


@pytest.mark.parametrize("residual", [False, True])
def test_the_vector_action_repeat_is_n_action_repeat_envs_bit_for_bit(residual):
    # random actions fall at different steps in each sub-env (termination, mostly inside a
    # repeat of 7), and the time limit ends episodes inside one (truncation; the baseline
    # holds the residual env up for longer); the NEXT_STEP autoreset is done by hand on the
    # single envs
    from hopper_envs.baselines.residual import BaselineResidual, make_residual_vector

    n, repeat, kwargs = 3, 7, dict(max_episode_steps=300 if residual else 100)
    if residual:
        inner = make_residual_vector(ENV, n, 1.0, **kwargs)
        envs = [BaselineResidual(gym.make(ENV, **kwargs), 1.0) for _ in range(n)]
    else:
        inner = gym.make_vec(ENV, num_envs=n, **kwargs)
        envs = [gym.make(ENV, **kwargs) for _ in range(n)]
    venv = ActionRepeatVector(inner, repeat)
    envs = [ActionRepeat(e, repeat) for e in envs]
    obs, _ = venv.reset(seed=11)
    assert np.array_equal(obs, np.array([e.reset(seed=11 + i)[0]
                                         for i, e in enumerate(envs)]))
    rng = np.random.default_rng(2)
    autoreset, ends, partial, flags = [False] * n, 0, 0, set()
    for t in range(150):
        actions = rng.uniform(-1, 1, venv.action_space.shape).astype(np.float32)
        obs, reward, terminated, truncated, info = venv.step(actions)
        assert venv.unwrapped.active.all()  # the caller's mask is back
        for i, env in enumerate(envs):
            if autoreset[i]:
                o, single = env.reset()
                r, te, tr, taken = 0.0, False, False, 0
            else:
                o, r, te, tr, single = env.step(actions[i])
                taken = single["repeated_steps"]
                partial += taken < repeat
            autoreset[i] = te or tr
            ends += autoreset[i]
            if autoreset[i]:
                flags.add((te, tr))
            assert np.array_equal(o, obs[i]), (t, i)
            assert (r, te, tr) == (reward[i], terminated[i], truncated[i]), (t, i)
            assert info["repeated_steps"][i] == taken, (t, i)
            for key, value in single.items():
                if "." not in key and key != "repeated_steps":
                    assert np.array_equal(np.asarray(value), info[key][i]), (t, i, key)
    assert ends >= n * 2 and partial >= 4 and flags == {(True, False), (False, True)}
    venv.close()


def test_the_vector_action_repeat_needs_a_native_vector_env():
    sync = gym.vector.SyncVectorEnv([lambda: gym.make(ENV)])
    with pytest.raises(ValueError, match="native vector env"):
        ActionRepeatVector(sync, 3)
    with pytest.raises(ValueError, match="action_repeat"):
        ActionRepeatVector(gym.make_vec(ENV, num_envs=2), 0)


def test_training_with_an_action_repeat_on_native_and_dummy_gives_the_same_policy(tmp_path):
    # the residual warm-up sets the scale through the action repeat's wrapper
    from stable_baselines3 import PPO

    from hopper_envs.train.cli import main

    weights = []
    for vec in ("native", "dummy"):
        run = main(["--env", ENV, "--algo", "ppo", "--residual", "--residual-warmup", "128",
                    "--action-repeat", "4", "--timesteps", "512", "--n-envs", "2",
                    "--n-steps", "128", "--vec", vec, "--eval-freq", "100000",
                    "--log-dir", str(tmp_path), "--run-name", vec, "--no-progress-bar"])
        policy = PPO.load(run / "final" / "model.zip", device="cpu").policy
        weights.append([p.detach().numpy().copy() for p in policy.parameters()])
    assert all(np.array_equal(a, b) for a, b in zip(*weights))


def test_action_repeat_is_refused_where_it_cannot_train(tmp_path):
    for extra in (["--imitate"], ["--action-repeat", "0"]):
        cmd = [sys.executable, "-m", "train", "--env", ENV, "--algo", "ppo",
               "--action-repeat", "4", *extra, "--log-dir", str(tmp_path)]
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
        assert done.returncode == 2 and "--action-repeat" in done.stderr, extra
    assert not any(tmp_path.iterdir())
