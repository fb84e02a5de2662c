"""The callbacks of an SB3 run: evaluation on the validation episodes with the task's
metrics, the residual's zero start, the critic warm-up, the reward terms' log, atomic
checkpoints and the best model's normalisation statistics.

``RunCheckpointCallback`` is this suite's (atomic, with VecNormalize and the replay
buffer, pruned), not SB3's ``CheckpointCallback``.
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np
import torch
from stable_baselines3.common.callbacks import BaseCallback, EvalCallback

from hopper_envs.train import runs
from hopper_envs.train.actor import actor_parameters, zero_residual_output
from hopper_envs.train.loading import LoadedPolicy
from hopper_envs.train.policies import LearnedPolicy
from hopper_envs.train.scoring import LearningCurve, baseline_reference, training_episodes


class TaskMetricEvalCallback(EvalCallback):
    """EvalCallback on the same episodes every time, also logging the env's task metrics.

    Every evaluation scores the current model (deterministic, with the training
    VecNormalize's current observation statistics) on the episodes of
    ``training_episodes``: seeds ``EVAL_SEED + i`` with commands spread over the range,
    the episodes ``python -m eval --split validation --episodes N`` plays, in batch where
    it batches them (``hopper_envs.rollout.run_seeded``). The task metrics of the task's
    ``TaskSpec`` (e.g. ``apex_error_m``) are logged as ``eval/<metric>`` and written to
    ``learning_curve.json`` together with the analytic baseline's score on the same
    episodes; the returns and lengths go to ``evaluations.npz`` and the best mean return's
    model to ``best/``, as SB3's EvalCallback writes them.
    """

    def __init__(self, env_id: str, env_kwargs: dict, curve_path: Path, run_dir: Path,
                 meta: dict, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.env_id, self.env_kwargs = env_id, env_kwargs
        self.run_dir, self.meta = run_dir, meta
        self.curve = LearningCurve(curve_path, env_id)

    def current_policy(self) -> LearnedPolicy:
        """The model as it is now, with the observation statistics it trains on."""
        normalizer = self.model.get_vec_normalize_env()
        mean = var = None
        clip_obs, epsilon = 10.0, 1e-8
        if normalizer is not None:
            if normalizer.norm_obs:
                mean, var = normalizer.obs_rms.mean.copy(), normalizer.obs_rms.var.copy()
            clip_obs, epsilon = float(normalizer.clip_obs), float(normalizer.epsilon)
        loaded = LoadedPolicy(self.model, mean, var, clip_obs, epsilon, self.meta,
                                       self.run_dir, self.run_dir)
        return LearnedPolicy(self.env_id, self.run_dir, loaded=loaded)

    def _on_step(self) -> bool:
        if not (self.eval_freq > 0 and self.n_calls % self.eval_freq == 0):
            return True
        if self.curve.baseline is None:
            self.curve.baseline = baseline_reference(self.env_id, self.env_kwargs,
                                                     self.n_eval_episodes)
        episodes = training_episodes(self.current_policy(), self.env_id,
                                     self.n_eval_episodes)
        returns = [e.episode_return for e in episodes]
        lengths = [len(e.steps) for e in episodes]
        self.evaluations_timesteps.append(self.num_timesteps)
        self.evaluations_results.append(returns)
        self.evaluations_length.append(lengths)
        if self.log_path is not None:
            np.savez(self.log_path, timesteps=self.evaluations_timesteps,
                     results=self.evaluations_results, ep_lengths=self.evaluations_length)
        mean_reward = float(np.mean(returns))
        self.last_mean_reward = mean_reward
        metrics = {k: float(np.mean([e.metrics[k] for e in episodes]))
                   for k in episodes[0].metrics}
        if self.verbose >= 1:
            print(f"Eval num_timesteps={self.num_timesteps}, "
                  f"episode_reward={mean_reward:.2f} +/- {np.std(returns):.2f}")
        self.logger.record("eval/mean_reward", mean_reward)
        self.logger.record("eval/mean_ep_length", float(np.mean(lengths)))
        for key, value in metrics.items():
            self.logger.record(f"eval/{key}", value)
        self.logger.record("time/total_timesteps", self.num_timesteps, exclude="tensorboard")
        self.logger.dump(self.num_timesteps)
        self.curve.add(self.num_timesteps, mean_reward, metrics)
        if mean_reward > self.best_mean_reward:
            if self.best_model_save_path is not None:
                self.model.save(str(Path(self.best_model_save_path) / "best_model"))
            self.best_mean_reward = mean_reward
            if self.callback_on_new_best is not None:
                return self.callback_on_new_best.on_step()
        return True


class ZeroResidualInit(BaseCallback):
    """``zero_residual_output`` when a fresh run starts to learn: ``--residual-zero-init``
    as a callback, which is how rl-baselines3-zoo runs a recipe with ``residual_zero_init``
    (``train/zoo.py``). Nothing draws from the model's random generators between its
    construction and this, so the run is the one that zeroing after construction gives."""

    def _on_training_start(self) -> None:
        if self.model.num_timesteps == 0:
            zero_residual_output(self.model)

    def _on_step(self) -> bool:
        return True

class CriticWarmup(BaseCallback):
    """Critic warm-up of a PPO run: for the first ``steps`` env steps the actor's
    parameters are frozen, so the updates fit the value function (and VecNormalize its
    statistics) to the returns of the policy as it starts; then the actor learns too. In a
    residual run (``scale`` given) the residual scale is also held at 0, so every env acts
    as its baseline whatever the policy samples, and goes back to ``scale`` afterwards; an
    ``--imitate`` run (``scale`` None) warms the critic up on its clone. A resumed run past
    ``steps`` is unaffected."""

    def __init__(self, steps: int, scale: float | None):
        super().__init__()
        self.steps, self.holding = int(steps), False
        self.scale = None if scale is None else float(scale)

    def _actor_parameters(self):
        policy = self.model.policy
        yield from actor_parameters(policy)
        if isinstance(getattr(policy, "log_std", None), torch.nn.Parameter):
            yield policy.log_std

    def _hold(self, hold: bool) -> None:
        if self.scale is not None:
            self.training_env.env_method("set_scale", 0.0 if hold else self.scale)
        for parameter in self._actor_parameters():
            parameter.requires_grad_(not hold)
        self.holding = hold

    def _on_training_start(self) -> None:
        if self.steps and self.model.num_timesteps < self.steps:
            self._hold(True)

    def _on_rollout_start(self) -> None:
        if self.holding and self.model.num_timesteps >= self.steps:
            self._hold(False)

    def _on_step(self) -> bool:
        return True

class RewardTermLogger(BaseCallback):
    """Log the mean of every ``info["reward_<term>"]`` as ``reward/<term>``."""

    def __init__(self):
        super().__init__()
        self._sums: dict[str, float] = defaultdict(float)
        self._count = 0

    def _on_step(self) -> bool:
        for info in self.locals.get("infos", ()):
            for key, value in info.items():
                if key.startswith("reward_"):
                    self._sums[key[len("reward_"):]] += float(value)
            self._count += 1
        return True

    def _on_rollout_end(self) -> None:
        if self._count:
            for term, total in self._sums.items():
                self.logger.record(f"reward/{term}", total / self._count)
        self._sums.clear()
        self._count = 0

class RunCheckpointCallback(BaseCallback):
    """Atomic checkpoints (model, VecNormalize, replay buffer) every ``freq`` env steps."""

    def __init__(self, run_dir: Path, freq: int, keep: int, replay_buffer: bool):
        super().__init__()
        self.run_dir, self.freq, self.keep = Path(run_dir), int(freq), int(keep)
        self.replay_buffer = replay_buffer
        self._next = None

    def _on_step(self) -> bool:
        if self._next is None:
            self._next = (self.num_timesteps // self.freq + 1) * self.freq
        if self.num_timesteps >= self._next:
            runs.write_checkpoint(self.run_dir / "checkpoints", self.num_timesteps, self.model,
                                  self.model.get_vec_normalize_env(), self.replay_buffer)
            runs.prune_checkpoints(self.run_dir, self.keep)
            self._next += self.freq
        return True

class SaveVecNormalize(BaseCallback):
    """Save the training VecNormalize statistics next to EvalCallback's best model."""

    def __init__(self, folder: Path):
        super().__init__()
        self.folder = Path(folder)

    def _on_step(self) -> bool:
        vec = self.model.get_vec_normalize_env()
        if vec is not None:
            self.folder.mkdir(parents=True, exist_ok=True)
            tmp = self.folder / ".vecnormalize.pkl.tmp"
            vec.save(str(tmp))
            tmp.replace(self.folder / "vecnormalize.pkl")
        return True
