"""Wrappers: residual learning on top of an analytic controller, and action repeats."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np


def residual_action(baseline: np.ndarray, learned: np.ndarray, scale: float) -> np.ndarray:
    """``clip(baseline + scale * learned, -1, 1)`` with ``learned`` float32 (one env's
    action): the residual of ``ResidualWrapper`` and ``ResidualVectorWrapper``."""
    return np.clip(baseline + np.float32(scale) * learned, -1.0, 1.0)


def check_scale(scale) -> float:
    """A residual scale: a finite number >= 0 (``ValueError`` naming it)."""
    if isinstance(scale, bool) or not isinstance(scale, (int, float, np.floating)) \
            or not math.isfinite(scale) or scale < 0:
        raise ValueError(f"scale must be a finite number >= 0, got {scale!r}")
    return float(scale)


def check_learned(action, shape: tuple[int, ...]) -> np.ndarray:
    """The learned part of a residual action as float32, of ``shape`` and finite; else
    ``ValueError`` naming what is wrong."""
    learned = np.asarray(action, dtype=np.float32)
    if learned.shape != shape:
        raise ValueError(f"action has shape {learned.shape}, expected {shape}")
    if not np.isfinite(learned).all():
        raise ValueError(f"action must be finite, got {learned.tolist()}")
    return learned


class ResidualWrapper(gym.Wrapper):
    """``action = clip(baseline(env) + scale * learned, -1, 1)``.

    The baseline controller (``reset()``, ``act(unwrapped_env) -> action``) runs inside the
    wrapper, so a learner only supplies the correction. ``scale = 0`` reproduces the
    baseline exactly. The applied and baseline actions are in ``info["action_total"]`` and
    ``info["action_baseline"]``.

    Args:
        env: an environment of this suite.
        controller: the baseline controller, bound to ``env.unwrapped``.
        scale: residual scale, >= 0, in units of the normalised action.
    """

    def __init__(self, env: gym.Env, controller, scale: float = 0.3):
        super().__init__(env)
        self.controller = controller
        self.scale = check_scale(scale)

    def set_scale(self, scale: float) -> None:
        """Change the residual scale (``ValueError`` for a bad one, changing nothing): a
        training warm-up holds the residual at 0 with ``set_scale(0.0)``."""
        self.scale = check_scale(scale)

    def reset(self, **kwargs):
        observation, info = self.env.reset(**kwargs)
        self.controller.reset()
        return observation, info

    def step(self, action):
        learned = check_learned(action, self.action_space.shape)
        baseline = self.controller.act(self.env.unwrapped)
        total = residual_action(baseline, learned, self.scale)
        observation, reward, terminated, truncated, info = self.env.step(total)
        info["action_baseline"] = baseline
        info["action_total"] = total
        return observation, reward, terminated, truncated, info


class ResidualVectorWrapper(gym.vector.VectorWrapper):
    """``ResidualWrapper`` for a native vector env (``hopper_envs.envs.vector``). Each
    sub-env gets what ``ResidualWrapper`` would give it, bit for bit; a sub-env that resets
    in this step (``NEXT_STEP`` autoreset) ignores its action, and its controller restarts.

    The baseline runs in one of two ways:

    * on a vector env whose task logic runs on arrays, one ``baselines.batch.
      BatchController`` acts on its batch view (``venv.view``) for all sub-envs at once;
    * on a looped vector env (``looped=True``), one controller per sub-env acts on that
      sub-env's own single env (``venv.envs[i]``), which a looped vector env keeps current.

    Args:
        venv: the native vector env.
        controllers: a ``BatchController`` of ``num_envs`` rows (a vector env on arrays),
            or one baseline controller per sub-env, bound to ``venv.envs[i]`` (a looped
            one).
        scale: residual scale, >= 0, in units of the normalised action.
    """

    def __init__(self, venv, controllers, scale: float = 0.3):
        super().__init__(venv)
        inner = venv.unwrapped
        self.batched = hasattr(controllers, "act") and hasattr(controllers, "num_envs")
        if self.batched:
            if getattr(inner, "view", None) is None:
                raise ValueError("a BatchController needs a vector env whose task logic "
                                 "runs on arrays (gym.make_vec(..., looped=False))")
            if controllers.num_envs != venv.num_envs:
                raise ValueError(f"controllers: a BatchController of "
                                 f"{controllers.num_envs} rows for {venv.num_envs} sub-envs")
        else:
            if not getattr(inner, "looped", False):
                raise ValueError("venv must be a looped native vector env "
                                 "(gym.make_vec(..., looped=True)) for one controller per "
                                 "sub-env: the baselines act on its sub-envs' single envs")
            controllers = list(controllers)
            if len(controllers) != venv.num_envs:
                raise ValueError(f"controllers: {len(controllers)} for {venv.num_envs} "
                                 "sub-envs")
        self.controllers = controllers
        self.scale = check_scale(scale)

    def set_scale(self, scale: float) -> None:
        """Change the residual scale (``ValueError`` for a bad one, changing nothing): a
        training warm-up holds the residual at 0 with ``set_scale(0.0)``."""
        self.scale = check_scale(scale)

    def reset(self, *, seed=None, options=None):
        observation, info = self.env.reset(seed=seed, options=options)
        mask = None if options is None else options.get("reset_mask")
        self._reset_controllers(mask)
        return observation, info

    def _reset_controllers(self, mask) -> None:
        if self.batched:
            self.controllers.reset(mask)
            return
        for i, controller in enumerate(self.controllers):
            if mask is None or mask[i]:
                controller.reset()

    def step(self, actions):
        learned = check_learned(actions, self.action_space.shape)
        inner = self.env.unwrapped
        resetting = inner.autoresetting
        acting = inner.active & ~resetting  # (a sub-env set inactive does not move)
        if self.batched:
            baseline = np.where(acting[:, None], self.controllers.act(inner.view),
                                np.float32(0.0))
            total = np.where(acting[:, None],
                             residual_action(baseline, learned, self.scale), np.float32(0.0))
        else:
            baseline = np.zeros(learned.shape, dtype=np.float32)
            total = np.zeros(learned.shape, dtype=np.float32)
            for i, controller in enumerate(self.controllers):
                if acting[i]:
                    baseline[i] = controller.act(inner.envs[i])
                    total[i] = residual_action(baseline[i], learned[i], self.scale)
        observation, reward, terminated, truncated, info = self.env.step(total)
        if (resetting & inner.active).any():
            self._reset_controllers(resetting & inner.active)
        info["action_baseline"], info["action_total"] = baseline, total
        return observation, reward, terminated, truncated, info


class ActionRepeat(gym.Wrapper):
    """Apply each action for ``repeat`` env steps, or until the episode ends: the agent
    acts at the env's control rate divided by ``repeat`` (for this suite's 250-500 Hz
    tasks, 50 Hz at ``repeat = 10``), and sees episodes ``repeat`` times shorter.

    ``step`` returns the last step's observation, flags and info, and the sum of the
    rewards of the steps it took (undiscounted), with that count in
    ``info["repeated_steps"]``. The episodes are those of a policy that holds each action
    for ``repeat`` steps in the bare env (``HeldActions``), which is how a policy trained
    through this wrapper is evaluated, step by step.

    Args:
        env: the env (a residual wrapper inside it recomputes its baseline every step,
            holding only the learned part).
        repeat: env steps per action, >= 1.
    """

    def __init__(self, env: gym.Env, repeat: int):
        super().__init__(env)
        self.repeat = check_repeat(repeat)

    def step(self, action):
        total = 0.0
        for taken in range(1, self.repeat + 1):
            observation, reward, terminated, truncated, info = self.env.step(action)
            total += float(reward)
            if terminated or truncated:
                break
        info["repeated_steps"] = taken
        return observation, total, terminated, truncated, info


class ActionRepeatVector(gym.vector.VectorWrapper):
    """``ActionRepeat`` for each sub-env of a native vector env (``hopper_envs.envs.vector``,
    possibly under a ``ResidualVectorWrapper``): each sub-env gets what ``ActionRepeat``
    would give it, bit for bit.

    One ``step`` steps the vector env up to ``repeat`` times with the same actions. A
    sub-env whose episode ends stands still for the rest of the step (``set_active``), so
    it ends there, as ``ActionRepeat`` does; the others go on. Each sub-env returns its last
    step's observation, flags and info, and the sum of its rewards, with its count in
    ``info["repeated_steps"]``. A sub-env that the ``NEXT_STEP`` autoreset resets in this
    step only resets (reward 0, ``repeated_steps`` 0), as a Gymnasium vector env of
    ``ActionRepeat`` envs does.

    Args:
        venv: the native vector env (its ``unwrapped`` has ``set_active``).
        repeat: env steps per action, >= 1.
    """

    def __init__(self, venv, repeat: int):
        super().__init__(venv)
        self.repeat = check_repeat(repeat)
        if not callable(getattr(venv.unwrapped, "set_active", None)):
            raise ValueError(f"venv={venv!r}: an action repeat over a vector env needs a "
                             "native vector env (gym.make_vec of this suite)")

    def step(self, actions):
        inner = self.env.unwrapped
        outer = inner.active  # the caller's mask, restored at the end
        stepping = outer & ~inner.autoresetting
        observation, reward, terminated, truncated, info = self.env.step(actions)
        reward = np.array(reward, dtype=np.float64)
        info = {k: np.array(v, copy=True) for k, v in info.items()}
        taken = stepping.astype(np.int64)
        going = stepping & ~(terminated | truncated)
        try:
            for _ in range(1, self.repeat):
                if not going.any():
                    break
                inner.set_active(going)
                obs, r, te, tr, more = self.env.step(actions)
                observation[going] = obs[going]
                reward[going] += r[going]
                terminated[going], truncated[going] = te[going], tr[going]
                for key, value in more.items():
                    if key in info:
                        info[key][going] = value[going]
                    else:  # (a key that the first step did not have)
                        info[key] = np.array(value, copy=True)
                taken[going] += 1
                going &= ~(te | tr)
        finally:
            inner.set_active(outer)
        info["repeated_steps"], info["_repeated_steps"] = taken, stepping
        return observation, reward, terminated, truncated, info


def check_repeat(repeat) -> int:
    """An action repeat: an int >= 1 (``ValueError`` naming it)."""
    if isinstance(repeat, bool) or not isinstance(repeat, (int, np.integer)) or repeat < 1:
        raise ValueError(f"action_repeat must be an int >= 1, got {repeat!r}")
    return int(repeat)


class HeldActions:
    """Per episode (or per sub-env of a batch), which steps take a new action when each is
    held for ``repeat`` steps: ``due()`` is True on steps 0, repeat, 2 repeat, ... of the
    episode (``ActionRepeat``'s decisions), and ``hold(actions)`` gives the actions to
    apply: the new ones where due, else the held ones.

    Args:
        repeat: steps per action, >= 1.
        n: the number of episodes run side by side (rows of the actions).
    """

    def __init__(self, repeat: int, n: int = 1):
        self.repeat = check_repeat(repeat)
        self._step = np.zeros(n, dtype=np.int64)
        self._held: np.ndarray | None = None

    def due(self) -> np.ndarray:
        """Which rows take a new action at this step."""
        return self._step % self.repeat == 0

    def hold(self, actions: np.ndarray | None) -> np.ndarray:
        """The actions applied at this step (``actions``: new ones for every row, of
        which the due rows are taken; None when no row is due); advances every row by one
        step."""
        due = self.due()
        if due.any():
            if actions is None:
                raise ValueError("hold(None) on a step where a new action is due")
            if self._held is None:
                self._held = np.array(actions, copy=True)
            else:
                self._held[due] = np.asarray(actions)[due]
        self._step += 1
        return self._held.copy()
