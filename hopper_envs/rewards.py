"""Pure reward terms: physical quantities in, one float out. No ``data``, no ``self``.

Terms are named by their sign: ``reward_*`` are non-negative, ``cost_*`` non-positive
once weighted. Environments multiply each by its ``*_weight`` and report the weighted value
as ``info["reward_<term>"]``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from hopper_envs.ops import SCALAR


def gaussian_tracking(error: float, tolerance: float, ops=SCALAR) -> float:
    """exp(-(error / tolerance)^2): 1 on target, 0.37 at one ``tolerance`` away (``ops``:
    ``hopper_envs.ops.ARRAY`` for a batch's arrays)."""
    ratio = error / tolerance
    return ops.exp(-ratio * ratio)


def reward_alive(healthy: bool) -> float:
    """1 while the robot is healthy, 0 on the step it stops being so (a batch's bool array
    gives one value per simulation)."""
    return healthy * 1.0


def cost_ctrl(action: Sequence[float]) -> float:
    """Squared norm of the (clipped, normalised) action; weight it negatively. A batch's
    ``(num_envs, nu)`` array gives one norm per row, summed in the same order."""
    if type(action) is tuple:  # one env's clipped action (the per-step hot path)
        return sum([a * a for a in action])
    if isinstance(action, np.ndarray) and action.ndim == 2:
        squares = action * action
        total = squares[:, 0]
        for j in range(1, action.shape[1]):
            total = total + squares[:, j]
        return total if action.shape[1] > 1 else total.copy()
    return float(sum([a * a for a in action]))


def reward_geodesic(angle: float, ops=SCALAR) -> float:
    """1 - angle / pi for a geodesic attitude error ``angle`` in [0, pi]: 1 on target, 0 at
    the opposite attitude; linear, so every step towards the target pays."""
    return 1.0 - ops.minimum(abs(angle), math.pi) / math.pi


def cost_joint_limit(normalised: Sequence[float], margin: float, ops=SCALAR) -> float:
    """Sum of ((|q| - (1 - margin)) / margin)^2 over joints whose normalised position ``q``
    (-1..1 across the joint range) is within ``margin`` of a limit; 0 elsewhere (a batch's
    ``(num_envs,)`` arrays, one per joint, with ``ops=ARRAY``, give one sum per row)."""
    total = 0.0
    for q in normalised:
        excess = abs(q) - (1.0 - margin)
        ratio = excess / margin
        total = total + ops.where(excess > 0.0, ratio * ratio, 0.0)
    return total
