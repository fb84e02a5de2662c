"""Analytic controllers of the source documents: baseline policies and residual bases.

No torch or stable-baselines3 imports here. Every controller follows the ``Controller``
protocol. ``make_baseline(env_id, env)`` returns the baseline controller for an environment
id (both in ``hopper_envs.baselines.base``); ``BaselineResidual(env, scale)`` wraps an env
in the residual on its own baseline.
"""

from __future__ import annotations

from hopper_envs.baselines.base import Controller, make_baseline
from hopper_envs.baselines.energy_pumping import EnergyPumpingController, EnergyPumpingGains
from hopper_envs.baselines.flip import FlipController, FlipGains
from hopper_envs.baselines.hzd.controller import HZDController, HZDGains
from hopper_envs.baselines.raibert import RaibertController, RaibertGains
from hopper_envs.baselines.residual import BaselineResidual
from hopper_envs.baselines.tail3d import Tail3DController, Tail3DGains

__all__ = ["BaselineResidual", "Controller", "EnergyPumpingController", "EnergyPumpingGains",
           "FlipController", "FlipGains", "HZDController", "HZDGains", "RaibertController",
           "RaibertGains", "Tail3DController", "Tail3DGains", "make_baseline"]
