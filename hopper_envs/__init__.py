"""hopper_envs: Gymnasium MuJoCo environments for dynamic, tail-assisted legged robots.

Importing the package registers every environment under the ``hopper_envs/`` namespace::

    import gymnasium as gym
    import hopper_envs  # noqa: F401
    env = gym.make("hopper_envs/VerticalHop-v0")
"""

from gymnasium.envs.registration import register, registry

__version__ = "0.1.0"

#: env id -> (entry point, max_episode_steps); one line per environment
_ENVS = {
    "hopper_envs/VerticalHop-v0": ("hopper_envs.envs.tailed_hopper:VerticalHopEnv", 5000),
    "hopper_envs/ForwardHop-v0": ("hopper_envs.envs.tailed_hopper:ForwardHopEnv", 5000),
    "hopper_envs/FrontFlip-v0": ("hopper_envs.envs.tailed_hopper:FrontFlipEnv", 2500),
    "hopper_envs/TailReorient3D-v0": ("hopper_envs.envs.tail_reorient:TailReorient3DEnv", 50),
    "hopper_envs/BipedWalkHZD-v0": ("hopper_envs.envs.biped:BipedWalkHZDEnv", 5000),
    "hopper_envs/BipedWalkHZDPerturbed-v0": (
        "hopper_envs.envs.biped:BipedWalkHZDPerturbedEnv", 5000),
}

#: every environment id of the suite, in registration order
ENV_IDS = tuple(_ENVS)


def register_envs() -> None:
    """Register the suite's environments (idempotent); also Gymnasium's plugin hook."""
    for env_id, (entry_point, max_episode_steps) in _ENVS.items():
        if env_id not in registry:
            register(id=env_id, entry_point=entry_point, max_episode_steps=max_episode_steps)


register_envs()
