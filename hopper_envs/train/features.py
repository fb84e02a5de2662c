"""``ObservationSubset``: a features extractor that leaves entries out of the observation.

A task's observation can hold entries its optimal policy does not depend on. TailReorient3D's
free flight, for one, is the same at every world attitude of the body: its observation's
body rotation matrix (9 entries, ``body_rotation``) tells the policy nothing the attitude
error does not, and a network fitted on a thousand flights can still learn to use it. The
recipe key ``drop_observations`` of ``python -m train`` (a list of the env's observation
fields, ``ObservationLayout.indices``) builds the policy with this extractor; the env, its
observation and its normalisation stay as they are.
"""

from __future__ import annotations

import gymnasium as gym
import torch
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor


class ObservationSubset(BaseFeaturesExtractor):
    """The flat observation without the entries ``drop`` (indices into it).

    Args:
        observation_space: a 1-D ``Box``.
        drop: the indices to leave out: distinct, in range, and not all of them.
    """

    def __init__(self, observation_space: gym.spaces.Box, drop=()):
        if len(observation_space.shape) != 1:
            raise ValueError(f"observation_space={observation_space}: not 1-D")
        size = int(observation_space.shape[0])
        drop = [int(i) for i in drop]
        dropped = set(drop)
        if len(dropped) != len(drop) or not dropped <= set(range(size)):
            raise ValueError(f"drop={drop}: indices must be distinct and in [0, {size})")
        keep = [i for i in range(size) if i not in dropped]
        if not keep:
            raise ValueError(f"drop={drop}: leaves nothing of the {size} entries")
        super().__init__(observation_space, features_dim=len(keep))
        self.drop = tuple(drop)
        # not in the state dict: the indices are the constructor's (policy_kwargs)
        self.register_buffer("keep", torch.as_tensor(keep, dtype=torch.long),
                             persistent=False)

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        return observations.index_select(1, self.keep)
