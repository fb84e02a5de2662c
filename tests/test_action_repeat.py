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
from hopper_envs.wrappers import ActionRepeat, HeldActions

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
    from train.policies import LearnedPolicy, make_env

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


def test_action_repeat_is_refused_where_it_cannot_train(tmp_path):
    for extra in (["--imitate"], ["--vec", "native"], ["--action-repeat", "0"]):
        cmd = [sys.executable, "-m", "train", "--env", ENV, "--algo", "ppo",
               "--action-repeat", "4", *extra, "--log-dir", str(tmp_path)]
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
        assert done.returncode == 2 and "--action-repeat" in done.stderr, extra
    assert not any(tmp_path.iterdir())
