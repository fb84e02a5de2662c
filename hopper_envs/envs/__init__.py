"""The suite's environment classes (registered in ``hopper_envs/__init__.py``)."""

from hopper_envs.envs.biped import BipedWalkHZDEnv, BipedWalkHZDPerturbedEnv
from hopper_envs.envs.tail_reorient import TailReorient3DEnv
from hopper_envs.envs.tailed_hopper import ForwardHopEnv, FrontFlipEnv, VerticalHopEnv

__all__ = ["BipedWalkHZDEnv", "BipedWalkHZDPerturbedEnv", "ForwardHopEnv", "FrontFlipEnv",
           "TailReorient3DEnv", "VerticalHopEnv"]
