"""``train.corrector``: the final-error corrector that labels a residual's DAgger, and
``python -m train --residual --imitate`` on it."""

import json
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

from hopper_envs import baselines
import hopper_envs.baselines.residual  # noqa: F401 (baselines.residual below)
from hopper_envs.train import policies
from hopper_envs.train.corrector import (CorrectorCollector, label_episode, terminal_error_key,
                             training_seeds)

ENV = "hopper_envs/TailReorient3D-v0"
SCALE = 0.05
ROOT = Path(__file__).resolve().parents[1]
#: a training flight the baseline ends about a degree off (seed, command)
SEED, OPTIONS = 11, {"target_angle": 1.2, "target_axis": (0.6, 0.8, 0.0)}


@pytest.fixture(scope="module")
def flight():
    env = gym.make(ENV)
    controller = baselines.make_baseline(ENV, env.unwrapped)
    yield env, controller
    env.close()


def _final_error(env, controller, learned) -> float:
    """The flight of SEED/OPTIONS with the residual ``learned[k]`` at step k, through
    the residual wrapper the policies train in."""
    wrapped = baselines.residual.BaselineResidual(env, SCALE)
    wrapped.reset(seed=SEED, options=OPTIONS)
    truncated = False
    for r in learned:
        *_, truncated, info = wrapped.step(np.asarray(r, dtype=np.float32))
    assert truncated
    return float(info["attitude_error"])


def test_labels_of_a_zero_residual_correct_the_baselines_flight(flight):
    env, controller = flight
    steps = env.spec.max_episode_steps
    base = _final_error(env, controller, np.zeros((steps, 3)))
    labelled = label_episode(env, controller, None, SCALE, SEED, OPTIONS)
    assert labelled.ended and labelled.observations.shape == (steps, 23)
    assert labelled.error == pytest.approx(base, abs=0.0)  # the policy's own flight
    assert np.all(np.abs(labelled.labels) <= 1.0)
    # the extension, held fully out at the box's edge, gets no correction
    np.testing.assert_array_equal(labelled.labels[:, 2], 0.0)
    assert np.abs(labelled.labels).max() > 0.0
    # one Gauss-Newton step of the whole flight: flying the labels ends far nearer
    corrected = _final_error(env, controller, labelled.labels)
    assert base > np.radians(0.5)
    assert corrected < 0.2 * base


def test_labels_are_relative_to_the_policy_that_flew(flight):
    """A policy giving a constant residual is corrected from its own flight: its labels
    are its residual plus a correction, and flying them ends nearer than it did."""
    env, controller = flight
    steps = env.spec.max_episode_steps
    constant = np.array([0.3, -0.2, 0.0], dtype=np.float32)
    labelled = label_episode(env, controller, lambda obs: constant, SCALE, SEED, OPTIONS)
    own = _final_error(env, controller, np.tile(constant, (steps, 1)))
    assert labelled.error == pytest.approx(own, abs=0.0)
    assert np.abs(labelled.labels[:, :2] - constant[:2]).max() > 0.0
    assert _final_error(env, controller, labelled.labels) < 0.2 * own


def test_collector_labels_do_not_depend_on_the_workers():
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(2)
    try:  # the training process keeps its --threads
        one = CorrectorCollector(ENV, {}, SCALE, seed=4, episodes=2, workers=1)
        assert torch.get_num_threads() == 2
    finally:
        torch.set_num_threads(threads)
    two = CorrectorCollector(ENV, {}, SCALE, seed=4, episodes=2, workers=2)
    try:
        a, b = one.run(2, None), two.run(2, None)
    finally:
        one.close()
        two.close()
    assert a["episodes_ended"] == b["episodes_ended"] == 2
    np.testing.assert_array_equal(a["observations"], b["observations"])
    np.testing.assert_array_equal(a["labels"], b["labels"])
    assert a["final_error_mean"] == b["final_error_mean"]


def test_training_seeds_are_distinct_training_seeds():
    seeds = training_seeds(1, 900)
    assert len(set(seeds.tolist())) == 900 and seeds.min() >= 0 and seeds.max() < 5000
    np.testing.assert_array_equal(seeds, training_seeds(1, 900))
    assert not np.array_equal(seeds, training_seeds(2, 900))
    with pytest.raises(ValueError, match="only 5000 seeds"):
        training_seeds(0, 5001)


def test_only_envs_with_a_final_error_have_a_corrector():
    assert terminal_error_key(ENV) == "attitude_error_vec"
    with pytest.raises(ValueError, match="ForwardHop-v0 has no final-error corrector"):
        terminal_error_key("hopper_envs/ForwardHop-v0")
    env = gym.make(ENV)
    with pytest.raises(ValueError, match="residual scale > 0"):
        label_episode(env, baselines.make_baseline(ENV, env.unwrapped), None, 0.0, SEED)
    env.close()


def test_residual_imitate_fits_the_residual_to_the_corrector(tmp_path):
    cmd = [sys.executable, "-m", "train", "--env", ENV, "--algo", "ppo", "--residual",
           "--imitate", "--seed", "2", "--log-dir", str(tmp_path), "--run-name", "corr",
           "--n-envs", "2", "--n-steps", "64", "--batch-size", "64", "--timesteps", "128",
           "--eval-freq", "100000", "--no-progress-bar",
           "--hyperparams", "imitate={rounds: 2, steps: 100, epochs: 5, workers: 1}"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert done.returncode == 0, done.stderr[-3000:]
    run = tmp_path / "corr"
    record = json.loads((run / "imitation.json").read_text())
    assert record["expert"] == "corrector"
    assert [r["samples"] for r in record["rounds"]] == [100, 200]  # two flights a round
    # round 0 flies the zeroed residual: the baseline itself
    assert all(r["expert_probability"] == 0.0 for r in record["rounds"])
    assert record["seconds"] == pytest.approx(sum(r["seconds"] for r in record["rounds"]))
    assert all(r["seconds"] > 0 for r in record["rounds"])
    assert yaml.safe_load((run / "config.yml").read_text())["imitate"]["workers"] == 1
    clone = policies.load_policy(run / "clone")  # a residual policy for eval select
    assert clone is not None
