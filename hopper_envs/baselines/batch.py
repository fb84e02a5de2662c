"""A baseline over a native vector env's whole batch: one controller, its episode state held
as ``(num_envs,)`` arrays.

A controller written over ``env.ops`` (``hopper_envs.ops``, as the envs' task logic is)
acts on a single env's floats and on a vector env's batch view (``BatchedVectorEnv.view``)
alike. It says so with ``batch_state()`` (its episode state: a dict of numbers, as
``reset()`` leaves it) and ``set_batch_state(state)``. ``BatchController`` stacks that
state once per sub-env, resets the rows of the sub-envs that reset, and runs the one
controller on the view: one Python call per step for the whole batch, where a looped
vector env calls ``num_envs`` controllers on ``num_envs`` single envs that it keeps
current by copying every simulation back. Row ``i`` gets the action that the controller
would give sub-env ``i``'s single env, bit for bit (``tests/test_vector.py``).
"""

from __future__ import annotations

import numpy as np

from hopper_envs.envs.batch_state import RowWriter, stack
from hopper_envs.tasks import load_reference, task


def acts_on_batches(controller_class: type) -> bool:
    """Whether the controller class acts on a batch view (``batch_state`` and
    ``set_batch_state``, its logic written over ``env.ops``)."""
    return callable(getattr(controller_class, "batch_state", None)) \
        and callable(getattr(controller_class, "set_batch_state", None))


def baseline_on_arrays(env_id: str) -> bool:
    """Whether the task's baseline acts on its native vector env's arrays (a vector env
    with a batch view, and a baseline class that ``acts_on_batches``)."""
    spec = task(env_id)
    return (spec.vector_entry_point is not None and spec.baseline is not None
            and acts_on_batches(load_reference(spec.baseline)))


def batch_baselines(env_id: str, venv):
    """The task's baseline for every sub-env of the native vector env ``venv``: one
    ``BatchController`` on the first sub-env where ``venv`` runs on arrays, else one
    controller per sub-env (a looped ``venv``)."""
    inner, make = venv.unwrapped, task(env_id).make_baseline
    if inner.looped:
        return [make(env) for env in inner.envs]
    return BatchController(make(inner.envs[0]), venv.num_envs)


class BatchController:
    """``controller`` acting on all ``num_envs`` rows of a batch view at once.

    Args:
        controller: a controller of a class that ``acts_on_batches``, bound to one of the
            vector env's single envs (its model constants are the batch's).
        num_envs: the number of rows.
    """

    def __init__(self, controller, num_envs: int):
        if not acts_on_batches(type(controller)):
            raise ValueError(f"controller={type(controller).__name__} does not act on "
                             "batches (no batch_state/set_batch_state)")
        self.controller = controller
        self.num_envs = int(num_envs)
        controller.reset()
        self._fresh = controller.batch_state()
        controller.set_batch_state(stack([self._fresh] * self.num_envs))
        self._write_rows = RowWriter(controller.batch_state())

    def reset(self, mask=None) -> None:
        """Forget the episode state of the rows of ``mask`` (``(num_envs,)`` bools; all
        rows when None)."""
        ids = (np.arange(self.num_envs) if mask is None
               else np.flatnonzero(np.asarray(mask, dtype=bool)))
        if len(ids):
            c = self.controller
            c.set_batch_state(self._write_rows(c.batch_state(), ids.tolist(),
                                               [self._fresh] * len(ids)))

    def act(self, view) -> np.ndarray:
        """The ``(num_envs, nu)`` normalised actions for the batch view's current state.

        Every row is computed, also those of sub-envs that do not act in this step (a
        finished or failed episode, whose numbers may be nan or inf): numpy's warnings for
        them are off, as Python's float arithmetic has none."""
        with np.errstate(invalid="ignore", over="ignore"):
            return self.controller.act(view)
