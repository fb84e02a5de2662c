"""The control step, written once for the single env and the native vector env.

A control step is the same in both: check the action and clip it to [-1, 1], write the
controls, step the physics, tell a diverged simulation, advance the task state
(``update_task``), then finish: the observation, the reward terms, the reward (their sum),
the termination and the info. The single env (``hopper_envs.envs.base``) runs it on one
simulation's Python floats; the native vector env (``hopper_envs.envs.vector``) on its
batch view, whose task hooks run on ``(num_envs,)`` arrays (``hopper_envs.ops``). The
pieces here serve both, so the two cannot drift apart:

* ``clip_action``: the action check (its shape, numbers, finite) and the clip. One env's
  ``(nu,)`` action comes back as a tuple of floats (the single env's hot path: its reward
  terms take the tuple as it is), a vector env's ``(num_envs, nu)`` actions as an array.
  Bad input raises ``ValueError`` (another shape, not numbers, NaN or inf), except a scalar
  where a vector env wants rows: ``TypeError``, as ``SyncVectorEnv``, which cannot iterate
  over it.
* ``diverged``: whether MuJoCo reset a diverged simulation during the step, from the
  clocks and the bad-state warning counters (``bad_state_warnings``), on floats or on
  arrays; ``divergence_message`` is the ``info["physics_error"]`` that reports it.
* ``finish_step``: everything after ``update_task`` (and a vector env's autoresets of the
  sub-envs whose episode ended): ``observe``, ``reward_terms``, their sum,
  ``is_terminated`` (or a physics fault) and ``task_info``, completed by ``step_info``.
* ``step_info``: the one assembly of a step's or a reset's info: the task's entries, the
  reward terms as ``reward_<term>`` (``reward_keys``) and ``physics_error``.

What stays with each env is what only it has: the single env's controls and
``mj_step``, the vector env's batch call, its masks (the sub-envs that reset, stand idle
or failed) and its info columns.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from typing import Any

import mujoco
import numpy as np

#: MuJoCo's warnings of a bad state (qacc, qpos or qvel non-finite or above mjMAXVAL), after
#: which it resets the simulation
BAD_STATE = (int(mujoco.mjtWarning.mjWARN_BADQACC), int(mujoco.mjtWarning.mjWARN_BADQPOS),
             int(mujoco.mjtWarning.mjWARN_BADQVEL))
_QACC, _QPOS, _QVEL = BAD_STATE


def clip_action(action, shape: tuple[int, ...]):
    """The action checked and clipped to [-1, 1] (finite values outside it act as the
    bound, and costs see the clipped action).

    Args:
        action: one env's action (``shape`` is ``(nu,)``), or a vector env's actions, one
            row per sub-env (``shape`` is ``(num_envs, nu)``).
        shape: the shape the action must have.

    Returns:
        For one env, a tuple of ``nu`` Python floats; for a vector env, a float64 array of
        ``shape``.

    Raises:
        ValueError: an action of another shape, not numbers, or not finite.
        TypeError: a scalar where ``shape`` has rows (``SyncVectorEnv`` cannot iterate
            over it).
    """
    if len(shape) == 1:
        if type(action) is np.ndarray and action.dtype.kind == "f":
            array = action  # the common case, without a copy
        else:
            try:
                array = np.asarray(action, dtype=np.float64)
            except (TypeError, ValueError) as exc:
                raise ValueError(
                    f"action must be numeric with shape {shape}: {exc}") from exc
        if array.shape != shape:
            raise ValueError(f"action has shape {array.shape}, expected {shape}")
        values = array.tolist()
        if not all(map(math.isfinite, values)):
            raise ValueError(f"action must be finite, got {values}")
        return tuple([-1.0 if v < -1.0 else 1.0 if v > 1.0 else v for v in values])
    try:
        array = np.asarray(action, dtype=np.float64)  # float64 for every dtype given
    except (TypeError, ValueError) as exc:
        raise ValueError(f"actions must be numeric with shape {shape}: {exc}") from exc
    if array.shape != shape:
        if array.ndim == 0:
            raise TypeError(f"actions must be an array of shape {shape}, one row per "
                            f"sub-env; got the scalar {action!r}")
        raise ValueError(f"actions have shape {array.shape}, expected {shape}")
    finite = np.isfinite(array)
    if not finite.all():
        bad = np.flatnonzero(~finite.all(axis=1)).tolist()
        raise ValueError(f"actions must be finite; sub-envs {bad} are not")
    return np.minimum(np.maximum(array, -1.0), 1.0)  # np.clip, but faster


def diverged(time, time_before, min_advance: float, warnings_before=0, warnings=0):
    """Whether a control step diverged: MuJoCo checks every physics step for NaN, inf or
    magnitudes above ``mjMAXVAL`` in qpos, qvel and qacc, and on a hit it warns and resets
    the simulation, which sets the clock back to 0.

    A step whose clock did not advance by ``min_advance`` (``frame_skip - 1/2`` physics
    steps) therefore diverged. MuJoCo integrates the physics step it reset in, so from
    ``t = 0`` the clock alone cannot tell: a step that started before ``min_advance`` (the
    first of an episode) also diverged where its bad-state warning count changed.

    Args:
        time: the clock after the step: a float, or a vector env's ``(num_envs,)``.
        time_before: the clock before it.
        min_advance: the least advance of a step that did not diverge, s.
        warnings_before: the bad-state warning count (``bad_state_warnings``) before the
            step. It counts only where ``time_before < min_advance``, so an env reads the
            counters only when a step starts there (else it passes 0, the default).
        warnings: the count after the step, likewise.

    Returns:
        A bool, or a ``(num_envs,)`` bool array.
    """
    late = (time >= time_before + min_advance) ^ True  # NaN clocks too
    return late | ((time_before < min_advance) & (warnings != warnings_before))


def bad_state_warnings(numbers: np.ndarray):
    """The bad-state warnings (``BAD_STATE``) counted so far, from MuJoCo's counters by
    ``mjtWarning`` (the first axis): of one simulation's (``data.warning.number``) a
    number, of a batch's ``(mjNWARNING, num_envs)`` an array."""
    return numbers[_QACC] + numbers[_QPOS] + numbers[_QVEL]


def divergence_message(warning_numbers) -> str:
    """``info["physics_error"]`` of a diverged step, from MuJoCo's warning counters (one
    per ``mjtWarning``)."""
    summary = {mujoco.mjtWarning(i).name: int(n) for i, n in enumerate(warning_numbers) if n}
    return ("MuJoCo diverged and reset the simulation (bad qpos, qvel or qacc); "
            f"warnings: {summary}")


def reward_keys(term_names: Iterable[str]) -> tuple[str, ...]:
    """The info keys of the reward terms: ``reward_<term>``, in the terms' order."""
    return tuple(f"reward_{name}" for name in term_names)


def step_info(task_info: dict[str, Any], keys: tuple[str, ...], rewards: Iterable,
              physics_error) -> dict[str, Any]:
    """A step's (or a reset's) info: ``task_info``, the task's own entries (completed in
    place and returned), then each reward term's value under its key (``keys``, from
    ``reward_keys``; ``rewards`` in the same order), then ``physics_error`` (None or a
    message; a vector env's ``(num_envs,)`` of them)."""
    task_info.update(zip(keys, rewards))
    task_info["physics_error"] = physics_error
    return task_info


def finish_step(task, action, healthy, physics_error, keys: tuple[str, ...],
                observe: bool = True, rows: Callable[[dict], dict] | None = None):
    """The step's results once the task state is up to date (the env called
    ``update_task``, and a vector env reset the sub-envs whose episode ended), in the task
    protocol's order: ``observe``, ``reward_terms``, ``is_terminated``, ``task_info``.

    Args:
        task: the single env, or a vector env's batch view (the same hooks on arrays).
        action: the clipped action (``clip_action``), as the reward terms take it.
        healthy: no physics fault in the step: a bool, or ``(num_envs,)`` bools.
        physics_error: ``info["physics_error"]`` (``step_info``).
        keys: the reward terms' info keys (``reward_keys``).
        observe: False: skip ``observe`` (a single env's failed step returns its previous
            observation).
        rows: the reward terms as the env reports them, from the task's (a vector env's
            ``(num_envs,)`` rows, 0 where a sub-env did not step); None: as they are.

    Returns:
        ``(observation, reward, terminated, info)``: ``observe()``'s result (None without
        ``observe``), the sum of the reward terms, whether the task or a physics fault
        ends the episode, and the info of ``step_info``.
    """
    observation = task.observe() if observe else None
    terms = task.reward_terms(action, healthy=healthy)
    if rows is not None:
        terms = rows(terms)
    reward = sum(terms.values())
    terminated = task.is_terminated() | (healthy ^ True)
    return observation, reward, terminated, step_info(task.task_info(), keys,
                                                      terms.values(), physics_error)
