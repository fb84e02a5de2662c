"""Making the envs policies act in, and loading policies: one module for training and
evaluation.

``make_env`` builds an env of the suite as a run trains and evaluates it (the residual on
the env's baseline for a residual run); ``load_policy`` loads a trained run (or a model
inside one) with its normalisation statistics and recipe; the ``Policy`` classes (baseline,
zero, random, learned) are what ``hopper_envs.rollout.run_episode`` runs, in
``python -m eval`` and in the evaluations during training. ``SHIPPED`` is the folder of the
shipped policies (``python -m train.ship`` writes into it). No torch or
stable-baselines3 import until a learned policy is loaded.
"""

from __future__ import annotations

import copy
import json
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import numpy as np

import hopper_envs  # noqa: F401  (registers the environments)
from hopper_envs._legacy import legacy_module_names
from hopper_envs.baselines.batch import baseline_on_arrays, batch_baselines
from hopper_envs.baselines.residual import BaselineResidual
from hopper_envs.wrappers import ActionRepeat, HeldActions
from hopper_envs.tasks import load_reference, task
from hopper_envs.train.runs import run_folder_of

#: the shipped policies, ``<Env>/<name>/`` run folders (in the wheel: the ``eval`` package)
SHIPPED = Path(__file__).resolve().parents[1] / "eval" / "policies"


#: a learned policy infers its actions in blocks of this many rows (padded): the matrix
#: kernels then see one shape, so that an observation gets the same action, bit for bit,
#: whether it is evaluated alone or among a batch's (below 16 rows the CPU kernels differ
#: in the last bits)
INFERENCE_ROWS = 16


def make_vector_env(env_id: str, num_envs: int, env_kwargs: dict | None = None,
                    residual: bool = False, residual_scale: float = 0.0, looped=None,
                    **make_kwargs):
    """``gym.make_vec`` the env as ``make_env`` makes it, ``num_envs`` times in one batch
    (the residual's is looped, with a baseline per sub-env); ``make_kwargs`` such as
    ``max_episode_steps`` go to ``gym.make_vec``."""
    kwargs = {**(env_kwargs or {}), **make_kwargs}
    if residual:
        from hopper_envs.baselines.residual import make_residual_vector

        return make_residual_vector(env_id, num_envs, residual_scale, **kwargs)
    return gym.make_vec(env_id, num_envs=num_envs, looped=looped, **kwargs)


def make_env(env_id: str, env_kwargs: dict | None = None, residual: bool = False,
             residual_scale: float = 0.0, action_repeat: int = 1, **make_kwargs) -> gym.Env:
    """``gym.make`` the env, wrapped in the residual on its baseline when ``residual``, and
    in ``ActionRepeat`` for ``action_repeat > 1`` (the env a run trains on; evaluation
    holds the actions itself, ``HeldActions``)."""
    env = gym.make(env_id, **(env_kwargs or {}), **make_kwargs)
    env = BaselineResidual(env, residual_scale) if residual else env
    return ActionRepeat(env, action_repeat) if action_repeat > 1 else env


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

    def make_env(self, **make_kwargs) -> gym.Env:
        m = self.meta
        return make_env(m["env_id"], m.get("env_kwargs"), m["residual"],
                        m.get("residual_scale", 0.0), **make_kwargs)

    def make_vector_env(self, num_envs: int, **make_kwargs):
        m = self.meta
        return make_vector_env(m["env_id"], num_envs, m.get("env_kwargs"), m["residual"],
                               m.get("residual_scale", 0.0), **make_kwargs)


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
    if meta.get("engine", "sb3") == "rllib":
        from hopper_envs.train import rllib

        return rllib.load_policy(path, run_dir, meta, subdir)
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


class Policy:
    """``make_env()`` builds the env the policy acts in; ``act(env, obs)`` one action.

    In batch (``hopper_envs.rollout.run_episodes``): ``make_vector_env(n)`` builds ``n``
    such envs in one native vector env, ``reset_batch(venv, seeds)`` starts them and
    ``act_batch(venv, observations)`` gives every sub-env's action, each the one ``act``
    would give that sub-env alone."""

    name = "policy"
    #: whether acting reads each sub-env's single env (a looped vector env)
    needs_sub_envs = False
    #: whether evaluation runs it in batch (``hopper_envs.rollout.batched``)
    batched = False

    def __init__(self, env_id: str):
        self.env_id = env_id

    def make_env(self, **make_kwargs) -> gym.Env:
        return gym.make(self.env_id, **make_kwargs)

    def make_vector_env(self, num_envs: int, **make_kwargs):
        return gym.make_vec(self.env_id, num_envs=num_envs,
                            looped=True if self.needs_sub_envs else None, **make_kwargs)

    def reset(self, env: gym.Env, seed: int) -> None:
        pass

    def act(self, env: gym.Env, observation: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def reset_batch(self, venv, seeds: list[int]) -> None:
        pass

    def act_batch(self, venv, observations: np.ndarray) -> np.ndarray:
        raise NotImplementedError


class BaselinePolicy(Policy):
    """The task's analytic controller (``TaskSpec.baseline``), a ``baselines.Controller``:
    its ``reset()``/``act(env)`` take the unwrapped env, where a policy's
    ``reset(env, seed)``/``act(env, observation)`` take the env it acts in."""

    name = "baseline"

    def __init__(self, env_id: str):
        super().__init__(env_id)
        spec = task(env_id)
        if spec.baseline is None:
            raise ValueError(f"--policy baseline: {env_id} has no baseline")
        #: a baseline that acts on a batch view's arrays (``baselines.batch``) runs its
        #: evaluation episodes in batch, one controller call per step for all of them;
        #: the others act on each sub-env's single env (a looped vector env)
        self.batched = baseline_on_arrays(env_id)
        self.needs_sub_envs = not self.batched

    def make_vector_env(self, num_envs: int, **make_kwargs):
        """On the batch's arrays where the baseline acts on them. ``reset`` builds the
        controller on each episode's env, and the batch's one is built on the first
        sub-env: where domain randomisation changes the model constants that the
        controller reads (``model_constants``: the hoppers' masses and stiffness; the HZD
        controller reads only the actuator limits), the batch is looped instead, with
        one controller per sub-env."""
        venv = super().make_vector_env(num_envs, **make_kwargs)
        reads = getattr(load_reference(task(self.env_id).baseline), "model_constants", True)
        if not venv.unwrapped.looped and venv.unwrapped._per_env_models and reads:
            venv.close()
            venv = gym.make_vec(self.env_id, num_envs=num_envs, looped=True, **make_kwargs)
        return venv

    def reset(self, env, seed):
        self.controller = task(self.env_id).make_baseline(env.unwrapped)

    def act(self, env, observation):
        return self.controller.act(env.unwrapped)

    def reset_batch(self, venv, seeds):
        self.controllers = batch_baselines(self.env_id, venv)

    def act_batch(self, venv, observations):
        inner = venv.unwrapped
        if not inner.looped:  # a stopped sub-env's row (maybe not finite) is not applied
            return np.where(inner.active[:, None], self.controllers.act(inner.view),
                            np.float32(0.0))
        actions = np.zeros(venv.action_space.shape, dtype=np.float32)
        for i in np.flatnonzero(inner.active):  # a stopped sub-env needs no action
            actions[i] = self.controllers[i].act(inner.envs[i])
        return actions


class ZeroPolicy(Policy):
    name = "zero"

    def act(self, env, observation):
        return np.zeros(env.action_space.shape, dtype=np.float32)

    def act_batch(self, venv, observations):
        return np.zeros(venv.action_space.shape, dtype=np.float32)


class RandomPolicy(Policy):
    name = "random"

    def reset(self, env, seed):
        env.action_space.seed(seed)

    def act(self, env, observation):
        return env.action_space.sample()

    def reset_batch(self, venv, seeds):
        self.spaces = [copy.deepcopy(venv.single_action_space) for _ in seeds]
        for space, seed in zip(self.spaces, seeds):
            space.seed(seed)

    def act_batch(self, venv, observations):
        return np.array([space.sample() for space in self.spaces])


class LearnedPolicy(Policy):
    """A trained run (its folder, a model folder in it, or a model zip); residual runs act
    through their ResidualWrapper.

    The policy is named after its run folder, with ``@<model folder>`` when it is not the
    run's default model (``RUN@best``, ``RUN@step_0000050000``).
    """

    batched = True

    def __init__(self, env_id: str, path: str | Path, name: str | None = None,
                 loaded: LoadedPolicy | None = None):
        super().__init__(env_id)
        try:
            self.loaded = loaded or load_policy(path)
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

    def make_vector_env(self, num_envs: int, **make_kwargs):
        return self.loaded.make_vector_env(num_envs, **make_kwargs)

    @property
    def action_repeat(self) -> int:
        """Env steps per action of the run (``python -m train --action-repeat``)."""
        return int(self.loaded.meta.get("action_repeat", 1))

    def reset(self, env, seed):
        self._held = HeldActions(self.action_repeat)

    def act(self, env, observation):
        if self.action_repeat == 1:
            return self.loaded.act(observation)
        if not self._held.due()[0]:
            return self._held.hold(None)[0]
        return self._held.hold(self.loaded.act(observation)[None])[0]

    def reset_batch(self, venv, seeds):
        self._held_batch = HeldActions(self.action_repeat, venv.num_envs)

    def act_batch(self, venv, observations):
        if self.action_repeat == 1:
            return self.loaded.act_batch(observations)
        held = self._held_batch
        return held.hold(self.loaded.act_batch(observations) if held.due().any() else None)


class SeedGroup(Policy):
    """A shipped (env, variant) trained with several seeds: ``members``, one
    ``LearnedPolicy`` per training seed (the variant folder's ``seed_<k>/`` run folders,
    ``train.ship.ship_seeds``). ``python -m eval`` evaluates every member on the same
    episodes and reports the median seed with the spread over seeds."""

    batched = True

    def __init__(self, env_id: str, folder: Path):
        super().__init__(env_id)
        self.folder, self.name = Path(folder), Path(folder).name
        self.members = [LearnedPolicy(env_id, f, name=f"{self.name}@{f.name}")
                        for f in seed_folders(self.folder)]
        if not self.members:
            raise ValueError(f"{folder}: no seed_<k>/ run folder in it")

    @property
    def learning_curves(self) -> dict[str, Path]:
        return {m.name: m.learning_curve for m in self.members if m.learning_curve.is_file()}


def _seed_order(folder: Path) -> int:
    tail = folder.name.split("_")[-1]
    return int(tail) if tail.isdigit() else 0


def seed_folders(folder: Path) -> list[Path]:
    """The ``seed_<k>/`` run folders of a variant folder shipped with several training
    seeds, in seed order (none for a plain run folder)."""
    return sorted((f for f in Path(folder).glob("seed_*") if (f / "run.json").is_file()),
                  key=_seed_order)


def run_folders(folder: Path) -> list[Path]:
    """The run folders of a shipped folder: itself, or its seeds' (``SeedGroup``)."""
    return [Path(folder)] if (Path(folder) / "run.json").is_file() else seed_folders(folder)


def is_seed_group(folder: Path) -> bool:
    return bool(seed_folders(folder))


def shipped_runs(env_id: str) -> list[Path]:
    """The folders shipped for ``env_id`` under ``eval/policies/<EnvName>/``: run folders,
    and variant folders of several training seeds (``SeedGroup``)."""
    folder = SHIPPED / task(env_id).name
    return sorted(p for p in folder.iterdir()
                  if (p / "run.json").is_file() or is_seed_group(p)) \
        if folder.is_dir() else []


def resolve(env_id: str, spec: str) -> list[Policy]:
    """``baseline``, ``zero``, ``random``, ``shipped`` (every shipped run) or a path;
    ``ValueError`` naming ``spec`` when it is none of these or does not apply."""
    simple = {"baseline": BaselinePolicy, "zero": ZeroPolicy, "random": RandomPolicy}
    if spec in simple:
        return [simple[spec](env_id)]
    if spec == "shipped":
        runs = shipped_runs(env_id)
        if not runs:
            raise ValueError(f"--policy shipped: no shipped policy for {env_id} in {SHIPPED}")
        return [SeedGroup(env_id, run) if is_seed_group(run) else LearnedPolicy(env_id, run)
                for run in runs]
    if Path(spec).is_dir() and is_seed_group(Path(spec)):
        return [SeedGroup(env_id, Path(spec))]
    if not Path(spec).exists():
        raise ValueError(f"--policy {spec!r}: not baseline|zero|random|shipped "
                         "nor an existing run folder or .zip")
    return [LearnedPolicy(env_id, spec)]
