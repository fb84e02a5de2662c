"""The generated RABBIT functions (``_generated.py``) over a batch of states, bit for bit.

``over_rows(function)`` compiles a generated function's own source once more, for
``(n, 5)`` states, and returns its matrix for each row, ``(n, rows, cols)``: the code is
the same, with names that act on ``(n,)`` arrays in place of one state's floats. ``cos``
and ``sin`` map ``math``'s over the entries, and each ``x ** k`` becomes a call that maps
Python's ``pow``: numpy's ``x ** 2`` is a square, which rounds differently from the C
library's ``pow`` in the last bit for some values, and the batch must give each row what
the single controller gives its env. The other arithmetic (``+ - * /``) is IEEE in both.
"""

from __future__ import annotations

import ast
import functools
import inspect
import math
import textwrap
import types

import numpy as np

from hopper_envs.ops import ARRAY


def _mapped(function):
    def over(x):
        if isinstance(x, np.ndarray):
            return np.fromiter(map(function, x.tolist()), dtype=np.float64, count=len(x))
        return function(x)
    return over


def _pow(x, exponent):
    """``x ** exponent`` as Python computes it, for each entry of an array ``x``."""
    return ARRAY.pow(x, exponent) if isinstance(x, np.ndarray) else x ** exponent


def _array(rows: list[list]) -> np.ndarray:
    """``np.array`` of the generated code: a matrix of entries (arrays, or floats the same
    for every row) as ``(n, rows, cols)``."""
    entries = [v for row in rows for v in row]
    n = next(len(v) for v in entries if isinstance(v, np.ndarray))
    out = np.empty((len(entries), n))
    for i, v in enumerate(entries):
        out[i] = v
    return out.T.reshape(n, len(rows), len(rows[0]))


class _PowToCall(ast.NodeTransformer):
    def visit_BinOp(self, node):
        self.generic_visit(node)
        if isinstance(node.op, ast.Pow):
            return ast.copy_location(ast.Call(ast.Name("_pow", ast.Load()),
                                              [node.left, node.right], []), node)
        return node


_NAMESPACE = {"cos": _mapped(math.cos), "sin": _mapped(math.sin), "_pow": _pow,
              "np": types.SimpleNamespace(array=_array)}


@functools.cache
def over_rows(function):
    """The generated ``function(q, [qd,] p)`` on ``(n, k)`` arrays of states (each
    argument before ``p``), giving ``(n, rows, cols)``: row ``i`` is
    ``function(q[i], [qd[i],] p)``, to the last bit."""
    tree = ast.fix_missing_locations(_PowToCall().visit(
        ast.parse(textwrap.dedent(inspect.getsource(function)))))
    namespace = {**function.__globals__, **_NAMESPACE}
    exec(compile(tree, inspect.getsourcefile(function), "exec"), namespace)
    code = namespace[function.__name__]

    @functools.wraps(function)
    def batched(*args):
        *states, p = args
        columns = [np.ascontiguousarray(np.asarray(s, dtype=np.float64).T) for s in states]
        return np.asarray(code(*columns, p))
    return batched
