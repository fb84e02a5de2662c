"""Checkout entry point: the code lives in :mod:`hopper_envs.baselines`.

This folder is not installed (the wheel holds ``hopper_envs`` alone). In a source checkout
it keeps the old ``import baselines...`` lines working: the name
``baselines`` and its modules are aliases of ``hopper_envs.baselines`` (one module under two
names, see ``hopper_envs/_legacy.py``). Installed, import ``hopper_envs.baselines``.
"""

from hopper_envs._legacy import alias_package

alias_package(__name__)
