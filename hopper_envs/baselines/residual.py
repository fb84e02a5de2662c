"""``BaselineResidual``: residual learning on the env's own analytic baseline."""

from __future__ import annotations

import gymnasium as gym

from hopper_envs.baselines.base import make_baseline
from hopper_envs.baselines.batch import baseline_on_arrays, batch_baselines
from hopper_envs.wrappers import ResidualVectorWrapper, ResidualWrapper


class BaselineResidual(ResidualWrapper):
    """``ResidualWrapper`` on the baseline of the env's id (``make_baseline``).

    ``BaselineResidual(env, scale)`` is ``ResidualWrapper(env, make_baseline(env.spec.id,
    env.unwrapped), scale)``: a wrapper that needs nothing but keyword arguments, as
    rl-baselines3-zoo's ``env_wrapper`` builds it::

        env_wrapper:
          - baselines.residual.BaselineResidual: {scale: 0.3}

    Args:
        env: an environment of this suite made by ``gym.make`` (its spec id picks the
            baseline), possibly wrapped already (zoo's ``Monitor``).
        scale: residual scale, >= 0, in units of the normalised action.
    """

    def __init__(self, env: gym.Env, scale: float):
        env_id = getattr(env.spec, "id", None)
        if not env_id:
            raise ValueError(f"env={env!r} has no spec id to choose its baseline by; "
                             "make it with gym.make")
        try:
            controller = make_baseline(env_id, env.unwrapped)
        except ValueError as error:
            raise ValueError(f"env={env!r}: {error}") from None
        super().__init__(env, controller, scale)


def make_residual_vector(env_id: str, num_envs: int, scale: float,
                         **kwargs) -> ResidualVectorWrapper:
    """``gym.make_vec(env_id, num_envs)`` with the residual on the env's baseline:
    ``num_envs`` ``BaselineResidual`` envs, bit for bit, in one ``mujoco.batch``.

    A baseline that acts on batches (``baselines.batch.acts_on_batches``) runs once per step
    on the vector env's arrays (``BatchController``); the others run one controller per
    sub-env on a looped vector env."""
    venv = gym.make_vec(env_id, num_envs=num_envs, looped=not baseline_on_arrays(env_id),
                        **kwargs)
    controllers = batch_baselines(env_id, venv)
    return ResidualVectorWrapper(venv, controllers, scale)
