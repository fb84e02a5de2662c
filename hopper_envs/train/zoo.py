"""The hyperparameter tables ``train/hyperparams/<algo>.yml``, read for ``python -m train``
and for rl-baselines3-zoo.

A table maps each env id to its block (zoo's format: zoo's keys and the algorithm's
constructor arguments), and its ``residual:`` table maps each env id to ``scale`` (the
residual scale) plus any keys that replace the block's for the residual variant. Zoo reads
the yml itself for from-scratch training; for the residual variant it reads
``train/hyperparams/<algo>_residual.py``, whose ``hyperparams`` come from
``zoo_hyperparams``. No torch or stable-baselines3 imports here (zoo ``exec``s those files).

A residual entry may also hold the training recipe's own keys, which ``python -m train``
reads from its config and zoo does not know; ``zoo_hyperparams`` gives them to zoo in its
own terms (``TRAINING_KEYS``): ``action_repeat`` as one more ``env_wrapper``
(``hopper_envs.wrappers.ActionRepeat``, outside the residual wrapper, as ``python -m train``
wraps it), and ``residual_zero_init`` and ``residual_warmup_steps`` as zoo ``callback``s.
"""

from __future__ import annotations

from pathlib import Path

import yaml

HYPERPARAMS = Path(__file__).resolve().parent / "hyperparams"
#: top-level keys of a table that are not env ids
_NOT_ENV_IDS = ("default", "residual")
#: the wrapper that zoo's ``env_wrapper`` names for the residual variant
RESIDUAL_WRAPPER = "hopper_envs.baselines.residual.BaselineResidual"
#: the wrapper that zoo's ``env_wrapper`` names for a recipe's ``action_repeat``
ACTION_REPEAT_WRAPPER = "hopper_envs.wrappers.ActionRepeat"
#: zoo callbacks for the recipe keys of ``python -m train``'s ``--residual-zero-init`` and
#: ``--residual-warmup``
ZERO_INIT_CALLBACK = "hopper_envs.train.callbacks.ZeroResidualInit"
WARMUP_CALLBACK = "hopper_envs.train.callbacks.CriticWarmup"
#: keys of a residual entry that zoo gets as wrappers and callbacks (``zoo_hyperparams``)
TRAINING_KEYS = ("action_repeat", "residual_zero_init", "residual_warmup_steps")


def read_table(algo: str) -> dict:
    """The whole table of ``<algo>.yml`` (YAML anchors resolved)."""
    path = HYPERPARAMS / f"{algo}.yml"
    if not path.is_file():
        raise ValueError(f"algo={algo!r}: no {path}")
    return yaml.safe_load(path.read_text())


def env_ids(table: dict) -> list[str]:
    """The env ids that ``table`` has a block for."""
    return [key for key in table if key not in _NOT_ENV_IDS]


def residual_block(table: dict, env_id: str) -> tuple[dict, float]:
    """The env's block with its residual overrides applied, and the residual scale."""
    entry = dict((table.get("residual") or {}).get(env_id) or {})
    if "scale" not in entry:
        raise ValueError(f"env_id={env_id!r}: no residual scale (residual: {env_id}: "
                         "{scale: ...}) in the table")
    scale = entry.pop("scale")
    return {**table[env_id], **entry}, scale


def zoo_hyperparams(algo: str) -> dict[str, dict]:
    """Zoo's ``hyperparams`` for the residual variant: env id -> block.

    Each block is the env's block with its residual overrides, wrapped by
    ``BaselineResidual`` at the env's residual scale. ``BaselineResidual`` is the first
    (innermost) wrapper, then ``ActionRepeat`` for an ``action_repeat`` above 1; wrappers
    that a block already names go on top of them. ``residual_zero_init`` and
    ``residual_warmup_steps`` become zoo callbacks (``ZeroResidualInit``, ``CriticWarmup``
    at the residual scale), after any that the block names.
    """
    table = read_table(algo)
    hyperparams = {}
    for env_id in env_ids(table):
        block, scale = residual_block(table, env_id)
        wrappers = [{RESIDUAL_WRAPPER: {"scale": scale}}]
        repeat = int(block.pop("action_repeat", 1))
        if repeat > 1:
            wrappers.append({ACTION_REPEAT_WRAPPER: {"repeat": repeat}})
        callbacks = []
        if block.pop("residual_zero_init", False):
            callbacks.append(ZERO_INIT_CALLBACK)
        warmup = int(block.pop("residual_warmup_steps", 0))
        if warmup:
            callbacks.append({WARMUP_CALLBACK: {"steps": warmup, "scale": scale}})
        block["env_wrapper"] = wrappers + _as_list(block.get("env_wrapper"))
        if callbacks:
            block["callback"] = _as_list(block.get("callback")) + callbacks
        hyperparams[env_id] = block
    return hyperparams


def _as_list(entry) -> list:
    return [] if entry is None else entry if isinstance(entry, list) else [entry]
