"""The task state a native vector env holds as arrays, beside its ``mujoco.batch``.

``stack`` turns the sub-envs' task states (a task's ``TaskState`` dataclass, and the dicts,
tuples and numbers in it) into one of the same structure whose leaves are
``(num_envs, ...)`` arrays; ``RowWriter`` (and ``with_rows``) write some sub-envs' rows of
it after their resets; ``batch_copy`` makes the batch view, the copy of one env whose task
methods then run on those arrays (``hopper_envs.envs.vector``).
"""

from __future__ import annotations

import copy
import dataclasses
import functools
from typing import Any

import numpy as np

from hopper_envs.ops import ARRAY

#: characters of a string in the task state's arrays (a phase name): numpy's fixed-width
#: strings keep the task logic's selects and comparisons fast; a longer one is refused
_STRING_WIDTH = 16


# -- stacking task state -------------------------------------------------------------------
def stack(values: list) -> Any:
    """One container of ``(n,)`` arrays from ``n`` single-env values of the same structure:
    numbers, bools and strings, and dicts, named tuples and dataclasses of them."""
    first = values[0]
    if isinstance(first, dict):
        return {k: stack([v[k] for v in values]) for k in first}
    if isinstance(first, tuple) and hasattr(first, "_fields"):
        return type(first)(*(stack([getattr(v, f) for v in values]) for f in first._fields))
    if dataclasses.is_dataclass(first):
        out = copy.copy(first)
        for f in dataclasses.fields(first):
            setattr(out, f.name, stack([getattr(v, f.name) for v in values]))
        return out
    if isinstance(first, str):
        _check_width(values)
        return np.array(values, dtype=f"<U{_STRING_WIDTH}")
    return np.array(values)


def _check_width(strings) -> None:
    """``ValueError`` for a string of the task state longer than ``_STRING_WIDTH``, which a
    fixed-width array would cut."""
    long = [v for v in strings if len(v) > _STRING_WIDTH]
    if long:
        raise ValueError(f"task state strings {long} are longer than {_STRING_WIDTH} "
                         "characters (hopper_envs.envs.vector._STRING_WIDTH)")


def with_rows(container: Any, ids: list[int], values: list) -> Any:
    """``container`` (from ``stack``) with rows ``ids`` set to the single-env ``values``;
    the arrays are copied, never written in place (the task logic may share them). A
    caller that sets rows of one structure at every reset keeps a ``RowWriter``."""
    return RowWriter(container)(container, ids, values)


class RowWriter:
    """``with_rows`` for containers of one structure (that of ``example``, from ``stack``):
    the structure is walked once, here, so that each call only copies the leaf arrays and
    sets their rows (a native vector env sets rows of its task state at every reset). A
    single-env value has the container's structure with scalars (or vectors) for leaves,
    so the same walk lists its leaves, in the same order."""

    def __init__(self, example: Any):
        self._flatten, self._build = self._plan(example)
        leaves: list = []
        self._flatten(example, leaves)
        #: the leaves that hold strings (their new rows are checked against the width)
        self._strings = [j for j, leaf in enumerate(leaves)
                         if isinstance(leaf, np.ndarray) and leaf.dtype.kind == "U"]

    def __call__(self, container: Any, ids: list[int], values: list) -> Any:
        leaves: list = []
        self._flatten(container, leaves)
        rows = []  # by sub-env: its value's leaves
        for value in values:
            row: list = []
            self._flatten(value, row)
            rows.append(row)
        for j in self._strings:
            _check_width([row[j] for row in rows])
        out = []
        for j, leaf in enumerate(leaves):
            array = leaf.copy() if type(leaf) is np.ndarray else np.array(leaf)
            for i, row in zip(ids, rows):
                array[i] = row[j]
            out.append(array)
        return self._build(container, iter(out))

    def _plan(self, example: Any):
        """``(flatten, build)`` for containers like ``example``: ``flatten(c, out)`` appends
        its leaves to ``out`` and ``build(c, leaves)`` is ``c`` with its leaves taken in
        turn from the iterator ``leaves``."""
        def plans(pairs):  # (name, value) -> (name, flatten, build)
            return [(name, *self._plan(value)) for name, value in pairs]

        if isinstance(example, dict):
            parts = plans(example.items())

            def flatten_dict(c, out):
                for k, flatten, _ in parts:
                    flatten(c[k], out)
            return flatten_dict, lambda c, leaves: {k: build(c[k], leaves)
                                                    for k, _, build in parts}
        if isinstance(example, tuple) and hasattr(example, "_fields"):
            cls, fields = type(example), example._fields
            parts = plans((f, getattr(example, f)) for f in fields)

            def flatten_tuple(c, out):
                for (_, flatten, _), v in zip(parts, c):
                    flatten(v, out)
            return flatten_tuple, lambda c, leaves: cls(*(build(v, leaves)
                                                          for (_, _, build), v in zip(parts, c)))
        names = _dataclass_fields(type(example))
        if names is not None:
            parts = plans((n, getattr(example, n)) for n in names)

            def flatten_dataclass(c, out):
                for n, flatten, _ in parts:
                    flatten(getattr(c, n), out)

            def build_dataclass(c, leaves):
                out = object.__new__(type(c))  # a shallow copy, as copy.copy but faster
                out.__dict__.update(c.__dict__)
                for n, _, build in parts:
                    setattr(out, n, build(getattr(c, n), leaves))
                return out
            return flatten_dataclass, build_dataclass
        return (lambda c, out: out.append(c)), (lambda c, leaves: next(leaves))


@functools.cache
def _dataclass_fields(cls: type) -> tuple[str, ...] | None:
    """The field names of the dataclass ``cls`` (None for another type), looked up once
    per type: ``with_rows`` runs at every reset."""
    if not dataclasses.is_dataclass(cls):
        return None
    return tuple(f.name for f in dataclasses.fields(cls))


def batch_copy(env, physics, time: np.ndarray):
    """A shallow copy of the single env ``env`` that runs its task hooks on a batch (a
    task's ``batch_view``): ``physics`` reads the batch, ``data.time`` is the batch's clock,
    ``_ops`` is ``ARRAY`` and ``set_batch_state`` sets its ``task_state``."""
    view = copy.copy(env)
    view._ops = ARRAY
    view.physics = physics
    view.data = _BatchClock(time)
    view.np_random = None  # each sub-env's generator is its own single env's
    return view


class _BatchClock:
    """The ``data.time`` a batch view reads: a copy of the batch's clock."""

    def __init__(self, time: np.ndarray):
        self._time = time

    @property
    def time(self) -> np.ndarray:
        return self._time.copy()
