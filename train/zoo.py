"""The hyperparameter tables ``train/hyperparams/<algo>.yml``, read for ``python -m train``
and for rl-baselines3-zoo.

A table maps each env id to its block (zoo's format: zoo's keys and the algorithm's
constructor arguments), and its ``residual:`` table maps each env id to ``scale`` (the
residual scale) plus any keys that replace the block's for the residual variant. Zoo reads
the yml itself for from-scratch training; for the residual variant it reads
``train/hyperparams/<algo>_residual.py``, whose ``hyperparams`` come from
``zoo_hyperparams``. No torch or stable-baselines3 imports here (zoo ``exec``s those files).
"""

from __future__ import annotations

from pathlib import Path

import yaml

HYPERPARAMS = Path(__file__).resolve().parent / "hyperparams"
#: top-level keys of a table that are not env ids
_NOT_ENV_IDS = ("default", "residual")
#: the wrapper that zoo's ``env_wrapper`` names for the residual variant
RESIDUAL_WRAPPER = "baselines.residual.BaselineResidual"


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
    (innermost) wrapper; wrappers that a block already names go on top of it.
    """
    table = read_table(algo)
    hyperparams = {}
    for env_id in env_ids(table):
        block, scale = residual_block(table, env_id)
        others = block.get("env_wrapper") or []
        block["env_wrapper"] = [{RESIDUAL_WRAPPER: {"scale": scale}},
                                *(others if isinstance(others, list) else [others])]
        hyperparams[env_id] = block
    return hyperparams
