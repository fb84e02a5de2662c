"""Policies that eval runs through one loop: baseline, zero, random and learned runs."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np

import hopper_envs  # noqa: F401
from baselines import make_baseline

SHIPPED = Path(__file__).resolve().parent / "policies"


class Policy:
    """``make_env()`` builds the env the policy acts in; ``act(env, obs)`` one action."""

    name = "policy"

    def __init__(self, env_id: str):
        self.env_id = env_id

    def make_env(self, **make_kwargs) -> gym.Env:
        return gym.make(self.env_id, **make_kwargs)

    def reset(self, env: gym.Env, seed: int) -> None:
        pass

    def act(self, env: gym.Env, observation: np.ndarray) -> np.ndarray:
        raise NotImplementedError


class BaselinePolicy(Policy):
    name = "baseline"

    def reset(self, env, seed):
        self.controller = make_baseline(self.env_id, env.unwrapped)

    def act(self, env, observation):
        return self.controller.act(env.unwrapped)


class ZeroPolicy(Policy):
    name = "zero"

    def act(self, env, observation):
        return np.zeros(env.action_space.shape, dtype=np.float32)


class RandomPolicy(Policy):
    name = "random"

    def reset(self, env, seed):
        env.action_space.seed(seed)

    def act(self, env, observation):
        return env.action_space.sample()


class LearnedPolicy(Policy):
    """A trained run (its folder, a model folder in it, or a model zip); residual runs act
    through their ResidualWrapper.

    The policy is named after its run folder, with ``@<model folder>`` when it is not the
    run's default model (``RUN@best``, ``RUN@step_0000050000``).
    """

    def __init__(self, env_id: str, path: str | Path, name: str | None = None):
        super().__init__(env_id)
        from train.runs import load_policy

        try:
            self.loaded = load_policy(path)
        except FileNotFoundError as exc:
            raise ValueError(str(exc)) from None
        if self.loaded.meta["env_id"] != env_id:
            raise ValueError(f"policy {path} was trained on {self.loaded.meta['env_id']}, "
                             f"not {env_id}")
        self.path = Path(path)
        run_dir, folder = self.loaded.run_dir, self.loaded.folder
        default = folder.resolve() in (run_dir, run_dir / "final") \
            and (self.path.is_dir() or self.path.name == "model.zip")
        self.name = name or (run_dir.name if default else f"{run_dir.name}@{folder.name}")

    @property
    def learning_curve(self) -> Path:
        """The run's ``learning_curve.json`` (it may not exist)."""
        return self.loaded.run_dir / "learning_curve.json"

    def make_env(self, **make_kwargs):
        return self.loaded.make_env(**make_kwargs)

    def act(self, env, observation):
        return self.loaded.act(observation)


def shipped_runs(env_id: str) -> list[Path]:
    """Run folders shipped for ``env_id`` under ``eval/policies/<EnvName>/``."""
    folder = SHIPPED / env_id.split("/")[-1]
    return sorted(p for p in folder.iterdir() if (p / "run.json").is_file()) \
        if folder.is_dir() else []


def resolve(env_id: str, spec: str) -> list[Policy]:
    """``baseline``, ``zero``, ``random``, ``shipped`` (every shipped run) or a path."""
    simple = {"baseline": BaselinePolicy, "zero": ZeroPolicy, "random": RandomPolicy}
    if spec in simple:
        return [simple[spec](env_id)]
    if spec == "shipped":
        runs = shipped_runs(env_id)
        if not runs:
            raise ValueError(f"--policy shipped: no shipped policy for {env_id} in {SHIPPED}")
        return [LearnedPolicy(env_id, run) for run in runs]
    if not Path(spec).exists():
        raise ValueError(f"--policy {spec!r}: not baseline|zero|random|shipped "
                         "nor an existing run folder or .zip")
    return [LearnedPolicy(env_id, spec)]
