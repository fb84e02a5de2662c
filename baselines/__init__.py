"""Analytic controllers of the source documents: baseline policies and residual bases.

No torch or stable-baselines3 imports here. ``make_baseline(env_id, env)`` returns the
baseline controller for an environment id; ``BaselineResidual(env, scale)`` wraps an env in
the residual on its own baseline.
"""

from __future__ import annotations

from baselines.energy_pumping import EnergyPumpingController, EnergyPumpingGains
from baselines.flip import FlipController, FlipGains
from baselines.hzd.controller import HZDController, HZDGains
from baselines.raibert import RaibertController, RaibertGains
from baselines.residual import BaselineResidual
from baselines.tail3d import Tail3DController, Tail3DGains

_BASELINES = {
    "hopper_envs/VerticalHop-v0": EnergyPumpingController,
    "hopper_envs/ForwardHop-v0": RaibertController,
    "hopper_envs/FrontFlip-v0": FlipController,
    "hopper_envs/BipedWalkHZD-v0": HZDController,
    "hopper_envs/BipedWalkHZDPerturbed-v0": HZDController,
    "hopper_envs/TailReorient3D-v0": Tail3DController,
}


def make_baseline(env_id: str, env):
    """Return the baseline controller for ``env_id``, bound to the unwrapped ``env``."""
    try:
        factory = _BASELINES[env_id]
    except KeyError:
        raise ValueError(
            f"env_id={env_id!r} has no baseline; known: {sorted(_BASELINES)}") from None
    return factory(env)


__all__ = ["BaselineResidual", "EnergyPumpingController", "EnergyPumpingGains",
           "FlipController", "FlipGains", "HZDController", "HZDGains", "RaibertController",
           "RaibertGains", "Tail3DController", "Tail3DGains", "make_baseline"]
