"""Checkout entry point: the code lives in :mod:`hopper_envs.eval`.

This folder is not installed (the wheel holds ``hopper_envs`` alone). In a source checkout
it keeps ``python -m eval ...`` and the old ``import eval...`` lines working: the name
``eval`` and its modules are aliases of ``hopper_envs.eval`` (one module under two
names, see ``hopper_envs/_legacy.py``). Installed, use ``hopper-envs eval ...`` or
``python -m hopper_envs.eval ...``.
"""

from hopper_envs._legacy import alias_package

alias_package(__name__)
