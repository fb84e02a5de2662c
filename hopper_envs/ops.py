"""The two number types the task logic runs on: one simulation's Python floats, or a batch's
numpy arrays of shape ``(num_envs,)``.

A task's per-step logic (hop tracking, the apex estimate, reward terms, terminations) is
written once, as functions of plain arithmetic and of an ``ops`` namespace for what plain
arithmetic cannot express: a select, a negation, ``exp``. The single env calls them with
``SCALAR`` on floats, the vector env with ``ARRAY`` on arrays; both give the same numbers,
bit for bit (``ARRAY.exp`` maps ``math.exp`` over the entries rather than calling
``np.exp``, whose SIMD kernels may round differently from the C library's).

Rules for code written over ``ops``: use ``&`` and ``|`` on booleans (never ``and``, ``or``,
``if``), ``b ^ True`` for negation (``not`` fails on arrays, ``~`` on Python bools),
``flag * 1.0`` for a 0/1 float and ``ops.where`` for selects; ``abs``, ``+``, ``*``,
comparisons and ``x + flag`` (a count) work on both types as they are. Each ``ops`` call
costs the single env a Python call, so the hot paths use the operators where they can. ``round`` rounds
half to even in both (Python's ``round`` and ``np.round``).

Vector quantities (a quaternion, a tail state) are held as arrays, ``(k,)`` for one
simulation and ``(num_envs, k)`` for a batch; ``ops.unpack`` gives their ``k`` components
(floats, or ``(num_envs,)`` arrays) for the arithmetic, and ``ops.pack`` puts components
back into the array. ``sqrt`` is correctly rounded in both (IEEE 754), and ``ARRAY.atan2``
maps ``math.atan2`` over the entries, as ``exp`` (and ``hypot``, ``cos`` and ``asin``;
``pow``, Python's ``x ** k``, which for ``k = 2`` differs in the last bit from numpy's
square for some values).
``minimum``/``maximum`` are Python's ``min``/``max`` on floats; ``any`` tells whether a
flag (or any entry of a batch's flags) is set, for a branch that the whole batch can skip.
"""

from __future__ import annotations

import math
import operator
from types import SimpleNamespace

import numpy as np


def _scalar_where(condition, if_true, if_false):
    return if_true if condition else if_false


def _array_exp(x: np.ndarray) -> np.ndarray:
    return np.fromiter(map(math.exp, x.tolist()), dtype=np.float64, count=len(x))


def _array_atan2(y: np.ndarray, x: np.ndarray) -> np.ndarray:
    return np.fromiter(map(math.atan2, y.tolist(), x.tolist()), dtype=np.float64,
                       count=len(y))


def _mapped(function):
    """``function`` of ``math`` over the entries of a ``(num_envs,)`` array."""
    def over(x: np.ndarray) -> np.ndarray:
        return np.fromiter(map(function, x.tolist()), dtype=np.float64, count=len(x))
    return over


def _array_hypot(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.fromiter(map(math.hypot, x.tolist(), y.tolist()), dtype=np.float64,
                       count=len(x))


def _array_pow(x: np.ndarray, exponent) -> np.ndarray:
    return np.fromiter(map(pow, x.tolist(), [exponent] * len(x)), dtype=np.float64,
                       count=len(x))


def _scalar_pack(components) -> np.ndarray:
    return np.array(components, dtype=np.float64)


def _array_pack(components) -> np.ndarray:
    return np.stack(components, axis=1)


def _array_unpack(array: np.ndarray) -> tuple[np.ndarray, ...]:
    return tuple(np.ascontiguousarray(array.T))


#: one simulation: Python floats and bools
SCALAR = SimpleNamespace(where=_scalar_where, exp=math.exp, sqrt=math.sqrt, atan2=math.atan2,
                         hypot=math.hypot, pow=operator.pow, cos=math.cos, asin=math.asin,
                         minimum=min, maximum=max, any=bool, round=round,
                         unpack=np.ndarray.tolist, pack=_scalar_pack, name="scalar")
#: a batch: numpy arrays of shape (num_envs,)
ARRAY = SimpleNamespace(where=np.where, exp=_array_exp, sqrt=np.sqrt, atan2=_array_atan2,
                        hypot=_array_hypot, pow=_array_pow, cos=_mapped(math.cos),
                        asin=_mapped(math.asin), minimum=np.minimum, maximum=np.maximum,
                        any=np.any, round=np.round, unpack=_array_unpack, pack=_array_pack,
                        name="array")
