"""Run folders: layout, atomic checkpoints, and loading a trained policy for evaluation.

A run folder holds::

    run.json            what eval needs: env id, env kwargs, algo, residual and scale
    config.yml          the hyperparameters used;  args.yml  the CLI arguments
    command.txt         the exact command line
    checkpoints/step_<N>/{model.zip, vecnormalize.pkl[, replay_buffer.pkl], COMPLETE}
    best/{model.zip, vecnormalize.pkl}   final/{model.zip, vecnormalize.pkl}
    evaluations.npz     EvalCallback learning curve;  tb/  TensorBoard logs

A checkpoint is written into a hidden temporary folder and renamed into place once
complete, and only folders with a ``COMPLETE`` marker are ever resumed from.
"""

from __future__ import annotations

import json
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import numpy as np

import hopper_envs  # noqa: F401  (registers the environments)
from baselines.residual import BaselineResidual

COMPLETE = "COMPLETE"


def make_env(env_id: str, env_kwargs: dict | None = None, residual: bool = False,
             residual_scale: float = 0.0, **make_kwargs) -> gym.Env:
    """``gym.make`` the env, wrapped in the residual on its baseline when ``residual``."""
    env = gym.make(env_id, **(env_kwargs or {}), **make_kwargs)
    return BaselineResidual(env, residual_scale) if residual else env


def write_checkpoint(folder: Path, step: int, model, vec_normalize, replay_buffer: bool) -> Path:
    """Write a complete checkpoint atomically; return its folder."""
    folder.mkdir(parents=True, exist_ok=True)
    final = folder / f"step_{step:010d}"
    tmp = folder / f".tmp_step_{step:010d}"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    model.save(tmp / "model.zip")
    if vec_normalize is not None:
        vec_normalize.save(str(tmp / "vecnormalize.pkl"))
    if replay_buffer:
        model.save_replay_buffer(tmp / "replay_buffer.pkl")
    (tmp / COMPLETE).write_text(json.dumps({"num_timesteps": int(step)}))
    shutil.rmtree(final, ignore_errors=True)
    os.replace(tmp, final)
    return final


def complete_checkpoints(run_dir: Path) -> list[Path]:
    """The complete checkpoint folders of ``run_dir``, newest first."""
    folder = Path(run_dir) / "checkpoints"
    done = [p for p in folder.glob("step_*") if (p / COMPLETE).is_file()] \
        if folder.is_dir() else []
    return sorted(done, key=lambda p: int(p.name.split("_")[1]), reverse=True)


def newest_checkpoint(run_dir: Path) -> Path | None:
    """The newest complete checkpoint folder of ``run_dir``, or None."""
    done = complete_checkpoints(run_dir)
    return done[0] if done else None


def run_folder_of(path: Path) -> Path | None:
    """The run folder (the one with ``run.json``) that holds ``path``: the path itself, or
    the folder of a model inside it (``final/``, ``best/``, ``checkpoints/step_N/``)."""
    path = Path(path).resolve()
    folders = [path, *path.parents] if path.is_dir() else list(path.parents)
    return next((folder for folder in folders[:3] if (folder / "run.json").is_file()), None)


def prune_checkpoints(run_dir: Path, keep: int) -> None:
    """Delete all but the newest ``keep`` complete checkpoints."""
    folder = Path(run_dir) / "checkpoints"
    done = sorted((p for p in folder.glob("step_*") if (p / COMPLETE).is_file()),
                  key=lambda p: int(p.name.split("_")[1]))
    for old in done[:-keep]:
        shutil.rmtree(old, ignore_errors=True)


@dataclass
class LoadedPolicy:
    """A trained policy with what it needs to act: model, obs normalisation, env recipe."""

    model: object
    obs_mean: np.ndarray | None
    obs_var: np.ndarray | None
    clip_obs: float
    epsilon: float
    meta: dict
    run_dir: Path | None = None  #: the run folder the model belongs to
    folder: Path | None = None  #: the folder of the model (``final``, ``checkpoints/step_N``)

    def normalize(self, observation: np.ndarray) -> np.ndarray:
        if self.obs_mean is None:
            return observation
        z = (observation - self.obs_mean) / np.sqrt(self.obs_var + self.epsilon)
        return np.clip(z, -self.clip_obs, self.clip_obs)

    def act(self, observation: np.ndarray) -> np.ndarray:
        action, _ = self.model.predict(self.normalize(observation), deterministic=True)
        return action

    def make_env(self, **make_kwargs) -> gym.Env:
        m = self.meta
        return make_env(m["env_id"], m.get("env_kwargs"), m["residual"],
                        m.get("residual_scale", 0.0), **make_kwargs)


def load_policy(path: str | Path, subdir: str = "final") -> LoadedPolicy:
    """Load a run folder (its ``final`` model by default), a model folder inside one
    (``best``, ``checkpoints/step_N``) or a ``model.zip`` anywhere in it.

    Raises ``FileNotFoundError`` when ``path`` is none of these and ``ValueError`` when the
    model or its normalisation statistics do not load (e.g. a truncated file); both name
    ``path``.
    """
    import pickle

    from stable_baselines3 import PPO, SAC

    path = Path(path)
    run_dir = run_folder_of(path) if path.exists() else None
    if run_dir is None:
        what = "no run.json in it or the folders above" if path.exists() else "no such file"
        raise FileNotFoundError(f"policy={str(path)!r}: not a run folder, a model folder or "
                                f"a model .zip of one ({what})")
    if path.is_dir():
        folder = path / subdir if path.resolve() == run_dir and (path / subdir).is_dir() \
            else path
        zip_file = next((folder / n for n in ("model.zip", "best_model.zip")
                         if (folder / n).is_file()), None)
    else:
        folder, zip_file = path.parent, path
    if zip_file is None:
        raise FileNotFoundError(f"policy={str(path)!r}: no model.zip in {folder}")
    meta = json.loads((run_dir / "run.json").read_text())
    algo = {"ppo": PPO, "sac": SAC}[meta["algo"]]
    try:
        model = algo.load(zip_file, device="cpu")
    except Exception as exc:  # SB3 raises what zipfile, torch or pickle raise
        raise ValueError(f"policy={str(path)!r}: {zip_file} does not load "
                         f"({type(exc).__name__}: {exc})") from exc
    mean = var = None
    clip_obs, epsilon = 10.0, 1e-8
    stats = folder / "vecnormalize.pkl"
    if stats.is_file():
        try:
            with open(stats, "rb") as f:
                vec = pickle.load(f)
        except Exception as exc:
            raise ValueError(f"policy={str(path)!r}: {stats} does not load "
                             f"({type(exc).__name__}: {exc})") from exc
        if vec.norm_obs:
            mean, var = vec.obs_rms.mean.copy(), vec.obs_rms.var.copy()
        clip_obs, epsilon = float(vec.clip_obs), float(vec.epsilon)
    return LoadedPolicy(model, mean, var, clip_obs, epsilon, meta, run_dir, folder)
