"""The shipped residual policies that the benchmark's policy and PPO figures time."""

from __future__ import annotations

import json


def shipped_residual_runs(env_id: str, algo: str | None = None) -> list:
    """The run folders of the env's shipped residuals (of ``algo``, when given), one per
    shipped policy: its first training seed's."""
    from hopper_envs.train.policies import run_folders, shipped_runs

    runs = []
    for run in (r for f in shipped_runs(env_id) for r in run_folders(f)[:1]):
        meta = json.loads((run / "run.json").read_text())
        if meta["residual"] and algo in (None, meta.get("algo")):
            runs.append(run)
    return runs


def shipped_residual_config(env_id: str) -> dict | None:
    """The ``config.yml`` of the env's shipped PPO residual (its first training seed), or
    None where none is shipped."""
    import yaml

    runs = shipped_residual_runs(env_id, "ppo")
    return yaml.safe_load((runs[0] / "config.yml").read_text()) if runs else None
