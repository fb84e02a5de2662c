"""Unit quaternions (w, x, y, z) as components, for one simulation or a batch.

The functions take and return tuples of components: Python floats for one simulation, or
``(num_envs,)`` arrays for a batch, with the ``ops`` of ``hopper_envs.ops`` for what plain
arithmetic cannot express. The single env and the vector env call the same functions, so
both give the same numbers, bit for bit. Each follows the MuJoCo function it names
(``mju_mulQuat``, ``mju_quat2Mat``, ``mju_subQuat``); they agree with it to rounding
(``tests/test_quaternion.py``), not bit for bit, since MuJoCo's compiled code may order
the sums differently.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from hopper_envs.ops import SCALAR

#: below this norm a rotation's axis is undefined (MuJoCo's ``mjMINVAL``)
_MINVAL = 1e-15


def quat_from_axis_angle(axis, angle: float) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation by ``angle`` (rad) about unit ``axis``, as
    an array (MuJoCo's ``mju_axisAngle2Quat``)."""
    quat = np.empty(4)
    mujoco.mju_axisAngle2Quat(quat, np.asarray(axis, dtype=float), float(angle))
    return quat


def quat_multiply(a, b) -> np.ndarray:
    """The quaternion product ``a * b`` of two arrays, as an array (MuJoCo's
    ``mju_mulQuat``; ``multiply`` is the same on components)."""
    out = np.empty(4)
    mujoco.mju_mulQuat(out, a, b)
    return out


def norm3(v, ops=SCALAR):
    """Euclidean norm of a 3-vector's components."""
    x, y, z = v
    return ops.sqrt(x * x + y * y + z * z)


def normalize(q, ops=SCALAR):
    """``q`` divided by its norm."""
    w, x, y, z = q
    n = ops.sqrt(w * w + x * x + y * y + z * z)
    return w / n, x / n, y / n, z / n


def multiply(a, b):
    """The product ``a * b`` (rotation ``b`` in the frame of ``a``)."""
    a0, a1, a2, a3 = a
    b0, b1, b2, b3 = b
    return (a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3,
            a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
            a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1,
            a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0)


def to_matrix(q):
    """The rotation matrix of unit ``q``, its 9 entries row-major."""
    q0, q1, q2, q3 = q
    q00, q01, q02, q03 = q0 * q0, q0 * q1, q0 * q2, q0 * q3
    q11, q12, q13 = q1 * q1, q1 * q2, q1 * q3
    q22, q23, q33 = q2 * q2, q2 * q3, q3 * q3
    return (q00 + q11 - q22 - q33, 2 * (q12 - q03), 2 * (q13 + q02),
            2 * (q12 + q03), q00 - q11 + q22 - q33, 2 * (q23 - q01),
            2 * (q13 - q02), 2 * (q23 + q01), q00 - q11 - q22 + q33)


def rotation_vector(target, q, ops=SCALAR):
    """The rotation vector (in the frame of ``q``, rad) that turns ``q`` into ``target``:
    ``q * exp(v) = target``. Its norm is the geodesic angle in [0, pi]."""
    w0, x0, y0, z0 = q
    w, x, y, z = multiply((w0, -x0, -y0, -z0), target)
    sin_half = ops.sqrt(x * x + y * y + z * z)
    small = sin_half < _MINVAL
    scale = ops.where(small, 1.0, sin_half)
    angle = 2.0 * ops.atan2(sin_half, w)
    angle = ops.where(angle > math.pi, angle - 2.0 * math.pi, angle)
    inverse = 1.0 / scale
    # an undefined axis is MuJoCo's (1, 0, 0)
    return (ops.where(small, angle, x * inverse * angle),
            ops.where(small, 0.0, y * inverse * angle),
            ops.where(small, 0.0, z * inverse * angle))
