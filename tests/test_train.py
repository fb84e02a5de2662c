"""Smoke training of PPO and SAC with save, load and resume (subprocess, as a user runs it)."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from hopper_envs.train import policies, runs

ENV = "hopper_envs/VerticalHop-v0"


def _train(tmp_path, *extra):
    cmd = [sys.executable, "-m", "train", "--env", ENV, "--log-dir", str(tmp_path),
           "--n-envs", "1", "--checkpoint-freq", "512", "--eval-freq", "1024",
           "--eval-episodes", "1", "--no-progress-bar", *extra]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300,
                          cwd=Path(__file__).resolve().parents[1])
    assert done.returncode == 0, done.stderr[-3000:]
    return done


@pytest.mark.parametrize("algo, residual", [("ppo", True), ("sac", False)])
def test_train_save_load_and_resume(tmp_path, algo, residual):
    flags = ["--residual"] if residual else []
    extra = ["--algo", algo, "--seed", "1", "--run-name", "run", *flags]
    steps = 1024 if algo == "ppo" else 1200  # SAC: past learning_starts (1000)
    _train(tmp_path, *extra, "--timesteps", str(steps))
    run = tmp_path / "run"
    for name in ("config.yml", "args.yml", "command.txt", "run.json", "final/model.zip",
                 "final/vecnormalize.pkl", "evaluations.npz", "learning_curve.json"):
        assert (run / name).is_file(), name
    curve = json.loads((run / "learning_curve.json").read_text())
    assert curve["timesteps"] and "apex_error_m" in curve["metrics"][0]
    assert curve["baseline"]["apex_error_m"] > 0
    meta = json.loads((run / "run.json").read_text())
    assert meta["residual"] is residual and meta["algo"] == algo
    [segment] = meta["training_time"]  # the run's cost is on record with it
    assert segment["steps"] == [0, steps] and segment["wall_s"] > 0 and segment["vec"] == "dummy"
    checkpoint = runs.newest_checkpoint(run)
    assert checkpoint is not None and (checkpoint / "vecnormalize.pkl").is_file()
    if algo == "sac":
        assert (checkpoint / "replay_buffer.pkl").is_file()
    first_stats = (checkpoint / "vecnormalize.pkl").read_bytes()

    # a half-written checkpoint must never be taken for the newest one
    (run / "checkpoints" / ".tmp_step_9999999999").mkdir()
    (run / "checkpoints" / "step_9999999998").mkdir()  # no COMPLETE marker
    assert runs.newest_checkpoint(run) == checkpoint

    # resume to a larger budget: the step count continues
    config = yaml.safe_load((run / "config.yml").read_text())
    config["n_timesteps"] = 2 * steps
    (run / "config.yml").write_text(yaml.safe_dump(config))
    _train(tmp_path, "--algo", algo, *flags, "--resume", str(run))
    resumed = runs.newest_checkpoint(run)
    assert int(resumed.name.split("_")[1]) >= 2 * steps
    assert (resumed / "vecnormalize.pkl").read_bytes() != first_stats  # stats kept updating
    segments = json.loads((run / "run.json").read_text())["training_time"]
    assert [s["steps"] for s in segments] == [[0, steps], [steps, 2 * steps]]

    policy = policies.load_policy(run)
    env = policy.make_env()
    obs, _ = env.reset(seed=0)
    action = policy.act(obs)
    assert action.shape == env.action_space.shape and np.all(np.abs(action) <= 1)
    assert policy.obs_mean is not None  # VecNormalize statistics travel with the model


def test_resume_goes_on_to_a_new_total_and_refuses_another_recipe(tmp_path):
    _train(tmp_path, "--algo", "ppo", "--run-name", "run", "--timesteps", "512")
    run = tmp_path / "run"
    config = (run / "config.yml").read_text()
    for flags, named in ((["--n-steps", "64"], "--n-steps"),
                         (["--hyperparams", "learning_rate=0.001"],
                          "--hyperparams learning_rate"),
                         (["--timesteps", "256"], "--timesteps 256")):
        done = _run("--algo", "ppo", "--n-envs", "1", "--resume", str(run), *flags)
        assert done.returncode != 0 and "Traceback" not in done.stderr
        assert named in done.stderr.strip().splitlines()[-1]
        assert (run / "config.yml").read_text() == config  # nothing changed
    # the run's own values are no change, and --timesteps is the new total
    first = runs.checkpoint_step(runs.newest_checkpoint(run))  # one rollout: 1024
    total = first + 2048
    _train(tmp_path, "--algo", "ppo", "--resume", str(run), "--timesteps", str(total),
           "--hyperparams", f"learning_rate={yaml.safe_load(config)['learning_rate']}")
    assert runs.checkpoint_step(runs.newest_checkpoint(run)) >= total
    assert yaml.safe_load((run / "config.yml").read_text())["n_timesteps"] == total
    meta = json.loads((run / "run.json").read_text())
    assert meta["n_timesteps"] == total
    assert [s["steps"] for s in meta["training_time"]] == [[0, first], [first, total]]
    commands = (run / "command.txt").read_text().splitlines()  # the run's, then the resume's
    assert len(commands) == 2 and "--resume" not in commands[0]
    assert f"--resume {run} --timesteps {total}" in commands[1]


def test_resume_refuses_a_run_of_another_algorithm(tmp_path):
    _train(tmp_path, "--algo", "ppo", "--run-name", "run", "--timesteps", "512")
    cmd = [sys.executable, "-m", "train", "--env", ENV, "--algo", "sac", "--resume",
           str(tmp_path / "run"), "--no-progress-bar"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert done.returncode != 0 and "--resume" in done.stderr


def test_hyperparams_are_keyed_by_env_id():
    from hopper_envs.train.recipe import load_hyperparams

    for algo in ("ppo", "sac"):
        block = load_hyperparams(algo, ENV)
        assert block["policy"] == "MlpPolicy" and block["n_timesteps"] > 0
    with pytest.raises(SystemExit, match="no entry"):
        load_hyperparams("ppo", "hopper_envs/Nope-v0")


def _run(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "train", "--env", ENV, *args,
                           "--no-progress-bar"], capture_output=True, text=True,
                          timeout=timeout, cwd=Path(__file__).resolve().parents[1])


def test_resume_of_a_missing_or_foreign_folder_names_it_in_one_line(tmp_path):
    missing = tmp_path / "missing" / "run"
    done = _run("--algo", "ppo", "--resume", str(missing))
    assert done.returncode != 0 and "Traceback" not in done.stderr
    assert done.stderr.strip().splitlines() == [
        f"python -m train: error: --resume {missing}: no such run folder"]
    assert not missing.parent.exists()  # nothing written
    (tmp_path / "other").mkdir()
    done = _run("--algo", "ppo", "--resume", str(tmp_path / "other"))
    assert done.returncode != 0 and "Traceback" not in done.stderr
    assert "--resume" in done.stderr and "not a run folder" in done.stderr
    assert list((tmp_path / "other").iterdir()) == []


def test_resume_passes_over_an_unreadable_newest_checkpoint(tmp_path):
    _train(tmp_path, "--algo", "ppo", "--run-name", "run", "--timesteps", "1024")
    run = tmp_path / "run"
    older, newest = runs.complete_checkpoints(run)[1], runs.complete_checkpoints(run)[0]
    assert int(newest.name.split("_")[1]) > int(older.name.split("_")[1])
    model = newest / "model.zip"
    model.write_bytes(model.read_bytes()[:100])  # as a full disk leaves it: marked complete
    config = yaml.safe_load((run / "config.yml").read_text())
    config["n_timesteps"] = 2048
    (run / "config.yml").write_text(yaml.safe_dump(config))
    done = _train(tmp_path, "--algo", "ppo", "--resume", str(run))
    assert f"checkpoint {newest.name} does not load" in done.stderr
    assert f"resuming from {older.name}" in done.stderr
    assert "Traceback" not in done.stderr
    resumed = runs.newest_checkpoint(run)
    assert int(resumed.name.split("_")[1]) >= 2048
    assert policies.load_policy(resumed / "model.zip").model.num_timesteps >= 2048

    # when no checkpoint loads, one line says so and the run folder is left as it was
    for checkpoint in runs.complete_checkpoints(run):
        (checkpoint / "model.zip").write_bytes(b"not a zip")
    before = sorted(p.relative_to(run) for p in run.rglob("*"))
    done = _run("--algo", "ppo", "--resume", str(run))
    assert done.returncode != 0 and "Traceback" not in done.stderr
    assert done.stderr.strip().splitlines()[-1].endswith("complete checkpoints loads")
    assert sorted(p.relative_to(run) for p in run.rglob("*")) == before


def test_residual_zero_init_and_critic_warmup(tmp_path):
    """Zero-init: the untrained residual is exactly 0. Warm-up: for its steps the actor
    does not move while the critic does, and afterwards the actor learns."""
    from stable_baselines3 import PPO

    _train(tmp_path, "--algo", "ppo", "--residual", "--residual-zero-init",
           "--residual-warmup", "1024", "--seed", "2", "--run-name", "warm", "--n-steps",
           "512", "--batch-size", "128", "--timesteps", "2048", "--checkpoint-freq", "512",
           "--keep-checkpoints", "4", "--eval-freq", "100000")
    run = tmp_path / "warm"
    config = yaml.safe_load((run / "config.yml").read_text())
    assert config["residual_zero_init"] is True and config["residual_warmup_steps"] == 1024
    # rollouts of 512 steps: the updates after the first two are held, the third is not
    # (the checkpoint of step N is written before the update of the rollout ending at N)
    models = {step: PPO.load(run / "checkpoints" / f"step_{step:010d}" / "model.zip",
                             device="cpu") for step in (512, 1024, 1536, 2048)}

    def weights(step, net):
        return np.concatenate([w.detach().numpy().ravel() for w in getattr(
            models[step].policy.mlp_extractor, net).parameters()])

    for step in (512, 1024, 1536):
        policy = models[step].policy
        assert not policy.action_net.weight.abs().sum() and not policy.action_net.bias.abs().sum()
        assert float(policy.log_std.detach()[0]) == -1.0  # the block's log_std_init
        np.testing.assert_array_equal(weights(step, "policy_net"), weights(512, "policy_net"))
    assert not np.array_equal(weights(1024, "value_net"), weights(512, "value_net"))
    assert models[2048].policy.action_net.weight.abs().sum() > 0
    assert not np.array_equal(weights(2048, "policy_net"), weights(512, "policy_net"))


def test_residual_flags_need_residual(tmp_path):
    cmd = [sys.executable, "-m", "train", "--env", ENV, "--algo", "ppo", "--log-dir",
           str(tmp_path), "--residual-warmup", "100"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=60,
                          cwd=Path(__file__).resolve().parents[1])
    assert done.returncode != 0 and "need --residual" in done.stderr


def test_hyperparams_overrides():
    from hopper_envs.train.recipe import parse_overrides

    block = {"learning_rate": 0.0003, "n_epochs": 10, "policy_kwargs": "dict()"}
    assert parse_overrides(["learning_rate=1e-4", "n_epochs=5"], block) == \
        {"learning_rate": 1e-4, "n_epochs": 5}
    with pytest.raises(ValueError, match="'lr': not a key of the block"):
        parse_overrides(["lr=1"], block)
    with pytest.raises(ValueError, match="not KEY=VALUE"):
        parse_overrides(["n_epochs"], block)
    # an argument of the algorithm that the block does not set
    from stable_baselines3 import PPO

    assert parse_overrides(["target_kl=0.01"], block, PPO) == {"target_kl": 0.01}
    with pytest.raises(ValueError, match="'lr': not a key of the block nor an argument of PPO"):
        parse_overrides(["lr=1"], block, PPO)


def test_zoo_schedules_decay_linearly_and_a_bad_one_is_named(tmp_path):
    import gymnasium as gym
    from stable_baselines3 import PPO

    from hopper_envs.train.recipe import algo_arguments

    kwargs = algo_arguments({"policy": "MlpPolicy", "n_envs": 1, "learning_rate": "lin_0.001",
                             "clip_range": "lin_0.2", "n_steps": 64, "batch_size": 32,
                             "n_epochs": 1})
    assert set(kwargs) == {"learning_rate", "clip_range", "n_steps", "batch_size", "n_epochs"}
    assert [kwargs["learning_rate"](p) for p in (1.0, 0.5, 0.0)] == [0.001, 0.0005, 0.0]
    model = PPO("MlpPolicy", gym.make("hopper_envs/VerticalHop-v0"), seed=0, device="cpu",
                **kwargs)
    model.learn(128)  # two updates, at half the steps left, then none
    assert model.policy.optimizer.param_groups[0]["lr"] == 0.0  # (a constant: 0.001)
    assert model.clip_range(0.5) == pytest.approx(0.1)
    assert algo_arguments({"learning_rate": 0.0003}) == {"learning_rate": 0.0003}
    for bad in ("exp_0.001", "lin_fast", "0.001"):
        with pytest.raises(ValueError, match=f"learning_rate='{bad}': a number, or lin_"):
            algo_arguments({"learning_rate": bad})
    # from the command line: refused before the run folder exists
    cmd = [sys.executable, "-m", "train", "--env", ENV, "--algo", "ppo", "--log-dir",
           str(tmp_path), "--run-name", "bad", "--hyperparams", "learning_rate=exp_1"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=120,
                          cwd=Path(__file__).resolve().parents[1])
    assert done.returncode != 0
    assert "learning_rate='exp_1': a number, or lin_<value>" in done.stderr
    assert not (tmp_path / "bad").exists()


def test_training_evaluations_are_evals_episodes_of_the_model(tmp_path):
    """The learning curve scores the episodes ``python -m eval --split validation`` plays
    (here in batch: two episodes), on the model as it was: the best model, saved by the
    first evaluation with its observation statistics, scores the same."""
    from hopper_envs.train.scoring import EVAL_SEED, score_episodes

    _train(tmp_path, "--algo", "ppo", "--seed", "2", "--run-name", "run", "--timesteps",
           "1024", "--eval-episodes", "2")
    curve = json.loads((tmp_path / "run" / "learning_curve.json").read_text())
    assert curve["timesteps"] == [1024]
    best = policies.LearnedPolicy(ENV, tmp_path / "run" / "best")
    scores = score_episodes(best.make_env(), best, ENV, 2)
    assert scores.pop("return") == curve["return"][0]
    for key, value in curve["metrics"][0].items():
        if key in scores:
            assert scores[key] == value, key
    assert EVAL_SEED == 5000  # the validation split's first seed


def test_the_action_cost_takes_the_policys_action_from_the_training_reward_alone(tmp_path):
    # ActionCost: reward - weight * sum(action^2) of the actions stepped, the env's own
    # reward (and its monitor's returns) unchanged; a run with action_cost records it and
    # its evaluations score the env's reward
    pytest.importorskip("stable_baselines3")
    import gymnasium as gym
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv

    from hopper_envs.train.vec_env import ActionCost

    def make():
        return make_vec_env(lambda: gym.make(ENV), n_envs=2, seed=3, vec_env_cls=DummyVecEnv)

    plain, costly = make(), ActionCost(make(), 0.5)
    plain.reset(), costly.reset()
    dim = plain.action_space.shape[0]
    actions = np.zeros((2, dim), dtype=np.float32)
    actions[0] = np.linspace(-1.0, 0.5, dim)  # row 1 acts 0: no cost
    for _ in range(3):
        plain.step_async(actions)
        _, r0, _, _ = plain.step_wait()
        costly.step_async(actions)
        _, r1, _, infos = costly.step_wait()
        expected = 0.5 * (actions.astype(np.float64) ** 2).sum(axis=1)
        np.testing.assert_allclose(r0 - r1, expected, rtol=1e-6)
        assert [i["action_cost"] for i in infos] == pytest.approx(expected.tolist())
    with pytest.raises(ValueError, match="action_cost"):
        ActionCost(make(), -1.0)
    _train(tmp_path, "--algo", "ppo", "--residual", "--seed", "0", "--run-name", "cost",
           "--timesteps", "1024", "--hyperparams", "action_cost=0.1")
    config = yaml.safe_load((tmp_path / "cost" / "config.yml").read_text())
    assert config["action_cost"] == 0.1


def test_drop_observations_leaves_the_named_fields_out_of_the_policys_input(tmp_path):
    # the recipe key builds the policy on the observation without the fields: the trained
    # policy's action does not move with them, and does with the others; the env's
    # observation is whole
    import torch

    from hopper_envs.train.features import ObservationSubset
    from hopper_envs.train.recipe import policy_arguments

    _train(tmp_path, "--algo", "ppo", "--seed", "0", "--run-name", "drop",
           "--timesteps", "1024", "--hyperparams",
           "drop_observations=[tail_angle, apex_estimate]")
    run = tmp_path / "drop"
    assert yaml.safe_load((run / "config.yml").read_text())["drop_observations"] == \
        ["tail_angle", "apex_estimate"]
    policy = policies.LearnedPolicy(ENV, run / "final")
    extractor = policy.loaded.model.policy.pi_features_extractor
    assert isinstance(extractor, ObservationSubset) and extractor.drop == (4, 7)
    env = policy.make_env()
    obs, _ = env.reset(seed=0)
    assert obs.shape == (9,)
    base = policy.loaded.model.policy.predict(obs, deterministic=True)[0]
    for index, moves in ((4, False), (7, False), (0, True), (5, True)):
        moved = obs.copy()
        moved[index] += 0.5
        action = policy.loaded.model.policy.predict(moved, deterministic=True)[0]
        assert (not np.array_equal(action, base)) is moves, index
    assert torch.equal(extractor(torch.arange(9.0)[None]),
                       torch.tensor([[0.0, 1, 2, 3, 5, 6, 8]]))
    # refused before the run folder exists: a field the env lacks, a clash with the
    # block's own extractor, bad indices
    cmd = [sys.executable, "-m", "train", "--env", ENV, "--algo", "ppo", "--log-dir",
           str(tmp_path), "--run-name", "bad", "--hyperparams", "drop_observations=[tail]"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=120,
                          cwd=Path(__file__).resolve().parents[1])
    assert done.returncode != 0 and not (tmp_path / "bad").exists()
    assert "drop_observations=['tail']: no observation field 'tail'; fields: torso_height" \
        in done.stderr
    with pytest.raises(ValueError, match="names its own features_extractor_class"):
        policy_arguments({"policy_kwargs": "dict(features_extractor_class=None)",
                          "drop_observations": ["tail_angle"]}, ENV)
    space = env.observation_space
    for drop, match in (([9], "in \\[0, 9\\)"), ([1, 1], "distinct"),
                        (list(range(9)), "leaves nothing")):
        with pytest.raises(ValueError, match=match):
            ObservationSubset(space, drop)
