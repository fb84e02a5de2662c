"""``hopper_envs.quaternion``: MuJoCo's quaternion functions, to rounding, on floats and on
a batch's arrays alike (bit for bit)."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from hopper_envs import quaternion
from hopper_envs.ops import ARRAY, SCALAR


def _unit(rng, n):
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


@pytest.fixture
def quats():
    rng = np.random.default_rng(0)
    a, b = _unit(rng, 500), _unit(rng, 500)
    b[::5] = a[::5]  # no rotation between them
    b[1::5] = -a[1::5]  # the same attitude, the other sign
    b[2::5] = a[2::5] + 1e-9 * rng.normal(size=(100, 4))  # almost none
    return a, b


def test_functions_match_mujoco(quats):
    a, b = quats
    for qa, qb in zip(a, b):
        expected = np.empty(4)
        mujoco.mju_mulQuat(expected, qa, qb)
        np.testing.assert_allclose(quaternion.multiply(qa.tolist(), qb.tolist()), expected,
                                   rtol=0, atol=1e-15)
        matrix = np.empty(9)
        mujoco.mju_quat2Mat(matrix, qa)
        np.testing.assert_allclose(quaternion.to_matrix(qa.tolist()), matrix,
                                   rtol=0, atol=1e-15)
        vector = np.empty(3)
        mujoco.mju_subQuat(vector, qb, qa)
        np.testing.assert_allclose(quaternion.rotation_vector(qb.tolist(), qa.tolist()),
                                   vector, rtol=0, atol=1e-12)
        np.testing.assert_allclose(quaternion.normalize((2.0 * qa).tolist()), qa,
                                   rtol=0, atol=1e-15)


def test_rotation_vector_is_the_geodesic_angle_about_the_axis():
    rng = np.random.default_rng(1)
    for _ in range(200):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = rng.uniform(0, math.pi)
        q = _unit(rng, 1)[0]
        turn = np.empty(4)
        mujoco.mju_axisAngle2Quat(turn, axis, angle)
        target = quaternion.multiply(q.tolist(), turn.tolist())
        vector = quaternion.rotation_vector(target, q.tolist())
        np.testing.assert_allclose(vector, angle * axis, atol=1e-9)
        assert quaternion.norm3(vector) <= math.pi + 1e-12


def test_arrays_give_the_floats_bit_for_bit(quats):
    a, b = quats
    rows = {
        "multiply": quaternion.multiply(ARRAY.unpack(a), ARRAY.unpack(b)),
        "to_matrix": quaternion.to_matrix(ARRAY.unpack(a)),
        "rotation_vector": quaternion.rotation_vector(ARRAY.unpack(b), ARRAY.unpack(a),
                                                      ARRAY),
        "normalize": quaternion.normalize(ARRAY.unpack(3.0 * a), ARRAY),
        "norm3": (quaternion.norm3(ARRAY.unpack(a[:, 1:]), ARRAY),),
    }
    for i, (qa, qb) in enumerate(zip(a.tolist(), b.tolist())):
        single = {
            "multiply": quaternion.multiply(qa, qb),
            "to_matrix": quaternion.to_matrix(qa),
            "rotation_vector": quaternion.rotation_vector(qb, qa, SCALAR),
            "normalize": quaternion.normalize([3.0 * x for x in qa], SCALAR),
            "norm3": (quaternion.norm3(qa[1:], SCALAR),),
        }
        for name, values in single.items():
            assert [float(c[i]) for c in rows[name]] == list(values), (name, i)
