"""The task protocol: what a task implements, and what the env builds on it.

A task is a subclass of ``HopperEnvBase`` (``hopper_envs.envs.base``), which inherits
``Task``. As in dm_control's ``control.Task``, the hooks the step and the reset cannot do
without are abstract, and the optional ones have a default; as in MuJoCo Playground's
``State``, a task's episode state is one dataclass, ``task_state``, a subclass of
``TaskState`` that lists its fields once. The env moves that one object: a snapshot
deep-copies it, pickling goes through the snapshot, and a native vector env
(``hopper_envs.envs.vector``) stacks the sub-envs' states field by field into one state of
``(num_envs,)`` arrays that the task's per-step hooks run on (``ops``: floats in a single
env, arrays on the batch view).

Required hooks (abstract):

=================================== ======================================================
hook                                called, and what it does
=================================== ======================================================
``setup_task()``                    once, after the model is loaded: physics accessors,
                                    randomisers, cached constants
``init_task(command)``              at every reset (and once at construction with ``None``),
                                    after the keyframe, the dynamics draw and the noise: builds
                                    a new ``task_state`` from the physics and the command
``update_task()``                   after each step's physics (dm_control's ``after_step``):
                                    advances ``task_state``
``observe()``                       the observation, from ``task_state`` and the physics
``reward_terms(action, healthy)``   the reward terms by name (``reward_term_names``); the
                                    reward is their sum
``is_terminated()``                 whether the episode ends (a fall); physics faults end it
                                    anyway
``task_info()``                     the task's ``info`` entries (the env adds ``reward_<term>``
                                    and ``physics_error``)
``sample_command()``                the command drawn at a reset without options
``command_from_options(options)``   the command ``reset(options=...)`` fixes (None: draw
                                    one); raises ``ValueError`` before any state changes
=================================== ======================================================

Optional hooks (the default in brackets):

=================================== ======================================================
``start_state()``                   at construction: ``(init_qpos, init_qvel)``, where a reset
                                    with ``reset_noise_scale=0`` starts (the start keyframe's,
                                    ``HopperEnvBase``)
``randomize_dynamics()``            at a reset, before the noise: draw the episode's model
                                    parameters and apply them (nothing)
``apply_reset_noise()``             at a reset: the start state's noise (uniform on qpos and
                                    qvel, ``HopperEnvBase``)
``snapshot_extra()``                what a snapshot keeps beyond ``task_state``, the last
                                    observation and the last action: the episode state of a
                                    helper that the batch does not hold as rows (the biped's
                                    push schedule) (``{}``)
``after_restore(extra)``            after ``restore`` set ``task_state``: re-apply to the model
                                    what the state implies (domain randomisation draws),
                                    re-derive what is read from the physics (nothing)
``batch_view(bound, batch, envs)``  a copy of the env over a ``mujoco.batch`` (its physics
                                    reads the batch's arrays); None: the vector env loops over
                                    single envs (None)
``after_batch_rows(ids)``           on a batch view, after the vector env set the rows ``ids``
                                    of ``task_state`` (None: all): hand the rows' physics
                                    constants to the batch physics (spring scales), re-read the
                                    helpers that stay with the sub-envs (push schedules)
                                    (nothing)
=================================== ======================================================

Generic over ``task_state`` (written once, here): ``snapshot``/``restore``,
``__getstate__``/``__setstate__``, ``batch_state``/``set_batch_state`` and
``randomizes_model``.
"""

from __future__ import annotations

import abc
import copy
import dataclasses
from typing import Any

import mujoco
import numpy as np


@dataclasses.dataclass
class TaskState:
    """Base of a task's episode state: a dataclass whose fields are everything the task's
    per-step hooks read and write (each a number, bool, string, array, or a dict, named
    tuple or dataclass of them, so that a vector env can stack it into ``(num_envs,)``
    arrays). A task subclasses it and lists its fields once, grouped with a docstring each.

    Attributes:
        command: the episode's task command by name (the ``reset(options=...)`` keys).
    """

    command: dict[str, Any]


class Task(abc.ABC):
    """The task protocol (see the module docstring): the hooks a task implements, and the
    snapshots, pickling and batch rows built on its ``task_state``."""

    #: the task's episode state (a ``TaskState`` subclass), set by ``init_task``
    task_state: TaskState
    #: the names of the reward terms, in ``info`` order
    reward_term_names: tuple[str, ...] = ()

    # -- required hooks --------------------------------------------------------------------
    @abc.abstractmethod
    def setup_task(self) -> None:
        """Build the task's helpers (physics accessors, randomisers, cached constants):
        called once, after the model is loaded and before the first ``init_task``."""

    @abc.abstractmethod
    def init_task(self, command: dict[str, Any] | None = None) -> None:
        """Start the episode's ``task_state`` from the current state (every reset, and once
        at construction with ``command=None``)."""

    @abc.abstractmethod
    def update_task(self) -> None:
        """Advance ``task_state`` by the step whose physics just ran."""

    @abc.abstractmethod
    def observe(self) -> np.ndarray:
        """The observation (``observation_layout``'s ``build``)."""

    @abc.abstractmethod
    def reward_terms(self, action: tuple[float, ...], healthy: bool) -> dict[str, float]:
        """The reward terms by name, weighted (costs negative), from the clipped ``action``;
        ``healthy`` is False on a step with a physics fault."""

    @abc.abstractmethod
    def is_terminated(self) -> bool:
        """Whether the task ends the episode (physics faults end it anyway)."""

    @abc.abstractmethod
    def task_info(self) -> dict[str, Any]:
        """The task's ``info`` entries, as of the latest step."""

    @abc.abstractmethod
    def sample_command(self) -> dict[str, Any]:
        """The command of a reset without options, drawn from ``np_random``."""

    @abc.abstractmethod
    def command_from_options(self, options: dict | None) -> dict[str, Any] | None:
        """The command ``reset(options=...)`` fixes, or None to draw one; ``ValueError``
        for options the task does not take (before any state changes)."""

    # -- optional hooks --------------------------------------------------------------------
    def randomize_dynamics(self) -> None:
        """Draw the episode's model parameters and apply them (domain randomisation)."""

    def snapshot_extra(self) -> dict[str, Any]:
        """What a snapshot keeps beyond ``task_state``, the last observation and the last
        action (``restore`` hands a copy of it to ``after_restore``)."""
        return {}

    def realism_snapshot(self) -> Any:
        """The episode's realism state, for a snapshot (None: the env has none)."""
        return None

    def restore_realism(self, state: Any) -> None:
        """Take back ``realism_snapshot``'s state (and re-apply its draw to the model)."""

    def after_restore(self, extra: dict[str, Any]) -> None:
        """After ``restore`` set the physics and ``task_state``: re-apply to the model what
        the state implies, re-derive what is read from the physics, take back ``extra``
        (a copy of ``snapshot_extra``'s)."""

    def batch_view(self, bound: dict[str, np.ndarray], batch, envs: list):
        """A copy of this env that runs its task hooks on the arrays of ``batch`` (its
        ``bound`` state fields), beside the sub-envs' single envs ``envs`` (see
        ``hopper_envs.envs.vector``); None (a task without one): the vector env loops."""
        return None

    def after_batch_rows(self, ids: list[int] | None) -> None:
        """On a batch view, after ``set_batch_state`` set the rows ``ids`` of
        ``task_state`` (None: every row)."""

    # -- built on the state ----------------------------------------------------------------
    @property
    def command(self) -> dict[str, Any]:
        """The episode's task command by name (``task_state.command``)."""
        return self.task_state.command

    def randomizes_model(self) -> bool:
        """Whether resets change this env's model (domain randomisation is on)."""
        randomizer = getattr(self, "_randomizer", None)
        return randomizer is not None and randomizer.enabled

    def batch_state(self) -> TaskState:
        """The state a vector env stacks, one row per sub-env: ``task_state``."""
        return self.task_state

    def set_batch_state(self, state: TaskState, ids: list[int] | None = None) -> None:
        """Hold ``state`` (``task_state`` of ``(num_envs,)`` arrays) on a batch view; ``ids``
        are the sub-envs whose rows changed (None: all)."""
        self.task_state = state
        self.after_batch_rows(ids)

    def snapshot(self) -> dict[str, Any]:
        """The env's episode state now: the physics (MuJoCo's integration state, which
        holds the controls and applied forces, and the sensors), the random generator,
        ``task_state``, the last observation and action, and ``snapshot_extra``.
        ``restore(snapshot)`` on this env puts it back, and the episode then goes on bit
        for bit as it did from here (a planner rolls out from one state many times, as
        ``train.corrector`` does)."""
        spec = mujoco.mjtState.mjSTATE_INTEGRATION
        physics = np.empty(mujoco.mj_stateSize(self.model, spec))
        mujoco.mj_getState(self.model, self.data, physics, spec)
        rng = None if self._np_random is None else self._np_random.bit_generator.state
        return {"physics": physics, "sensordata": self.data.sensordata.copy(),
                "np_random": rng, "np_random_seed": self._np_random_seed,
                "task": copy.deepcopy(self.task_state), "obs": self._obs.copy(),
                "last_action": self._last_action, "realism": self.realism_snapshot(),
                "extra": copy.deepcopy(self.snapshot_extra())}

    def restore(self, snapshot: dict[str, Any]) -> None:
        """Return to a ``snapshot`` of this env (of the same model: a task that randomises
        its model re-applies the episode's draw in ``after_restore``)."""
        spec = mujoco.mjtState.mjSTATE_INTEGRATION
        mujoco.mj_setState(self.model, self.data, snapshot["physics"], spec)
        mujoco.mj_forward(self.model, self.data)
        self.data.sensordata[:] = snapshot["sensordata"]
        if snapshot["np_random"] is not None:
            generator = np.random.Generator(np.random.PCG64())
            generator.bit_generator.state = snapshot["np_random"]
            self._np_random = generator
            self._np_random_seed = snapshot["np_random_seed"]
        self.task_state = copy.deepcopy(snapshot["task"])
        self._obs = snapshot["obs"].copy()
        self._last_action = tuple(snapshot["last_action"])
        self.restore_realism(snapshot.get("realism"))
        self.after_restore(copy.deepcopy(snapshot["extra"]))

    def __getstate__(self) -> dict[str, Any]:
        return {"init_kwargs": self._init_kwargs, **self.snapshot()}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(**state["init_kwargs"])
        self.restore(state)
