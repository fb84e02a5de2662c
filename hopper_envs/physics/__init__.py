"""Named physics accessors, one class per robot."""

from hopper_envs.physics.rabbit import RabbitPhysics
from hopper_envs.physics.tail3d import Tail3DPhysics
from hopper_envs.physics.tailed_hopper import TailedHopperPhysics

__all__ = ["RabbitPhysics", "Tail3DPhysics", "TailedHopperPhysics"]
