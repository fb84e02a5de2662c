"""Environment classes."""

from hopper_envs.envs.tail_reorient import TailReorient3DEnv
from hopper_envs.envs.tailed_hopper import ForwardHopEnv, VerticalHopEnv

__all__ = ["ForwardHopEnv", "TailReorient3DEnv", "VerticalHopEnv"]
