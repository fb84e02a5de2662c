"""``--imitate``: behaviour cloning of the baseline with DAgger, then PPO (train/imitate.py)."""

import json
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch
import yaml

from hopper_envs import baselines
from hopper_envs.eval.select import candidates
from hopper_envs.train import policies
from hopper_envs.train.imitate import Collector, ImitationSettings, actor_mean

ENV = "hopper_envs/VerticalHop-v0"
ROOT = Path(__file__).resolve().parents[1]


def _train(tmp_path, *extra, check=True):
    cmd = [sys.executable, "-m", "train", "--env", ENV, "--algo", "ppo", "--log-dir",
           str(tmp_path), "--n-envs", "2", "--no-progress-bar", "--eval-freq", "100000",
           *extra]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=ROOT)
    if check:
        assert done.returncode == 0, done.stderr[-3000:]
    return done


def _baseline_states(seed: int, steps: int):
    """Observations of the baseline's own episode, with its actions."""
    env = gym.make(ENV)
    controller = baselines.make_baseline(ENV, env.unwrapped)
    obs, _ = env.reset(seed=seed)
    controller.reset()
    states, actions = [], []
    for _ in range(steps):
        action = controller.act(env.unwrapped)
        states.append(obs)
        actions.append(action)
        obs, *_ = env.step(action)
    return np.array(states), np.array(actions)


def _clone_error(folder: Path, states, actions) -> float:
    """Mean squared error of the model's deterministic action against the baseline's."""
    policy = policies.load_policy(folder)
    return float(np.mean((np.clip(policy.act_batch(states), -1, 1) - actions) ** 2))


@pytest.fixture(scope="module")
def imitate_run(tmp_path_factory):
    tmp_path = tmp_path_factory.mktemp("imitate")
    _train(tmp_path, "--imitate", "--critic-warmup", "1024", "--seed", "3", "--run-name",
           "bc", "--n-steps", "256", "--batch-size", "128", "--timesteps", "2048",
           "--checkpoint-freq", "512", "--keep-checkpoints", "4",
           "--hyperparams", "imitate={steps: 6000, rounds: 2, epochs: 20}")
    return tmp_path / "bc"


def test_clone_acts_as_the_baseline(imitate_run):
    """On states of a baseline episode of another seed, the clone's action is far closer
    to the baseline's than the untrained policy's is; the run records its rounds and sets
    the observation statistics from the cloning data."""
    record = json.loads((imitate_run / "imitation.json").read_text())
    assert [r["expert_probability"] for r in record["rounds"]] == [1.0, 0.5]
    assert record["env_steps"] == 12000 and record["rounds"][-1]["samples"] == 12000
    config = yaml.safe_load((imitate_run / "config.yml").read_text())
    assert config["imitate"]["steps"] == 6000 and config["imitate"]["epochs"] == 20
    assert config["imitate"]["batch_size"] == ImitationSettings().batch_size  # a default
    assert config["critic_warmup_steps"] == 1024

    states, actions = _baseline_states(seed=4000, steps=2000)
    clone = _clone_error(imitate_run / "clone", states, actions)
    untrained = float(np.mean((0.0 - actions) ** 2))  # the untrained mean is about 0
    assert clone < 0.2 * untrained, (clone, untrained)
    stats = policies.load_policy(imitate_run / "clone")
    assert stats.obs_mean is not None and np.all(stats.obs_var > 0)
    assert ("clone", imitate_run / "clone") in candidates(imitate_run)


def test_critic_warmup_freezes_the_cloned_actor(imitate_run):
    """Through the warm-up the actor stays the clone, bit for bit, while the critic
    learns; afterwards PPO moves the actor."""
    from stable_baselines3 import PPO

    def actor(path):
        policy = PPO.load(path, device="cpu").policy
        return np.concatenate([p.detach().numpy().ravel() for p in (
            *policy.mlp_extractor.policy_net.parameters(), *policy.action_net.parameters(),
            policy.log_std)])

    def critic(path):
        policy = PPO.load(path, device="cpu").policy
        return np.concatenate([p.detach().numpy().ravel()
                               for p in policy.mlp_extractor.value_net.parameters()])

    step = {s: imitate_run / "checkpoints" / f"step_{s:010d}" / "model.zip"
            for s in (512, 1024, 1536, 2048)}
    clone = imitate_run / "clone" / "model.zip"
    # rollouts of 2 x 256 steps: the updates after the first two are held, the third is
    # not (the checkpoint of step N is written before the update of the rollout ending at N)
    for s in (512, 1024, 1536):
        np.testing.assert_array_equal(actor(step[s]), actor(clone))
    assert not np.array_equal(critic(step[1024]), critic(clone))
    assert not np.array_equal(actor(step[2048]), actor(clone))


def test_collector_follows_the_mixture():
    """With probability 1 the baseline acts (its episode, bit for bit); with 0 the given
    policy does, and the baseline only labels."""
    rng = np.random.default_rng(0)
    expert = Collector(ENV, {}, 1, 7, rng).run(300, 1.0, act=None)
    states, actions = _baseline_states(seed=7, steps=300)
    np.testing.assert_array_equal(expert["observations"], states)
    np.testing.assert_array_equal(expert["labels"], actions)
    still = Collector(ENV, {}, 1, 7, rng).run(300, 0.0, act=lambda o: np.zeros((len(o), len(actions[0]))))
    np.testing.assert_array_equal(still["observations"][0], states[0])
    assert not np.array_equal(still["observations"][-1], states[-1])
    assert still["labels"].shape == actions.shape


def test_actor_mean_is_the_deterministic_action(imitate_run):
    from stable_baselines3 import PPO

    model = PPO.load(imitate_run / "clone" / "model.zip", device="cpu")
    obs = np.random.default_rng(0).normal(size=(5, model.observation_space.shape[0]))
    with torch.no_grad():
        mean = actor_mean(model.policy, torch.as_tensor(obs, dtype=torch.float32)).numpy()
    np.testing.assert_allclose(model.predict(obs.astype(np.float32), deterministic=True)[0],
                               mean, rtol=1e-6, atol=1e-7)


@pytest.mark.parametrize("flags, message", [
    (["--imitate", "--residual"], "--residual --imitate: hopper_envs/VerticalHop-v0 has no "
                                  "final-error corrector"),
    (["--imitate", "--algo", "sac"], "--imitate fits a PPO policy: not with --algo sac"),
    (["--imitate", "--engine", "rllib"], "--imitate is for --engine sb3"),
    (["--critic-warmup", "100"], "--critic-warmup needs --imitate"),
    (["--imitate", "--hyperparams", "imitate={rounds: 0}"], "rounds must be an integer >= 1"),
    (["--imitate", "--hyperparams", "imitate={step: 10}"], "unknown keys ['step']"),
])
def test_bad_imitate_flags(tmp_path, flags, message):
    done = _train(tmp_path, *flags, "--timesteps", "256", check=False)
    assert done.returncode != 0 and message in done.stderr, done.stderr[-2000:]
    assert "Traceback" not in done.stderr
    assert not any(tmp_path.iterdir())  # no run folder left behind


def test_settings_checks():
    with pytest.raises(ValueError, match="expert_decay"):
        ImitationSettings(expert_decay=1.5)
    with pytest.raises(ValueError, match="learning_rate"):
        ImitationSettings(learning_rate=0)
    assert ImitationSettings.from_config({"steps": 10}).steps == 10
