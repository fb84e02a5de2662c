"""Named physics accessors, one class per robot."""

from hopper_envs.physics.rabbit import RabbitPhysics
from hopper_envs.physics.tailed_hopper import TailedHopperPhysics

__all__ = ["RabbitPhysics", "TailedHopperPhysics"]
