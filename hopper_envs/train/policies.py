"""The policies that evaluation and training run: the ``Policy`` classes (baseline, zero,
random, learned, a group of training seeds) are what ``hopper_envs.rollout.run_episode``
runs, in ``python -m eval`` and in the evaluations during training; ``resolve`` turns a
``--policy`` argument into them. ``SHIPPED`` is the folder of the shipped policies
(``python -m train.ship`` writes into it). The envs they act in come from
``hopper_envs.train.envs``, trained runs load through ``hopper_envs.train.loading``. No
torch or stable-baselines3 import until a learned policy is loaded.
"""

from __future__ import annotations

import copy
from pathlib import Path

import gymnasium as gym
import numpy as np

import hopper_envs  # noqa: F401  (registers the environments)
from hopper_envs.baselines.batch import baseline_on_arrays, batch_baselines
from hopper_envs.tasks import load_reference, task
from hopper_envs.train.loading import LoadedPolicy, load_policy
from hopper_envs.wrappers import HeldActions

#: the shipped policies, ``<Env>/<name>/`` run folders (in the wheel: the ``eval`` package)
SHIPPED = Path(__file__).resolve().parents[1] / "eval" / "policies"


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
        if not venv.unwrapped.looped and venv.unwrapped.per_env_models and reads:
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
