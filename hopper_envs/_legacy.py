"""The import names that saved files of older releases hold.

Before 0.2 the controllers, training and evaluation were the top-level packages
``baselines``, ``train`` and ``eval``; they now live under ``hopper_envs`` only, so that an
installed copy never collides with a user's own ``train.py`` or ``baselines/`` folder.
Files written before then name the old modules: an SB3 ``model.zip`` pickles
``train.features.ObservationSubset``, and rl-zoo's ``config.yml`` names
``baselines.residual.BaselineResidual``.

:func:`legacy_module_names` maps those names onto the new modules while such a file loads
(the old name then points at the very same module object, so classes compare equal), and
hides, for that time only, any module of the user's that holds one of the old names.
:func:`alias_package` makes the mapping permanent; the checkout's top-level entry-point
folders call it, so ``python -m train`` and old import lines keep working from a checkout.
:func:`install_fallback` (run when ``hopper_envs`` is imported) adds the mapping as the
last resort of the import system: an old name then imports the new module only where no
module of that name exists, so a user's own ``train.py`` or ``baselines/`` always wins,
while an rl-zoo ``config.yml`` of 0.1 (``env_wrapper: baselines.residual...``) still
loads beside an installed wheel.
"""

from __future__ import annotations

import contextlib
import importlib
import importlib.abc
import importlib.machinery
import sys
from collections.abc import Iterator

OLD_PACKAGES = ("baselines", "train", "eval")


def new_name(name: str) -> str | None:
    """``hopper_envs.<name>`` for a module name under an old top-level package, else None."""
    top = name.partition(".")[0]
    return f"hopper_envs.{name}" if top in OLD_PACKAGES else None


class _AliasFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Imports ``train.X`` as the module ``hopper_envs.train.X`` itself (one module, two
    names). ``__main__`` modules are left to the path finder, so ``python -m train`` runs
    ``hopper_envs/train/__main__.py`` through the aliased package's ``__path__``."""

    def find_spec(self, fullname, path=None, target=None):
        target_name = new_name(fullname)
        if target_name is None or fullname.endswith(".__main__"):
            return None
        return importlib.machinery.ModuleSpec(fullname, self)

    def create_module(self, spec):
        return importlib.import_module(new_name(spec.name))

    def exec_module(self, module):
        pass  # the module ran when it was imported under its own name


_FINDER = _AliasFinder()
_FALLBACK = _AliasFinder()


def alias_package(name: str) -> None:
    """Make the old top-level package ``name`` and its modules aliases of ``hopper_envs.name``
    for the rest of the process (the checkout's entry-point folders call it)."""
    if _FINDER not in sys.meta_path:
        sys.meta_path.insert(0, _FINDER)
    sys.modules[name] = importlib.import_module(new_name(name))


def install_fallback() -> None:
    """Let the old names import the new modules where nothing else provides them (the end
    of ``sys.meta_path``, after every path finder; idempotent)."""
    if _FALLBACK not in sys.meta_path:
        sys.meta_path.append(_FALLBACK)


@contextlib.contextmanager
def legacy_module_names() -> Iterator[None]:
    """While the block runs, the old names import the new modules; afterwards
    ``sys.modules`` and the import path are as they were (a user's own ``train`` module
    included)."""
    before = set(sys.modules)
    stashed = {name: module for name, module in sys.modules.items()
               if new_name(name) is not None and module is not sys.modules.get(new_name(name))}
    for name in stashed:
        del sys.modules[name]
    added = _FINDER not in sys.meta_path
    if added:
        sys.meta_path.insert(0, _FINDER)
    try:
        yield
    finally:
        if added:
            sys.meta_path.remove(_FINDER)
        for name in [n for n in sys.modules if new_name(n) is not None and n not in before]:
            del sys.modules[name]  # the aliases made here (the new modules stay loaded)
        sys.modules.update(stashed)
