"""Pure reward terms: physical quantities in, one float out. No ``data``, no ``self``.

Terms are named by their sign: ``reward_*`` are non-negative, ``cost_*`` non-positive
once weighted. Environments multiply each by its ``*_weight`` and report the weighted value
as ``info["reward_<term>"]``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence


def gaussian_tracking(error: float, tolerance: float) -> float:
    """exp(-(error / tolerance)^2): 1 on target, 0.37 at one ``tolerance`` away."""
    ratio = error / tolerance
    return math.exp(-ratio * ratio)


def reward_alive(healthy: bool) -> float:
    """1 while the robot is healthy, 0 on the step it stops being so."""
    return 1.0 if healthy else 0.0


def cost_ctrl(action: Sequence[float]) -> float:
    """Squared norm of the (clipped, normalised) action; weight it negatively."""
    return float(sum([a * a for a in action]))
