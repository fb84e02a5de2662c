"""Checkout entry point: the code lives in :mod:`hopper_envs.train`.

This folder is not installed (the wheel holds ``hopper_envs`` alone). In a source checkout
it keeps ``python -m train ...`` and the old ``import train...`` lines working: the name
``train`` and its modules are aliases of ``hopper_envs.train`` (one module under two
names, see ``hopper_envs/_legacy.py``). Installed, use ``hopper-envs train ...`` or
``python -m hopper_envs.train ...``.
"""

from hopper_envs._legacy import alias_package

alias_package(__name__)
