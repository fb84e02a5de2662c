"""The envs a run trains and is evaluated in: ``EnvRecipe``, the one description of them
(env id, env kwargs, residual and its scale, action repeat) that a run's ``run.json``
records and that training, evaluation, RLlib's env runners and the benchmark all build
from; ``make_env`` and ``make_vector_env`` build them.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import gymnasium as gym

import hopper_envs  # noqa: F401  (registers the environments)
from hopper_envs.baselines.residual import BaselineResidual, make_residual_vector
from hopper_envs.wrappers import ActionRepeat

#: the vector envs a run can train on (``--vec``): the suite's native one
#: (``gym.make_vec`` on ``mujoco.batch``), or SB3's of single envs
VEC_KINDS = ("native", "dummy", "subproc")


@dataclass(frozen=True)
class EnvRecipe:
    """What a run's env is: ``env_id`` made with ``env_kwargs``, with the residual on the
    env's analytic baseline at ``residual_scale`` when ``residual``, each action held for
    ``action_repeat`` env steps. ``run.json`` holds it under ``"env_recipe"``
    (``as_json``); files written before it are read from their loose keys
    (``from_meta``)."""

    env_id: str
    env_kwargs: dict = field(default_factory=dict)
    residual: bool = False
    residual_scale: float = 0.0
    action_repeat: int = 1

    @classmethod
    def from_config(cls, env_id: str, config: dict, residual: bool) -> "EnvRecipe":
        """The recipe of a run of ``env_id`` whose ``config.yml`` is ``config``."""
        return cls(env_id, dict(config.get("env_kwargs") or {}), bool(residual),
                   float(config["residual_scale"]) if residual else 0.0,
                   int(config.get("action_repeat", 1)))

    @classmethod
    def from_meta(cls, meta: dict) -> "EnvRecipe":
        """The recipe of a run from its ``run.json`` (``meta``)."""
        if "env_recipe" in meta:
            return cls(**meta["env_recipe"])
        return cls(meta["env_id"], dict(meta.get("env_kwargs") or {}), bool(meta["residual"]),
                   float(meta.get("residual_scale", 0.0)), int(meta.get("action_repeat", 1)))

    def as_json(self) -> dict:
        return asdict(self)

    def make_env(self, **make_kwargs) -> gym.Env:
        """``make_env`` of this recipe."""
        return make_env(self.env_id, self.env_kwargs, self.residual, self.residual_scale,
                        self.action_repeat, **make_kwargs)

    def make_vector_env(self, num_envs: int, **make_kwargs):
        """``make_vector_env`` of this recipe (no action repeat: evaluation holds the
        actions itself)."""
        return make_vector_env(self.env_id, num_envs, self.env_kwargs, self.residual,
                               self.residual_scale, **make_kwargs)


def make_vector_env(env_id: str, num_envs: int, env_kwargs: dict | None = None,
                    residual: bool = False, residual_scale: float = 0.0, looped=None,
                    **make_kwargs):
    """``gym.make_vec`` the env as ``make_env`` makes it, ``num_envs`` times in one batch
    (the residual's is looped, with a baseline per sub-env); ``make_kwargs`` such as
    ``max_episode_steps`` go to ``gym.make_vec``."""
    kwargs = {**(env_kwargs or {}), **make_kwargs}
    if residual:
        return make_residual_vector(env_id, num_envs, residual_scale, **kwargs)
    return gym.make_vec(env_id, num_envs=num_envs, looped=looped, **kwargs)


def make_env(env_id: str, env_kwargs: dict | None = None, residual: bool = False,
             residual_scale: float = 0.0, action_repeat: int = 1, **make_kwargs) -> gym.Env:
    """``gym.make`` the env, wrapped in the residual on its baseline when ``residual``, and
    in ``ActionRepeat`` for ``action_repeat > 1`` (the env a run trains on; evaluation
    holds the actions itself, ``HeldActions``)."""
    env = gym.make(env_id, **(env_kwargs or {}), **make_kwargs)
    env = BaselineResidual(env, residual_scale) if residual else env
    return ActionRepeat(env, action_repeat) if action_repeat > 1 else env
