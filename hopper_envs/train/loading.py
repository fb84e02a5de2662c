"""Loading a trained run: ``load_policy`` takes a run folder, a model folder inside one or a
model ``.zip`` and gives a ``LoadedPolicy`` (model, observation normalisation, recipe),
dispatching on the run's engine (``ENGINE_LOADERS``: SB3 here, RLlib by reference, so no
engine imports another). No torch or stable-baselines3 import until a policy is loaded.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path

import gymnasium as gym
import numpy as np

from hopper_envs._legacy import legacy_module_names
from hopper_envs.tasks import load_reference
from hopper_envs.train.envs import EnvRecipe
from hopper_envs.train.runs import run_folder_of

#: the loader of a run of each ``--engine`` other than SB3's, ``"module:attr"`` (imported
#: when such a run is loaded): ``loader(path, run_dir, meta, subdir) -> LoadedPolicy``
ENGINE_LOADERS = {"rllib": "hopper_envs.train.rllib:load_policy"}

#: a learned policy infers its actions in blocks of this many rows (padded): the matrix
#: kernels then see one shape, so that an observation gets the same action, bit for bit,
#: whether it is evaluated alone or among a batch's (below 16 rows the CPU kernels differ
#: in the last bits)
INFERENCE_ROWS = 16


@dataclass
class LoadedPolicy:
    """A trained policy with what it needs to act: model, obs normalisation, env recipe."""

    model: object
    obs_mean: np.ndarray | None
    obs_var: np.ndarray | None
    clip_obs: float
    epsilon: float
    meta: dict
    run_dir: Path  #: the run folder the model belongs to
    folder: Path  #: the folder of the model (``final``, ``checkpoints/step_N``)

    def normalize(self, observation: np.ndarray) -> np.ndarray:
        if self.obs_mean is None:
            return observation
        z = (observation - self.obs_mean) / np.sqrt(self.obs_var + self.epsilon)
        return np.clip(z, -self.clip_obs, self.clip_obs)

    def act(self, observation: np.ndarray) -> np.ndarray:
        return self.act_batch(np.asarray(observation)[None])[0]

    def act_batch(self, observations: np.ndarray) -> np.ndarray:
        """Deterministic actions for ``(n, dim)`` observations, inferred in blocks of
        ``INFERENCE_ROWS`` rows (see there)."""
        z = self.normalize(np.asarray(observations))
        n, rows = len(z), INFERENCE_ROWS
        padded = np.zeros((-(-n // rows) * rows,) + z.shape[1:], dtype=z.dtype)
        padded[:n] = z
        blocks = [deterministic_actions(self.model, padded[i:i + rows])
                  for i in range(0, len(padded), rows)]
        return np.concatenate(blocks)[:n]

    @property
    def recipe(self) -> EnvRecipe:
        """The env recipe of the run (its ``run.json``)."""
        return EnvRecipe.from_meta(self.meta)

    def make_env(self, **make_kwargs) -> gym.Env:
        """The run's env, without ``ActionRepeat``: evaluation holds each action itself
        (``hopper_envs.wrappers.HeldActions``)."""
        return replace(self.recipe, action_repeat=1).make_env(**make_kwargs)

    def make_vector_env(self, num_envs: int, **make_kwargs):
        return self.recipe.make_vector_env(num_envs, **make_kwargs)


def deterministic_actions(model, observations: np.ndarray) -> np.ndarray:
    """``model.predict(observations, deterministic=True)[0]`` of an SB3 model for a batch of
    observations, bit for bit (``tests/test_policies.py``), at a fraction of its cost:
    the policy is switched to evaluation mode once rather than at every call, and a PPO
    policy's Gaussian mean is computed without building the action distribution (its mode
    is that mean). Evaluation infers one action per step, so ``predict``'s per-call costs
    weighed as much as the physics."""
    import torch as th
    from stable_baselines3.common.distributions import DiagGaussianDistribution
    from stable_baselines3.common.policies import ActorCriticPolicy, BasePolicy

    policy = getattr(model, "policy", None)
    if policy is None:  # not an SB3 model (train.rllib's RLlibModel): its own predict
        return model.predict(observations, deterministic=True)[0]
    if policy.training:
        policy.set_training_mode(False)
    space = policy.action_space
    with th.no_grad():
        obs = th.as_tensor(observations.reshape((-1, *policy.observation_space.shape)),
                           device=policy.device)
        if isinstance(policy, ActorCriticPolicy) \
                and isinstance(policy.action_dist, DiagGaussianDistribution):
            features = BasePolicy.extract_features(policy, obs, policy.pi_features_extractor)
            actions = policy.action_net(policy.mlp_extractor.forward_actor(features))
        else:
            actions = policy._predict(obs, deterministic=True)
    actions = actions.cpu().numpy().reshape((-1, *space.shape))
    if policy.squash_output:
        return policy.unscale_action(actions)
    return np.clip(actions, space.low, space.high)


def load_policy(path: str | Path, subdir: str = "final") -> LoadedPolicy:
    """Load a run folder (its ``final`` model by default), a model folder inside one
    (``best``, ``checkpoints/step_N``) or a ``model.zip`` anywhere in it; a run of
    ``--engine rllib`` loads through ``train.rllib.load_policy``.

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
    meta = json.loads((run_dir / "run.json").read_text())
    engine = meta.get("engine", "sb3")
    if engine in ENGINE_LOADERS:
        return load_reference(ENGINE_LOADERS[engine])(path, run_dir, meta, subdir)
    if path.is_dir():
        folder = path / subdir if path.resolve() == run_dir and (path / subdir).is_dir() \
            else path
        zip_file = next((folder / n for n in ("model.zip", "best_model.zip")
                         if (folder / n).is_file()), None)
    else:
        folder, zip_file = path.parent, path
    if zip_file is None:
        raise FileNotFoundError(f"policy={str(path)!r}: no model.zip in {folder}")
    algo = {"ppo": PPO, "sac": SAC}[meta["algo"]]
    try:
        with legacy_module_names():  # files from before 0.2 name train.features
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
