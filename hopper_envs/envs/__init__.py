"""Environment classes."""

from hopper_envs.envs.tailed_hopper import VerticalHopEnv

__all__ = ["VerticalHopEnv"]
