"""The ``Controller`` protocol every analytic controller follows, and ``make_baseline``,
the baseline controller of an env id (its ``TaskSpec.baseline``)."""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np

from hopper_envs.tasks import TASKS


@runtime_checkable
class Controller(Protocol):
    """An analytic controller: built as ``Controller(env)`` on the unwrapped env, it may
    read the env's model constants there (masses, stiffnesses, actuator limits) and keep
    them, with its frozen, unit-annotated gains (a dataclass).

    ``reset()`` forgets the episode's state (call it after every ``env.reset``);
    ``act(env)`` returns the action for the env's current state, in the env's normalised
    action space (``float32``, within [-1, 1], actuator order).

    What a controller may read (privileged state is fine for a baseline):

    * the robot's physical quantities through the named accessors of ``env.physics``
      (``TailedHopperPhysics``, ``Tail3DPhysics``, ``RabbitPhysics``: ``body_pitch()``,
      ``hop_state()``, ``pinned_state(stance)``, ``gravity()`` ...);
    * the task's named env accessors: its command (``env.target_height``,
      ``env.target_speed``, ``env.target_quat``, ``env.attitude_error_vector``), its
      trackers (``env.hops``, ``env.flip``: read-only), ``env.stance_leg``,
      ``env.stance_estimate``, the clock ``env.time``, ``env.dt``,
      ``env.flight_duration`` and ``env.actuator_names``.

    Never ``env.data`` or ``env.model`` arrays by index, and never a write: a controller
    does not set simulation or task state (no ``qpos``, ``ctrl`` or tracker changes).

    Optionally, a controller written over ``env.ops`` (as the envs' task logic is: floats
    for one env, ``(num_envs,)`` arrays on a vector env's batch view) also acts on a whole
    batch at once: it says so with ``batch_state()`` (its episode state as a dict of
    numbers and arrays) and ``set_batch_state(state)``, and ``baselines.batch.BatchController`` runs
    it (every baseline of the suite does).
    """

    def reset(self) -> None:
        """Forget the episode's state (the env was reset)."""

    def act(self, env: Any) -> np.ndarray:
        """The normalised action for the current state of the unwrapped ``env``."""


def make_baseline(env_id: str, env):
    """Return the baseline controller of ``env_id`` (its ``TaskSpec.baseline``), bound to
    the unwrapped ``env``."""
    spec = TASKS.get(env_id)
    if spec is None or spec.baseline is None:
        known = sorted(i for i, row in TASKS.items() if row.baseline)
        raise ValueError(f"env_id={env_id!r} has no baseline; known: {known}")
    return spec.make_baseline(env)
