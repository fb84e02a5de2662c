"""The actor's mean of an SB3 policy: its output, its parameters, and zeroing it.

Behaviour cloning (``hopper_envs.train.imitate``), the corrector's labels
(``hopper_envs.train.corrector``) and the residual's zero start and critic warm-up
(``hopper_envs.train.callbacks``) all act on that one part of the policy.
"""

from __future__ import annotations

import torch


def actor_mean(policy, observations: torch.Tensor) -> torch.Tensor:
    """The mean action of an SB3 ``ActorCriticPolicy`` for normalised ``observations``."""
    features = policy.extract_features(observations, policy.pi_features_extractor)
    return policy.action_net(policy.mlp_extractor.forward_actor(features))


def actor_parameters(policy) -> list[torch.nn.Parameter]:
    """The parameters of the actor's mean (its features extractor, network and output)."""
    return [*policy.pi_features_extractor.parameters(),
            *policy.mlp_extractor.policy_net.parameters(), *policy.action_net.parameters()]


def zero_residual_output(model) -> None:
    """Zero the layer of the policy's mean action (PPO's ``action_net``, SAC's actor
    ``mu``): the deterministic residual is then exactly 0, the untrained policy acts as
    the baseline does, and exploration noise is what the first updates see."""
    layer = model.policy.action_net if hasattr(model.policy, "action_net") \
        else model.policy.actor.mu
    with torch.no_grad():
        layer.weight.zero_()
        layer.bias.zero_()
