"""``python -m train --engine rllib``: PPO on a local Ray cluster, from scratch and as a
residual, resumed from RLlib's checkpoint and evaluated as ``python -m eval`` evaluates an
SB3 run; and the one-line errors of bad input, which write no run folder.

The training test needs the ``rllib`` extra (the README's "Training on a Ray cluster" venv,
which CI runs); the others run in either venv.
"""

import importlib.util
import json
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from hopper_envs.train import rllib, runs, zoo

ENV = "hopper_envs/VerticalHop-v0"
ROOT = Path(__file__).resolve().parents[1]
HAS_RAY = importlib.util.find_spec("ray") is not None
needs_ray = pytest.mark.skipif(not HAS_RAY, reason="needs the rllib extra (ray[rllib])")


def _train(tmp_path, *extra, check=True):
    cmd = [sys.executable, "-m", "train", "--engine", "rllib", "--algo", "ppo", "--env", ENV,
           "--log-dir", str(tmp_path), "--no-progress-bar", *extra]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=400, cwd=ROOT)
    if check:
        assert done.returncode == 0, done.stderr[-3000:]
    return done


def _filter_pushes(checkpoint: Path) -> int:
    with open(checkpoint / rllib._FILTER, "rb") as f:
        return next(iter(pickle.load(f).values()))["running_stats"][0]["num_pushes"]


@needs_ray
@pytest.mark.slow
def test_rllib_trains_resumes_and_evaluates(tmp_path):
    """Both variants in one test: each starts its own local Ray cluster of 2 CPUs."""
    from hopper_envs.train.policies import LearnedPolicy, load_policy
    from hopper_envs.train.scoring import score_episodes

    for name, flags in (("scratch", []), ("residual", ["--residual"])):
        _train(tmp_path, *flags, "--run-name", name, "--seed", "3", "--timesteps", "4096",
               "--num-env-runners", "2", "--num-envs-per-runner", "4",
               "--checkpoint-freq", "4096", "--eval-freq", "4096", "--eval-episodes", "1")
        run = tmp_path / name
        for file in ("config.yml", "args.yml", "command.txt", "run.json",
                     "learning_curve.json", "final/rllib_checkpoint.json"):
            assert (run / file).is_file(), file
        meta = json.loads((run / "run.json").read_text())
        assert meta["engine"] == "rllib" and meta["residual"] is bool(flags)
        assert (meta["residual_scale"] > 0) is bool(flags)
        assert "--engine rllib" in (run / "command.txt").read_text()
        curve = json.loads((run / "learning_curve.json").read_text())
        assert curve["timesteps"] == [4096] and "apex_error_m" in curve["metrics"][0]
        assert curve["baseline"]["apex_error_m"] > 0
        first = runs.newest_checkpoint(run)
        assert runs.checkpoint_step(first) == 4096

        # resume to a larger budget: RLlib's state (here its observation filter) goes on;
        # the new total is the run's, and one its checkpoint has reached is refused
        done = _train(tmp_path, *flags, "--resume", str(run), "--timesteps", "4096",
                      check=False)
        assert done.returncode != 0 and "has 4096 steps already" in done.stderr
        _train(tmp_path, *flags, "--resume", str(run), "--timesteps", "8192",
               "--eval-episodes", "1", "--checkpoint-freq", "4096", "--eval-freq", "4096")
        assert yaml.safe_load((run / "config.yml").read_text())["n_timesteps"] == 8192
        commands = (run / "command.txt").read_text().splitlines()  # the refused one adds none
        assert len(commands) == 2 and f"--resume {run} --timesteps 8192" in commands[1]
        resumed = runs.newest_checkpoint(run)
        assert runs.checkpoint_step(resumed) == 8192
        assert _filter_pushes(resumed) > _filter_pushes(first) + 4096
        assert json.loads((run / "learning_curve.json").read_text())["timesteps"] \
            == [4096, 8192]

        # evaluated as an SB3 run is: the residual acts on the baseline, and the learning
        # curve's last point is the same policy on the same episodes
        policy = LearnedPolicy(ENV, run)
        assert type(policy.make_env()).__name__ == ("BaselineResidual" if flags
                                                    else "TimeLimit")
        scores = score_episodes(policy.make_env(), policy, ENV, 1)
        last = json.loads((run / "learning_curve.json").read_text())
        assert scores["apex_error_m"] == last["metrics"][-1]["apex_error_m"]
        loaded = load_policy(run / "checkpoints" / resumed.name)
        obs = policy.make_env().reset(seed=10_000)[0]
        action = loaded.act(obs)
        assert action.shape == (1,) and np.all(np.abs(action) <= 1)
        np.testing.assert_array_equal(policy.loaded.act_batch(np.stack([obs] * 20))[7],
                                      policy.loaded.act(obs))

    out = tmp_path / "eval.json"
    done = subprocess.run(
        [sys.executable, "-m", "eval", "--env", ENV, "--policy", str(tmp_path / "residual"),
         "--episodes", "2", "--json", str(out)],
        capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "residual" in done.stdout


@needs_ray
def test_env_runner_env_is_the_native_vector_env():
    """RLlib's ``vector_entry_point`` path gets the batched env, with the baseline inside
    for a residual run."""
    config = {"env_id": ENV, "env_kwargs": {}, "residual": True, "residual_scale": 0.3,
              "nthread": 1, "num_envs": 3}
    venv = rllib.env_creator(config)
    assert type(venv).__name__ == "ResidualVectorWrapper" and venv.num_envs == 3
    venv.close()
    venv = rllib.env_creator({**config, "residual": False})
    assert type(venv.unwrapped).__name__.endswith("VectorEnv") and venv.num_envs == 3
    assert venv.unwrapped.metadata["autoreset_mode"].name == "NEXT_STEP"
    venv.close()
    env = rllib.env_creator({k: v for k, v in config.items() if k != "num_envs"})
    assert type(env).__name__ == "BaselineResidual"


def _refused(tmp_path, *extra) -> str:
    done = _train(tmp_path, "--run-name", "refused", *extra, check=False)
    assert done.returncode != 0
    assert not (tmp_path / "refused").exists()  # nothing written
    lines = [line for line in done.stderr.splitlines() if line.startswith("python -m train")]
    assert len(lines) == 1, done.stderr[-2000:]
    return lines[0]


@pytest.mark.skipif(HAS_RAY, reason="ray is installed here")
def test_missing_extra_is_one_line(tmp_path):
    assert "rllib extra" in _refused(tmp_path)


@needs_ray
def test_unreachable_address_is_one_line(tmp_path):
    assert "--address 127.0.0.1:1: no Ray cluster answers" in _refused(
        tmp_path, "--address", "127.0.0.1:1")


@pytest.mark.parametrize("extra, named", [
    (["--engine", "tensorflow"], "--engine"),
    (["--vec", "native"], "--vec"),
    (["--num-env-runners", "-1"], "--num-env-runners"),
])
def test_bad_flags_are_one_line(tmp_path, extra, named):
    assert named in _refused(tmp_path, *extra)


def test_sb3_refuses_rllib_flags_and_runs(tmp_path):
    cmd = [sys.executable, "-m", "train", "--algo", "ppo", "--env", ENV, "--log-dir",
           str(tmp_path), "--address", "auto"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert done.returncode != 0 and "--address is for --engine rllib" in done.stderr
    run = tmp_path / "rl"
    run.mkdir()
    (run / "args.yml").write_text(yaml.safe_dump({"engine": "rllib", "env": ENV,
                                                  "algo": "ppo", "residual": False}))
    (run / "config.yml").write_text("{}")
    (run / "run.json").write_text(json.dumps({"engine": "rllib"}))
    done = subprocess.run(cmd[:-2] + ["--resume", str(run)], capture_output=True, text=True,
                          timeout=60, cwd=ROOT)
    assert done.returncode != 0 and "with --engine rllib" in done.stderr


def test_every_env_has_an_rllib_block():
    """Each env id of ppo.yml has an rllib_ppo.yml block of known keys, and a residual run
    takes ppo.yml's scale."""
    table = zoo.read_table(rllib.TABLE)
    assert set(zoo.env_ids(table)) == set(zoo.env_ids(zoo.read_table("ppo")))
    for env_id in zoo.env_ids(table):
        block = rllib.load_block(env_id, residual=True)
        assert set(block) <= set(rllib._BLOCK_KEYS), env_id
        assert block["residual_scale"] == zoo.residual_block(zoo.read_table("ppo"),
                                                             env_id)[1]
        assert block["training"]["minibatch_size"] <= \
            block["training"]["train_batch_size_per_learner"]
