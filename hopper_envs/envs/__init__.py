"""Environment classes."""

from hopper_envs.envs.tailed_hopper import ForwardHopEnv, VerticalHopEnv

__all__ = ["ForwardHopEnv", "VerticalHopEnv"]
