"""The suite's environment classes, one task per module (registered in
``hopper_envs/tasks.py``)."""

from hopper_envs.envs.biped_walk import BipedWalkHZDEnv, BipedWalkHZDPerturbedEnv
from hopper_envs.envs.forward_hop import ForwardHopEnv
from hopper_envs.envs.front_flip import FrontFlipEnv
from hopper_envs.envs.tail_reorient import TailReorient3DEnv
from hopper_envs.envs.vertical_hop import VerticalHopEnv

__all__ = ["BipedWalkHZDEnv", "BipedWalkHZDPerturbedEnv", "ForwardHopEnv", "FrontFlipEnv",
           "TailReorient3DEnv", "VerticalHopEnv"]
