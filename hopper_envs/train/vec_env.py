"""Stable-Baselines3 on a native vector env (``hopper_envs.envs.vector``).

``NativeVecEnv`` adapts a Gymnasium vector env with ``NEXT_STEP`` autoreset (the suite's
``gym.make_vec`` envs) to SB3's ``VecEnv``, whose contract differs:

* SB3 resets a finished sub-env in the same step: the returned observation is the next
  episode's first, the final one is ``infos[i]["terminal_observation"]`` and
  ``infos[i]["TimeLimit.truncated"]`` says the episode was cut by the time limit. The
  adapter resets the finished sub-envs at once with ``reset(options={"reset_mask": done})``;
* infos are lean: a list of dicts with only what SB3 reads (``terminal_observation``,
  ``TimeLimit.truncated`` and, on the last step of an episode, ``episode``: return, length
  and time, as SB3's ``Monitor`` writes it), plus the env's own keys named in ``info_keys``
  (the training callbacks ask for the ``reward_<term>`` keys). Copying every key into 64
  dicts per step costs more than the physics. (The adapter monitors itself rather than
  through ``VecMonitor``, so that training and evaluation vector envs have the same wrapper
  structure, which ``VecNormalize``'s synchronisation needs.)

``make_venv`` builds what ``python -m train --vec native|dummy|subproc`` trains on, and
``ActionCost`` is the training-only cost on the policy's own action (``action_cost``).
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import gymnasium as gym
import numpy as np
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv, VecEnvWrapper
from stable_baselines3.common.vec_env.base_vec_env import VecEnvStepReturn

from hopper_envs.tasks import task
from hopper_envs.train.envs import VEC_KINDS, EnvRecipe, make_vector_env
from hopper_envs.wrappers import ActionRepeatVector


class NativeVecEnv(VecEnv):
    """SB3 ``VecEnv`` over a Gymnasium ``NEXT_STEP`` vector env (see the module docstring).

    Args:
        venv: the vector env, e.g. ``gym.make_vec(env_id, num_envs=n)``.
        info_keys: the env's info keys copied into every step's per-sub-env dicts.
    """

    def __init__(self, venv: gym.vector.VectorEnv, info_keys: Sequence[str] = ()):
        self.venv = venv
        self.info_keys = tuple(info_keys)
        super().__init__(venv.num_envs, venv.single_observation_space,
                         venv.single_action_space)
        self._actions = None
        self._returns = np.zeros(self.num_envs)
        self._lengths = np.zeros(self.num_envs, dtype=np.int64)
        self._t_start = time.time()

    def reset(self) -> np.ndarray:
        seeds = self._seeds if any(s is not None for s in self._seeds) else None
        options = [o for o in self._options if o]  # SB3 keeps one dict per sub-env
        if any(o != options[0] for o in options) or 0 < len(options) < self.num_envs:
            raise ValueError("a native vector env resets every sub-env with the same "
                             f"options; got {self._options}")
        obs, _ = self.venv.reset(seed=seeds, options=options[0] if options else None)
        self._returns[:], self._lengths[:] = 0.0, 0
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        obs, rewards, terminated, truncated, info = self.venv.step(self._actions)
        done = terminated | truncated
        self._returns += rewards
        self._lengths += 1
        infos = [{} for _ in range(self.num_envs)]
        for key in self.info_keys:
            values = info[key]
            for i, d in enumerate(infos):
                d[key] = values[i]
        if done.any():
            final = obs
            obs, _ = self.venv.reset(options={"reset_mask": done})
            for i in np.flatnonzero(done):
                infos[i]["terminal_observation"] = final[i]
                infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
                infos[i]["episode"] = {"r": float(self._returns[i]),
                                       "l": int(self._lengths[i]),
                                       "t": round(time.time() - self._t_start, 6)}
            self._returns[done], self._lengths[done] = 0.0, 0
        return obs, rewards.astype(np.float32), done, infos

    def close(self) -> None:
        self.venv.close()

    def _owner(self, name: str):
        """The outermost of the vector env's wrappers (or the env) that has ``name``:
        Gymnasium's vector wrappers do not forward attributes."""
        venv = self.venv
        while not hasattr(venv, name) and isinstance(venv, gym.vector.VectorWrapper):
            venv = venv.env
        return venv

    def get_attr(self, attr_name, indices=None):
        return [getattr(self._owner(attr_name), attr_name)
                for _ in self._get_indices(indices)]

    def set_attr(self, attr_name, value, indices=None) -> None:
        setattr(self._owner(attr_name), attr_name, value)

    def env_method(self, method_name, *method_args, indices=None, **method_kwargs):
        method = getattr(self._owner(method_name), method_name)
        return [method(*method_args, **method_kwargs) for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self):
        raise NotImplementedError("a native vector env does not render; use gym.make")


def has_native(env_id: str) -> bool:
    """Whether ``env_id`` has a native vector env (its row's ``vector_entry_point``)."""
    return task(env_id).vector_entry_point is not None


#: from this many envs the native vector env trains faster than ``DummyVecEnv`` (it has a
#: fixed cost per step; ``python -m eval bench``)
NATIVE_FROM_ENVS = 16


def default_vec(env_id: str, n_envs: int) -> str:
    """``native`` for ``n_envs >= NATIVE_FROM_ENVS`` where the task has a native vector
    env, else ``dummy``: the two give the same run, so the choice is speed alone."""
    return "native" if has_native(env_id) and n_envs >= NATIVE_FROM_ENVS else "dummy"


def make_venv(kind: str, recipe: EnvRecipe, n_envs: int, seed: int) -> VecEnv:
    """The SB3 vector env of ``python -m train --vec kind`` for the run's env ``recipe``,
    seeded with ``seed`` (sub-env ``i`` gets ``seed + i`` in every kind) and monitored
    (``info["episode"]``).

    ``native``: ``gym.make_vec`` (``NativeVecEnv``, needs the task's native vector env; a
    residual run's is ``baselines.residual.make_residual_vector``'s, and
    ``action_repeat > 1`` wraps it in ``ActionRepeatVector``), with the ``reward_<term>``
    info keys; ``dummy`` and ``subproc``: SB3's ``make_vec_env`` of ``recipe.make_env``
    (which then holds the residual and the action repeat itself) with ``DummyVecEnv`` or
    ``SubprocVecEnv``. Every kind gives the same episodes.
    """
    if kind not in VEC_KINDS:
        raise ValueError(f"vec={kind!r}: unknown; known: {list(VEC_KINDS)}")
    if kind != "native":
        cls = DummyVecEnv if kind == "dummy" else SubprocVecEnv
        return make_vec_env(recipe.make_env, n_envs=n_envs, seed=seed, vec_env_cls=cls)
    if not has_native(recipe.env_id):
        raise ValueError(f"vec='native': {recipe.env_id} has no native vector env "
                         "(use --vec dummy)")
    vector = make_vector_env(recipe.env_id, n_envs, recipe.env_kwargs, recipe.residual,
                             recipe.residual_scale)
    if recipe.action_repeat > 1:
        vector = ActionRepeatVector(vector, recipe.action_repeat)
    venv = NativeVecEnv(vector, [f"reward_{n}" for n in vector.unwrapped.reward_term_names])
    venv.seed(seed)
    return venv


class ActionCost(VecEnvWrapper):
    """Training's reward minus ``weight * sum(action^2)`` of the policy's own action (the
    config key ``action_cost``): in a residual run that is the learned residual, which the
    env's own torque cost cannot tell from the baseline's action. The env, its monitor
    (the ``episode`` returns of the training log) and every evaluation keep the env's
    reward; the cost is ``infos[i]["action_cost"]``.

    The actions are those SB3 steps the env with (clipped to the action space); the sum
    runs over each row's entries in order, in float64.

    Args:
        venv: the training vector env (under ``VecNormalize``, if any).
        weight: >= 0; 0 leaves the rewards as they are.
    """

    def __init__(self, venv: VecEnv, weight: float):
        super().__init__(venv)
        weight = float(weight)
        if not np.isfinite(weight) or weight < 0:
            raise ValueError(f"action_cost must be a finite number >= 0, got {weight!r}")
        self.weight = weight
        self._actions: np.ndarray | None = None

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)
        self.venv.step_async(actions)

    def step_wait(self) -> VecEnvStepReturn:
        observations, rewards, dones, infos = self.venv.step_wait()
        a = self._actions.reshape(len(rewards), -1).astype(np.float64)
        cost = a[:, 0] * a[:, 0]
        for k in range(1, a.shape[1]):
            cost = cost + a[:, k] * a[:, k]
        cost = self.weight * cost
        for info, c in zip(infos, cost.tolist()):
            info["action_cost"] = c
        return observations, (rewards - cost).astype(rewards.dtype), dones, infos

    def reset(self) -> np.ndarray:
        return self.venv.reset()
