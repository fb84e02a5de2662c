"""hopper_envs: Gymnasium MuJoCo environments for dynamic, tail-assisted legged robots.

Importing the package registers every environment under the ``hopper_envs/`` namespace::

    import gymnasium as gym
    import hopper_envs  # noqa: F401
    env = gym.make("hopper_envs/VerticalHop-v0")
"""

from gymnasium.envs.registration import register, registry

__version__ = "0.1.0"

#: every environment id of the suite, in registration order
ENV_IDS = ("hopper_envs/VerticalHop-v0",)


def register_envs() -> None:
    """Register the suite's environments (idempotent); also Gymnasium's plugin hook."""
    if "hopper_envs/VerticalHop-v0" not in registry:
        register(
            id="hopper_envs/VerticalHop-v0",
            entry_point="hopper_envs.envs.tailed_hopper:VerticalHopEnv",
            max_episode_steps=5000,  # 10 s at 500 Hz
        )


register_envs()
