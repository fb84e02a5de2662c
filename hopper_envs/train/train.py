"""The names of ``train.train`` before 0.2, kept for the files that hold them.

rl-baselines3-zoo writes a run's callbacks into its ``config.yml`` by name, and runs of
0.1 named ``train.train.ZeroResidualInit`` and ``train.train.CriticWarmup``
(``hopper_envs._legacy`` maps ``train`` to ``hopper_envs.train``). The code lives in
``hopper_envs.train.cli`` (the command line) and ``hopper_envs.train.callbacks``.
"""

from hopper_envs.train.callbacks import CriticWarmup, ZeroResidualInit
from hopper_envs.train.cli import main

__all__ = ["CriticWarmup", "ZeroResidualInit", "main"]
