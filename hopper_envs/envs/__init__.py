"""Environment classes."""

from hopper_envs.envs.biped import BipedWalkHZDEnv, BipedWalkHZDPerturbedEnv
from hopper_envs.envs.tailed_hopper import ForwardHopEnv, VerticalHopEnv

__all__ = ["BipedWalkHZDEnv", "BipedWalkHZDPerturbedEnv", "ForwardHopEnv", "VerticalHopEnv"]
