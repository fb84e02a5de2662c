"""``python -m eval curves``: the learning curves of training runs side by side.

Plots each run's ``learning_curve.json`` (its evaluations during training, on the same
validation episodes for every run of an env) with ``eval.plots.learning_curves``: return
and one task metric against env steps, the baseline dashed. For example, two recipes'
seeds against each other::

    python -m eval curves --metric speed_error_mps --out media/curves.png \\
        runs/FH_res_ar10__{0,1,2} runs/FH_res_ar10_n16__{0,1,2}
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from hopper_envs.eval.plots import learning_curves


def build_parser() -> argparse.ArgumentParser:
    """The parser of ``python -m eval curves``."""
    p = argparse.ArgumentParser(prog="python -m eval curves",
                                description=__doc__.split("\n")[0])
    p.add_argument("runs", nargs="+", type=Path, help="run folders (their learning_curve.json)")
    p.add_argument("--metric", required=True, help="a task metric of the runs' env")
    p.add_argument("--out", required=True, type=Path, help="the PNG to write")
    return p


def main(argv=None) -> int:
    p = build_parser()
    args = p.parse_args(argv)
    curves = {}
    for run in args.runs:
        path = run / "learning_curve.json"
        if not path.is_file():
            p.error(f"{run}: no learning_curve.json in it")
        metrics = json.loads(path.read_text())["metrics"]
        if metrics and args.metric not in metrics[0]:
            p.error(f"--metric {args.metric!r}: {run} logs {sorted(metrics[0])}")
        curves[run.name] = path
    print(f"wrote {learning_curves(curves, args.metric, args.out)}")
    return 0
