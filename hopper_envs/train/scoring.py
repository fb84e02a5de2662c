"""Scoring during training: the validation episodes every evaluation plays, their task
metrics, the analytic baseline's score on the same episodes, and ``learning_curve.json``.

The episodes are those of ``python -m eval --split validation --episodes N``: seeds
``EVAL_SEED + i`` with commands spread over the range, so no test seed is ever seen while
training (``hopper_envs.protocol``).
"""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym

from hopper_envs.protocol import first_seed
from hopper_envs.rollout import command_grid, run_seeded, summarize
from hopper_envs.train.policies import BaselinePolicy

#: seed of the evaluations during training: the first validation seed (model selection's
#: split, hopper_envs/protocol.py); eval's test seeds start at 10000
EVAL_SEED = first_seed("validation")


class LearningCurve:
    """``learning_curve.json`` of a run: the evaluations' return and task metrics by env
    step, and the analytic baseline's on the same episodes (``baseline``); every ``add``
    rewrites the file atomically. A resumed run continues the file it finds."""

    def __init__(self, path: Path, env_id: str):
        self.path = Path(path)
        self.data = (json.loads(self.path.read_text()) if self.path.is_file()
                     else {"env_id": env_id, "timesteps": [], "return": [], "metrics": [],
                           "baseline": None})

    @property
    def baseline(self) -> dict | None:
        return self.data["baseline"]

    @baseline.setter
    def baseline(self, value: dict) -> None:
        self.data["baseline"] = value

    def add(self, timesteps: int, episode_return: float, metrics: dict) -> None:
        self.data["timesteps"].append(int(timesteps))
        self.data["return"].append(float(episode_return))
        self.data["metrics"].append({k: float(v) for k, v in metrics.items()})
        tmp = self.path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(self.data, indent=1))
        tmp.replace(self.path)

def training_episodes(policy, env_id: str, episodes: int, env: gym.Env | None = None):
    """The episodes the evaluations during training score: seeds ``EVAL_SEED + i`` (the
    validation split's first) with commands spread evenly over the range
    (``command_grid``), as ``python -m eval --split validation`` plays them; in batch where
    eval batches them. ``env`` plays them one by one (else ``policy.make_env()``)."""
    own = env is None
    env = policy.make_env() if own else env
    grid = command_grid(env, episodes)
    runs_ = run_seeded(policy, env_id, [EVAL_SEED + i for i in range(episodes)], grid, env)
    if own:
        env.close()
    return runs_

def score_episodes(env: gym.Env, policy, env_id: str, episodes: int) -> dict:
    """Mean return and task metrics of ``policy`` on ``training_episodes``."""
    runs_ = training_episodes(policy, env_id, episodes, env)
    env.close()
    summary = summarize(runs_, env_id)
    return {"return": summary["return_mean"],
            **{k: summary[k] for k in runs_[0].metrics if k in summary}}

def baseline_reference(env_id: str, env_kwargs: dict, episodes: int) -> dict:
    """The analytic baseline on the episodes the training evaluations score."""
    return score_episodes(gym.make(env_id, **env_kwargs), BaselinePolicy(env_id),
                          env_id, episodes)
