"""hopper_envs: Gymnasium MuJoCo environments for dynamic, tail-assisted legged robots.

Importing the package registers every environment under the ``hopper_envs/`` namespace::

    import gymnasium as gym
    import hopper_envs  # noqa: F401
    env = gym.make("hopper_envs/VerticalHop-v0")
"""

from gymnasium.envs.registration import register, registry

from hopper_envs._legacy import install_fallback
from hopper_envs.tasks import TASKS, TaskSpec, task

__version__ = "0.2.0"

#: every environment id of the suite, in registration order
ENV_IDS = tuple(TASKS)


def register_envs() -> None:
    """Register the suite's environments from their ``TaskSpec`` rows (idempotent); also
    Gymnasium's plugin hook."""
    for spec in TASKS.values():
        if spec.env_id not in registry:
            register(id=spec.env_id, entry_point=spec.entry_point,
                     vector_entry_point=spec.vector_entry_point,
                     max_episode_steps=spec.max_episode_steps)


register_envs()
install_fallback()  # files of 0.1 name train.*, baselines.*: hopper_envs/_legacy.py

__all__ = ["ENV_IDS", "TASKS", "TaskSpec", "register_envs", "task"]
