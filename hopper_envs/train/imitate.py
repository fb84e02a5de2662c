"""Behaviour cloning of the analytic baseline with DAgger: the start of a plain PPO policy.

    python -m train --env hopper_envs/ForwardHop-v0 --algo ppo --imitate --critic-warmup 100000

``--imitate`` fits the PPO policy's actor (its mean action) to the env's analytic baseline
before PPO starts, so that a plain network on the env's observation (no baseline inside,
unlike ``--residual``) starts where the controller is, and PPO fine-tunes from there:

1. **Round 0**: the baseline drives ``n_envs`` envs (``gym.make``, training seeds
   ``seed + i``) for ``steps`` env steps; every observation is recorded with the
   baseline's action.
2. **Rounds 1 ..** (DAgger, Ross et al. 2011): at each step the baseline acts with
   probability ``expert_decay ** round``, else the cloned policy does; the baseline still
   labels every visited state, so the data covers the states the policy itself drifts
   into. The controllers run at every step, so their internal state (phase, speed
   reference, integrators) follows the episode whoever acts.
3. After each round the actor is fitted to all the data so far: mean squared error of its
   mean action against the baseline's, Adam, ``epochs`` passes in shuffled batches of
   ``batch_size``. The observation statistics of the run's ``VecNormalize`` are set from
   the data, so the policy sees what PPO will feed it.

The cloned model is saved as the run's ``clone/`` (``model.zip``, ``vecnormalize.pkl``),
a candidate of ``python -m eval select`` beside PPO's checkpoints, and each round's figures
(episodes, falls, the fit's loss, its wall-clock seconds) go to ``imitation.json``. The
expert's env steps are not counted in PPO's ``num_timesteps``; ``imitation.json`` has
them.

**A residual** (``--residual --imitate``) already holds the baseline, so it is not fitted to
the baseline's actions but to the labels of a corrector of the final error
(``train.corrector``, on the envs of ``train.corrector.TERMINAL_ERROR``): its output
starts at zero (the baseline alone), the policy flies every episode of every round, and
each round's ``steps`` env steps are whole episodes from training seeds, labelled in
``workers`` processes (``expert_decay`` has no use there).

The controllers keep state the observation does not show (the Raibert controller's slewed
speed reference and speed integral, the pump's apex memory), so the clone approximates a
function of the observation alone; ``imitation.json`` and the validation figures say how
close it gets. Only PPO policies clone (SAC's squashed actor is another parametrisation).
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch

from hopper_envs import baselines
from hopper_envs.train.actor import actor_mean, actor_parameters, zero_residual_output
@dataclass(frozen=True)
class ImitationSettings:
    """How ``--imitate`` clones the baseline (``config.yml``'s ``imitate`` mapping).

    Attributes:
        rounds: DAgger rounds; round 0 is the baseline alone.
        steps: env steps collected per round, over all the envs.
        epochs: passes over all the data after each round.
        batch_size: samples per gradient step.
        learning_rate: Adam's step size.
        expert_decay: the baseline acts with probability ``expert_decay ** round``.
        workers: processes that label a residual's episodes (``train.corrector``); the
            labels do not depend on it.
    """

    rounds: int = 4
    steps: int = 100_000
    epochs: int = 10
    batch_size: int = 512
    learning_rate: float = 1e-3
    expert_decay: float = 0.5
    workers: int = 1

    def __post_init__(self):
        for name in ("rounds", "steps", "epochs", "batch_size", "workers"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"imitate {name} must be an integer >= 1, got {value!r}")
        if not (_is_number(self.learning_rate) and 0.0 < self.learning_rate < math.inf):
            raise ValueError("imitate learning_rate must be a number in (0, inf), "
                             f"got {self.learning_rate!r}")
        if not (_is_number(self.expert_decay) and 0.0 <= self.expert_decay <= 1.0):
            raise ValueError("imitate expert_decay must be a number in [0, 1], "
                             f"got {self.expert_decay!r}")

    @classmethod
    def from_config(cls, mapping: dict | None) -> "ImitationSettings":
        """From ``config.yml``'s ``imitate`` mapping (missing keys take the defaults);
        ``ValueError`` naming an unknown key or a bad value."""
        mapping = dict(mapping or {})
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(mapping) - known)
        if unknown:
            raise ValueError(f"imitate: unknown keys {unknown}; known: {sorted(known)}")
        return cls(**mapping)


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


class Collector:
    """``n`` envs of ``env_id``, each with its baseline controller, seeded ``seed + i``."""

    def __init__(self, env_id: str, env_kwargs: dict, n: int, seed: int,
                 rng: np.random.Generator):
        self.envs = [gym.make(env_id, **env_kwargs) for _ in range(n)]
        self.controllers = [baselines.make_baseline(env_id, e.unwrapped) for e in self.envs]
        self.rng = rng
        self.obs = np.stack([e.reset(seed=seed + i)[0] for i, e in enumerate(self.envs)])
        for c in self.controllers:
            c.reset()

    def run(self, steps: int, expert_probability: float, act) -> dict:
        """Step every env ``steps // n`` times (at least once), the baseline acting with
        ``expert_probability`` and ``act(observations) -> actions`` otherwise; returns the
        observations, the baseline's labels and the episodes that ended."""
        n = len(self.envs)
        rows = max(1, steps // n)
        observations, labels = [], []
        ended = falls = 0
        for _ in range(rows):
            label = np.stack([c.act(e.unwrapped) for c, e in zip(self.controllers, self.envs)])
            action = label
            if expert_probability < 1.0:
                expert = self.rng.random(n) < expert_probability
                action = np.where(expert[:, None], label, act(self.obs))
            observations.append(self.obs.copy())
            labels.append(label)
            for i, env in enumerate(self.envs):
                obs, _, terminated, truncated, _ = env.step(action[i])
                if terminated or truncated:
                    ended += 1
                    falls += bool(terminated)
                    obs, _ = env.reset()
                    self.controllers[i].reset()
                self.obs[i] = obs
        return {"observations": np.concatenate(observations), "labels": np.concatenate(labels),
                "episodes_ended": ended, "terminated": falls, "env_steps": rows * n}

    def close(self) -> None:
        for env in self.envs:
            env.close()


def fit(policy, inputs: np.ndarray, targets: np.ndarray, settings: ImitationSettings,
        generator: torch.Generator, optimizer: torch.optim.Optimizer) -> float:
    """``settings.epochs`` passes of mean squared error between the actor's mean on the
    normalised ``inputs`` and the baseline's ``targets``; the last epoch's mean loss."""
    x = torch.as_tensor(inputs, dtype=torch.float32)
    y = torch.as_tensor(targets, dtype=torch.float32)
    policy.set_training_mode(True)
    for _ in range(settings.epochs):
        order = torch.randperm(len(x), generator=generator)
        loss_sum, batches = 0.0, 0
        for start in range(0, len(x), settings.batch_size):
            index = order[start:start + settings.batch_size]
            loss = torch.nn.functional.mse_loss(actor_mean(policy, x[index]), y[index])
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            loss_sum, batches = loss_sum + loss.item(), batches + 1
        loss_sum /= batches
    policy.set_training_mode(False)
    return loss_sum


def clone(model, vec_normalize, env_id: str, env_kwargs: dict, n_envs: int, seed: int,
          settings: ImitationSettings, run_dir: Path, progress: bool = False,
          residual_scale: float | None = None) -> dict:
    """Fit ``model``'s actor to the baseline of ``env_id`` by DAgger (module docstring), or
    a residual's of ``residual_scale`` to the corrector's labels (``train.corrector``; its
    output is zeroed first), and set ``vec_normalize``'s observation statistics (when not
    None) from the data; save the clone as ``run_dir/clone`` and the rounds' record as
    ``run_dir/imitation.json``."""
    policy = model.policy
    generator = torch.Generator().manual_seed(int(seed))
    optimizer = torch.optim.Adam(actor_parameters(policy), lr=settings.learning_rate)
    if residual_scale is None:
        collector = Collector(env_id, env_kwargs, n_envs, seed, np.random.default_rng(seed))
    else:
        from hopper_envs.train.corrector import CorrectorCollector

        zero_residual_output(model)
        episode_steps = gym.spec(env_id).max_episode_steps
        per_round = max(1, settings.steps // episode_steps)
        collector = CorrectorCollector(env_id, env_kwargs, residual_scale, seed,
                                       settings.rounds * per_round, settings.workers)
    inputs: list[np.ndarray] = []
    targets: list[np.ndarray] = []

    def normalize(obs: np.ndarray) -> np.ndarray:
        return vec_normalize.normalize_obs(obs) if vec_normalize is not None else obs

    def act(obs: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            return actor_mean(policy, torch.as_tensor(normalize(obs),
                                                      dtype=torch.float32)).numpy()

    record = {"settings": asdict(settings), "n_envs": n_envs, "seed": seed, "rounds": [],
              "expert": "baseline" if residual_scale is None else "corrector"}
    rounds = range(settings.rounds)
    if progress:
        from tqdm import tqdm

        rounds = tqdm(rounds, desc="imitate", unit="round")
    try:
        for k in rounds:
            started = time.perf_counter()
            if residual_scale is None:
                probability = settings.expert_decay ** k
                data = collector.run(settings.steps, probability, act)
            else:  # the policy flies: its mean on VecNormalize's statistics so far
                from hopper_envs.train.corrector import ActorMean

                probability = 0.0
                data = collector.run(per_round, ActorMean(policy, vec_normalize))
            inputs.append(data["observations"])
            targets.append(data["labels"])
            raw = np.concatenate(inputs)
            if vec_normalize is not None:  # the statistics of every state seen so far
                vec_normalize.obs_rms.mean = raw.mean(axis=0)
                vec_normalize.obs_rms.var = raw.var(axis=0)
                vec_normalize.obs_rms.count = float(len(raw))
            loss = fit(policy, normalize(raw), np.concatenate(targets), settings,
                       generator, optimizer)
            record["rounds"].append({
                "round": k, "expert_probability": probability,
                "env_steps": data["env_steps"], "samples": len(raw),
                "episodes_ended": data["episodes_ended"], "terminated": data["terminated"],
                "loss": loss, "seconds": time.perf_counter() - started,
                **({"final_error_mean": data["final_error_mean"]}
                   if "final_error_mean" in data else {})})
    finally:
        collector.close()
    record["env_steps"] = sum(r["env_steps"] for r in record["rounds"])
    record["seconds"] = sum(r["seconds"] for r in record["rounds"])
    folder = Path(run_dir) / "clone"
    folder.mkdir(parents=True, exist_ok=True)
    model.save(folder / "model.zip")
    if vec_normalize is not None:
        vec_normalize.save(str(folder / "vecnormalize.pkl"))
    (Path(run_dir) / "imitation.json").write_text(json.dumps(record, indent=2) + "\n")
    return record
