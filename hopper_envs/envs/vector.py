"""Native vector envs: ``num_envs`` simulations of one task in a ``mujoco.batch.Batch``.

``gym.make_vec("hopper_envs/VerticalHop-v0", num_envs=64)`` builds a ``BatchedVectorEnv``:
one ``Batch.step`` call advances every simulation by ``frame_skip`` substeps on a thread
pool, and the task logic (trackers, observation, reward terms, termination, info) runs
once per step on ``(num_envs,)`` arrays.

The task logic is not written twice. A task's per-step hooks (``update_task``, ``observe``,
``reward_terms``, ``is_terminated``, ``task_info``: ``hopper_envs.envs.task``) are written
over ``self._ops`` (``hopper_envs.ops``): the single env runs them on floats, and the
vector env runs them on a *batch view* (``batch_view``), a shallow copy of one sub-env
whose ``task_state`` holds the sub-envs' states stacked into arrays, whose ``physics``
reads the batch (``BatchTailedHopperPhysics``) and whose ``_ops`` is ``ARRAY``. Resets are
rare (once per episode), so each sub-env keeps a full single env, which does its own
``reset`` (its random generator, command, domain randomisation and reset noise, exactly as
``gym.make`` would); its state is then copied into the batch. A vector env therefore
reproduces ``num_envs`` single envs bit for bit, seeded as Gymnasium seeds sub-envs
(``reset(seed=s)`` gives sub-env ``i`` the seed ``s + i``): ``tests/test_vector.py`` checks
it for every task with a native vector env.

Nor is the step written twice: the action check (``clip_action``), the divergence check
(``diverged``) and the step's finish after ``update_task`` (``finish_step``: the
observation, the reward terms and their sum, the termination and the info, assembled by
``step_info``) are ``hopper_envs.envs.step``'s, which the single env runs on floats. The
vector env's own part is the batch call (a ``mujoco.batch.SimulationError`` is a failed
sub-env), the autoresets between ``update_task`` and the finish, its row masks (a sub-env
reset in the step returns its first observation and an idle one its last, both with no
reward; a failed one returns its last observation) and the info's ``(num_envs,)``
columns. Looped, each sub-env's single env runs its own ``begin_step`` and ``end_step``
around the batch call (``hopper_envs.envs.vector_looped``).

Gymnasium semantics per sub-env, as ``SyncVectorEnv`` over ``gym.make`` gives them:

* autoreset ``NEXT_STEP`` (declared in ``metadata["autoreset_mode"]``: the step after an
  episode ends resets that sub-env, ignores its action and returns its first observation
  with reward 0); the registered ``max_episode_steps`` truncates, as ``TimeLimit`` does;
* ``info`` has the single env's keys as ``(num_envs,)`` arrays, each with its ``_<key>``
  mask, of the dtypes ``VectorEnv._add_info`` gives: numbers as numbers, strings (a hop
  ``phase``, a ``landing_state``) and ``None`` in object arrays; ``info["physics_error"]``
  is ``None`` or a message per sub-env (a diverged simulation, or one that MuJoCo's batch
  reports as failed);
* ``reset(seed=s)`` gives sub-env ``i`` the seed ``s + i`` and, as Gymnasium's own native
  vector envs (``CartPoleVectorEnv``), seeds the vector env's ``np_random`` with ``s``
  (``np_random_seed == s``);
* ``render_mode`` ``rgb_array``, ``depth_array`` or ``rgbd_tuple``: ``render()`` gives one
  frame per sub-env, a tuple as ``SyncVectorEnv.render`` gives;
* bad input raises and changes nothing, with ``SyncVectorEnv``'s exception types: a scalar
  action ``TypeError``; actions of another shape, NaN or inf, or not numbers
  ``ValueError``; a ``reset_mask`` that is not a numpy array or not of ``dtype=bool``
  ``TypeError``, of another shape or without a True ``ValueError``.
"""

from __future__ import annotations

import os
from functools import partial
from typing import Any

import mujoco
import mujoco.batch
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from hopper_envs.envs.base import HopperEnvBase, check_bool_mask, check_positive_int
from hopper_envs.envs.batch_state import RowWriter, stack
from hopper_envs.envs.step import (bad_state_warnings, clip_action, diverged,
                                   divergence_message, finish_step, reward_keys, step_info)
from hopper_envs.envs.vector_looped import LoopedSteps, info_column, nested_info
from hopper_envs.envs.vector_render import BatchRendering

#: the MjData state fields a sub-env's reset copies into the batch
_STATE_FIELDS = ("time", "qpos", "qvel", "act", "qacc_warmstart", "ctrl", "qfrc_applied",
                 "xfrc_applied")
#: a reset of at most this many sub-envs runs their forward one call each: for so few, a
#: threaded call costs more than single calls whenever the thread it wakes has to wait for
#: a core (on 2 cores, with training beside it), and for more it pays off
_FORWARD_ONE_BY_ONE = 2


class BatchedVectorEnv(BatchRendering, LoopedSteps, VectorEnv):
    """``num_envs`` simulations of the single env ``env_class`` in one ``mujoco.batch``
    (see the module docstring).

    Args:
        env_class: the task's single env class. With a ``batch_view`` (the task
            protocol's optional hook) its task logic runs on arrays, else looped.
        num_envs: the number of sub-envs.
        max_episode_steps: truncate each sub-env's episode after this many steps (the
            registration's limit through ``gym.make_vec``); None for no limit.
        nthread: threads of the batch; None for one per CPU core (at most ``num_envs``).
        looped: run each sub-env's task logic in its single env (None: only where the
            task has no batch view).
        render_mode: ``rgb_array``, ``depth_array`` or ``rgbd_tuple`` (``render()`` gives
            each sub-env's frame), or None. ``human`` is refused: wrap an ``rgb_array``
            env in ``gymnasium.wrappers.vector.HumanRendering`` to watch it.
        **kwargs: the single env's constructor arguments, for every sub-env (``width``,
            ``height``, ``camera_name``, ``camera_id`` and ``default_camera_config`` set
            the frames).
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP,
                "render_modes": ["rgb_array", "depth_array", "rgbd_tuple"]}

    def __init__(self, env_class: type, num_envs: int, max_episode_steps: int | None = None,
                 nthread: int | None = None, looped: bool | None = None,
                 render_mode: str | None = None, **kwargs):
        check_positive_int("num_envs", num_envs)
        check_positive_int("max_episode_steps", max_episode_steps, allow_none=True)
        check_positive_int("nthread", nthread, allow_none=True)
        if nthread is None:
            nthread = min(int(num_envs), os.cpu_count() or 1)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be one of {self.metadata['render_modes']} or None, got "
                f"{render_mode!r} (a native vector env renders off screen: wrap an rgb_array"
                " one in gymnasium.wrappers.vector.HumanRendering to watch it)")
        self.render_mode = render_mode
        self._renderer = None  # built at the first render()
        self.num_envs = int(num_envs)
        self.max_episode_steps = max_episode_steps
        #: one single env per sub-env: each does its own resets (and holds its model, which
        #: domain randomisation changes per episode)
        self.envs = [env_class(**kwargs) for _ in range(self.num_envs)]
        first = self.envs[0]
        self.frame_skip, self.dt = first.frame_skip, first.dt
        self.single_observation_space = first.observation_space
        self.single_action_space = first.action_space
        self.observation_space = batch_space(first.observation_space, self.num_envs)
        self.action_space = batch_space(first.action_space, self.num_envs)
        self.metadata = {**self.metadata, "render_fps": first.metadata["render_fps"]}
        self.reward_term_names = first.reward_term_names
        self._reward_keys = reward_keys(self.reward_term_names)
        self.per_env_models = first.randomizes_model()  #: one model per sub-env (randomised)

        has_view = type(first).batch_view is not HopperEnvBase.batch_view
        #: looped: each sub-env's single env runs its own task logic on a copy of its
        #: simulation (a persistent batch's MjData); else the task logic runs on arrays
        self.looped = (not has_view) if looped is None else bool(looped)
        if not (self.looped or has_view):
            raise ValueError(f"looped=False: {env_class.__name__} has no batch view")
        self.batch = mujoco.batch.Batch(first.model, self.num_envs, nthread=int(nthread),
                                        persistent=self.looped)
        #: what a sub-env's reset copies in: with actuator delays, their history too
        self._state_fields = _STATE_FIELDS + (("history",) if first.model.nhistory else ())
        self._bound = {name: self.batch.bind(name)
                       for name in (*self._state_fields, "sensordata")}
        #: realism (``hopper_envs.envs.realistic``): each sub-env's single env measures its
        #: row of the observation and reports its draws, on its own generator
        self._realism, self._sensing = first.realism_enabled, first.sensor_model is not None
        self._time = self._bound["time"]
        self._nu = first.model.nu
        self._ctrl_center, self._ctrl_half = first._ctrl_center, first._ctrl_half
        self._min_advance = first._min_advance
        if self.looped:
            self._view = None
            self._infos: list[dict | None] = [None] * self.num_envs  # each sub-env's latest
        else:
            self._view = first.batch_view(self._bound, self.batch, self.envs)
            #: the view's physics forgets its copies of the batch's fields after each
            #: batch call (physics that read the bound arrays directly have no ``sync``)
            self._sync = getattr(self._view.physics, "sync", _nothing)
            self._view.set_batch_state(stack([e.batch_state() for e in self.envs]))
            self._write_rows = RowWriter(self._view.batch_state())
        self._obs = np.zeros(self.observation_space.shape, dtype=np.float64)
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._elapsed = np.zeros(self.num_envs, dtype=np.int64)
        self._started = False
        self._active = np.ones(self.num_envs, dtype=bool)
        self._all_active = True
        #: no sub-env's physics error: each step's errors start as a copy of it
        self._no_errors = np.full(self.num_envs, None, dtype=object)
        #: all True, read-only: every sub-env healthy in a step without a physics error
        self._all_true = np.ones(self.num_envs, dtype=bool)
        self._all_true.flags.writeable = False

    def set_active(self, mask) -> None:
        """Step only the sub-envs of ``mask`` (``(num_envs,)`` bools, all True by default):
        the others stand still, returning their last observation with reward 0 and no
        flags, their state and info not meaningful until they are reset. An evaluation
        that runs one episode per sub-env stops the finished ones with it."""
        self._active = check_bool_mask("mask", mask, self.num_envs).copy()
        self._all_active = bool(self._active.all())

    @property
    def active(self) -> np.ndarray:
        """Which sub-envs ``step`` steps (``set_active``), ``(num_envs,)``."""
        return self._active.copy()

    @property
    def view(self):
        """The batch view that the task logic runs on (see the module docstring; None when
        looped): its accessors (``physics``, ``hops``, the command) read the whole batch as
        ``(num_envs,)`` arrays, as of the latest step. Read-only: a baseline over the
        batch (``baselines.batch``) reads it, only the vector env advances it."""
        return self._view

    @property
    def autoresetting(self) -> np.ndarray:
        """Which sub-envs the next ``step`` resets (their episode ended), ``(num_envs,)``."""
        return self._autoreset.copy()

    # -- reset ---------------------------------------------------------------------------
    def reset(self, *, seed: int | list[int | None] | None = None,
              options: dict | None = None):
        """Reset every sub-env (or those of ``options["reset_mask"]``); ``seed`` is None,
        one int (sub-env ``i`` gets ``seed + i``, and the vector env's own ``np_random``
        gets ``seed``) or one seed per sub-env. The other ``options`` go to every reset
        sub-env, as the single env's ``reset`` takes them.

        Raises (before any state changes): ``TypeError`` for a ``reset_mask`` that is not a
        numpy array of ``dtype=bool``; ``ValueError`` for one of another shape or without a
        True (``SyncVectorEnv``'s types and messages), for a list of seeds of another length
        and for options the single env refuses."""
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if mask is None:
            ids = np.arange(self.num_envs)
        else:
            ids = np.flatnonzero(check_reset_mask(mask, self.num_envs))
        integer_seed = isinstance(seed, (int, np.integer)) and not isinstance(seed, bool)
        if seed is None:
            seeds = [None] * self.num_envs
        elif integer_seed:
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed: {len(seeds)} seeds for {self.num_envs} sub-envs")
        for i in ids:  # validate before touching any state
            self.envs[i].command_from_options(self.envs[i].realism_options(options)[0])
        if integer_seed:  # np_random and np_random_seed, as Gymnasium's native vector envs
            super().reset(seed=int(seed))
        first = self._reset_ids(ids, seeds, options or None)
        self._elapsed[ids] = 0
        self._autoreset[ids] = False
        self._started = True
        if self.looped:
            for i, (obs, info) in first.items():
                self._obs[i], self._infos[i] = obs, info
            return self._obs.copy(), self._stack_infos(self._infos)
        view = self._view
        observation = _obs_rows(view.observe(), self.num_envs)
        if self._sensing:  # the others keep what they measured last
            kept = np.ones(self.num_envs, dtype=bool)
            kept[ids] = False
            observation[kept] = self._obs[kept]
            self._measure_rows(observation, ids, first=True)
        self._obs = observation
        info = step_info(view.task_info(), self._reward_keys, (0.0,) * len(self._reward_keys),
                         self._no_errors.copy())
        return self._obs.copy(), self._info(info)

    def _reset_ids(self, ids, seeds, options) -> dict[int, tuple]:
        """Reset the sub-envs ``ids`` through their single envs and copy them in; return
        their first ``(observation, info)`` by sub-env when the env is looped (else the
        batch view computes them for all sub-envs, and this returns an empty dict)."""
        first: dict[int, tuple] = {}
        if len(ids) == 0:
            return first
        ids = [int(i) for i in ids]
        for i in ids:
            env = self.envs[i]
            if self.looped:
                first[i] = env.reset(seed=seeds[i], options=options)
            else:
                env.reset_state(seeds[i], options)
            for name in self._state_fields:
                self._bound[name][i] = getattr(env.data, name)
        if not self.looped:
            self._view.set_batch_state(self._write_rows(
                self._view.batch_state(), ids, [self.envs[i].batch_state() for i in ids]),
                ids)
        if self.per_env_models:
            self.batch.set_models([e.model for e in self.envs])
        # derived fields and sensors, as the single env's mj_forward; one or two simulations
        # one call each, since waking the batch's threads can cost more than their forward
        if len(ids) <= _FORWARD_ONE_BY_ONE:
            for i in ids:
                self.batch.forward([i])
        else:
            self.batch.forward(ids)
        if not self.looped:
            self._sync()
        return first

    # -- step ----------------------------------------------------------------------------
    def step(self, actions):
        """Step the active sub-envs by one control step each, resetting those whose episode
        ended in the previous step (NEXT_STEP: see the module docstring).

        Raises (before any state changes): ``TypeError`` for a scalar action, which
        ``SyncVectorEnv`` cannot iterate over; ``ValueError`` for actions of another shape
        (too few or too many rows, as ``SyncVectorEnv``), not numbers, NaN or inf;
        ``RuntimeError`` before the first ``reset``."""
        if not self._started:
            raise RuntimeError("call reset() before step()")
        clipped = clip_action(actions, (self.num_envs, self._nu))
        if self.looped:
            return self._step_looped(clipped)
        n = self.num_envs
        if self._all_active:  # the common case: no mask to apply
            idle, resetting = None, self._autoreset
            stepping = ~resetting
        else:
            idle = ~self._active
            resetting = self._autoreset & self._active
            stepping = ~self._autoreset & self._active
        any_reset = bool(resetting.any())
        any_idle = idle is not None and bool(idle.any())
        ids = np.flatnonzero(stepping) if any_reset or any_idle else None
        self._bound["ctrl"][:] = self._ctrl_center + self._ctrl_half * clipped
        t0 = self._time.copy()
        # a sub-env in its first physics step after t = 0 also compares MuJoCo's warning
        # counters (as the single env does); read them only when there is one
        check_fresh = bool((t0 < self._min_advance).any())
        bad0 = self._bad_state_warnings() if check_fresh else 0
        errors = None  # the sub-envs' physics errors, built when there is one
        if ids is None or len(ids):
            try:
                self.batch.step(ids, nstep=self.frame_skip)
            except mujoco.batch.SimulationError as exc:
                errors = self._no_errors.copy()
                for sim in exc.ids:
                    errors[sim] = f"MuJoCo error: {self.batch.error(int(sim))}"
        self._sync()
        late = stepping & diverged(self._time, t0, self._min_advance, bad0,
                                   self._bad_state_warnings() if check_fresh else 0)
        if late.any():
            if errors is None:
                errors = self._no_errors.copy()
            for sim in np.flatnonzero(late):
                if errors[sim] is None:
                    errors[sim] = self._divergence(int(sim))
        if errors is None:
            failed, healthy = None, self._all_true
            errors = self._no_errors.copy()
        else:
            failed = errors != None  # noqa: E711 (elementwise on an object array)
            healthy = ~failed

        self._view.update_task()
        if any_reset:
            self._reset_ids(np.flatnonzero(resetting), [None] * n, None)
        rows = partial(_reward_rows, n, stepping if any_reset or any_idle else None)
        columns, reward, ended, info = finish_step(self._view, clipped, healthy, errors,
                                                   self._reward_keys, True, rows)
        observation = _obs_rows(columns, n)
        if self._sensing:
            if any_reset:
                self._measure_rows(observation, np.flatnonzero(resetting), first=True)
            self._measure_rows(observation, np.flatnonzero(stepping & healthy))
        if failed is not None:
            observation[failed] = self._obs[failed]
        if any_idle:
            observation[idle] = self._obs[idle]
        terminated, truncated = self._end_flags(ended, stepping, any_reset)
        self._obs = observation
        return (observation.copy(), np.asarray(reward, dtype=np.float64), terminated,
                truncated, self._info(info))

    def _end_flags(self, terminated: np.ndarray, stepping: np.ndarray,
                   any_reset: bool = True):
        """The step's ``(terminated, truncated)``, only where a sub-env stepped (the rows
        reset this step and the inactive ones have neither), with the episode step counts
        of the time limit and the next step's autoresets (``any_reset``: whether a sub-env
        reset in this step)."""
        self._elapsed += stepping
        if any_reset:
            self._elapsed[self._autoreset & self._active] = 0  # reset in this step
        terminated = terminated & stepping
        truncated = (stepping & (self._elapsed >= self.max_episode_steps)
                     if self.max_episode_steps else np.zeros(self.num_envs, dtype=bool))
        ended = terminated | truncated
        self._autoreset = ended if self._all_active else np.where(
            self._active, ended, self._autoreset)
        return terminated, truncated

    def _bad_state_warnings(self) -> np.ndarray:
        return bad_state_warnings(self.batch.warning[:, :, 1].T)

    def _divergence(self, sim: int) -> str:
        return divergence_message(self.batch.warning[sim, :, 1])

    def _info(self, entries: dict[str, Any]) -> dict[str, Any]:
        """The step's (or the reset's) info from the batch view's ``entries`` (``step_info``:
        the task's, the reward terms', the physics errors): each value as a ``(num_envs,)``
        array (copies: the task state's arrays stay the env's own; the float ones are the
        rows of one new array), each with its ``_<key>`` mask. The masks are one all-True
        array, new in each info."""
        info: dict[str, Any] = {}
        mask, n = np.ones(self.num_envs, dtype=bool), self.num_envs
        floats, float_keys = [], []
        for key, value in entries.items():
            if type(value) is not np.ndarray or value.shape[:1] != (n,):
                info[key] = (np.full(n, value) if isinstance(value, (int, float, np.number))
                             else info_column([value] * n))
            elif value.dtype == np.float64 and value.ndim == 1:
                info[key] = None  # its row of the copy below, in the keys' order
                floats.append(value)
                float_keys.append(key)
            elif value.dtype.kind == "U":  # strings: objects, as VectorEnv._add_info
                info[key] = value.astype(object)
            else:
                info[key] = value.copy()
            info["_" + key] = mask
        if floats:
            info.update(zip(float_keys, np.array(floats)))
        if self._realism:
            info["realism"] = nested_info([env.realism_info() for env in self.envs])
            info["_realism"] = mask
        return info

    def _measure_rows(self, observation: np.ndarray, ids, first: bool = False) -> None:
        """Replace the rows ``ids`` of the true ``observation`` by what each sub-env's
        sensors measure (``first``: the rows' first observation of an episode)."""
        for i in ids:
            observation[i] = self.envs[i].measure(observation[i], first)

    def close_extras(self, **kwargs) -> None:
        if getattr(self, "_renderer", None) is not None:
            self._renderer.close()
        # a constructor that raised (a bad argument) left no sub-envs, and Gymnasium's
        # __del__ still closes the env
        for env in getattr(self, "envs", ()):
            env.close()


def vector_env_class(env_class: type) -> type:
    """The native vector env class of the single env ``env_class`` (the task's
    ``vector_entry_point``): ``<Task>VectorEnv(num_envs, **kwargs)`` is
    ``BatchedVectorEnv(env_class, num_envs, **kwargs)``, with the single env's keyword
    arguments plus ``max_episode_steps``, ``nthread`` and ``looped``."""

    def __init__(self, num_envs: int = 1, **kwargs):
        BatchedVectorEnv.__init__(self, env_class, num_envs, **kwargs)

    name = env_class.__name__.removesuffix("Env") + "VectorEnv"
    return type(name, (BatchedVectorEnv,), {
        "__init__": __init__, "__module__": env_class.__module__, "__qualname__": name,
        "__doc__": f"N ``{env_class.__name__}`` simulations in one ``mujoco.batch`` "
                   "(``hopper_envs.envs.vector.BatchedVectorEnv``)."})


def _nothing() -> None:
    pass


def check_reset_mask(mask, num_envs: int) -> np.ndarray:
    """``options["reset_mask"]`` of ``reset``, checked as ``SyncVectorEnv`` checks it, with
    its exception types and messages: a numpy array (``TypeError``) of shape
    ``(num_envs,)`` (``ValueError``), of ``dtype=bool`` (``TypeError``), with a True
    (``ValueError``)."""
    if not isinstance(mask, np.ndarray):
        raise TypeError(f"`options['reset_mask']` must be a numpy array, got {type(mask)}")
    if mask.shape != (num_envs,):
        raise ValueError(f"`options['reset_mask']` must have shape `({num_envs},)`, got "
                         f"{mask.shape}")
    if mask.dtype != np.bool_:
        raise TypeError(f"`options['reset_mask']` must have `dtype=np.bool_`, got "
                        f"{mask.dtype}")
    if not mask.any():
        raise ValueError("`options['reset_mask']` must contain a boolean array with at "
                         f"least one True value, got reset_mask={mask}")
    return mask


def _reward_rows(num_envs: int, stepping: np.ndarray | None,
                 terms: dict[str, Any]) -> dict[str, np.ndarray]:
    """The reward terms as ``(num_envs,)`` floats, 0 where a sub-env did not step
    (``stepping``; None: every sub-env stepped)."""
    if stepping is not None:
        return {k: np.where(stepping, v, 0.0) for k, v in terms.items()}
    return {k: _rows(v, num_envs) for k, v in terms.items()}


def _rows(value, num_envs: int) -> np.ndarray:
    """A reward term as ``(num_envs,)`` floats: the term's own array when it is one, else
    its value broadcast (as ``np.where`` over every sub-env would give it)."""
    if type(value) is np.ndarray and value.shape == (num_envs,) and value.dtype == np.float64:
        return value
    return np.full(num_envs, value, dtype=np.float64)


def _obs_rows(columns: np.ndarray, num_envs: int) -> np.ndarray:
    """The ``(num_envs, dim)`` observation from a layout's ``(dim, num_envs)`` build."""
    if columns.shape != (columns.shape[0], num_envs):  # an entry the same for all
        columns = np.broadcast_to(columns, (columns.shape[0], num_envs))
    return np.ascontiguousarray(columns.T)
