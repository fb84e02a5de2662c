"""``python -m eval curves RUN_GLOB... --plot FILE [--json FILE]``: learning curves.

Reads run folders of either engine (their ``learning_curve.json``: the validation
evaluations during training, so no test seed is touched), groups the training seeds of
each recipe (``hopper_envs.eval.learning.variant_of``), and draws per task the success
rate and the headline metric against env steps and against wall-clock seconds: the
seeds' median, the band of their lowest to highest, and the baseline on the same
episodes. ``--json`` writes the same figures. For example, a shipped policy's three
seeds against two new recipes::

    python -m eval curves 'hopper_envs/eval/policies/ForwardHop-v0/ppo_residual/seed_*' \\
        'runs/FH_a__*' 'runs/FH_b__*' --plot media/curves.png --json curves.json
"""

from __future__ import annotations

import argparse
import glob
import json
from pathlib import Path

from hopper_envs.eval.learning import plot_curves, reach_target, steps_to_reach, summaries


def build_parser() -> argparse.ArgumentParser:
    """The parser of ``python -m eval curves``."""
    p = argparse.ArgumentParser(prog="python -m eval curves",
                                description=__doc__.split("\n")[0])
    p.add_argument("runs", nargs="+",
                   help="run folders or glob patterns of them (quoted, so that the glob is "
                        "this command's)")
    p.add_argument("--plot", "--out", dest="plot", type=Path, default=None,
                   help="the PNG to write")
    p.add_argument("--json", type=Path, default=None,
                   help="the figures as JSON: per recipe, its seeds' median and spread")
    p.add_argument("--metric", default=None,
                   help="the task metric drawn beside the success rate (default: the "
                        "task's headline figure, or the falls where that is the success "
                        "rate)")
    return p


def run_folders(patterns: list[str]) -> list[Path]:
    """The run folders of ``patterns``, in order, each once: a folder as given, or a glob's
    matches that hold a ``learning_curve.json`` (a shipped clone seed has none);
    ``ValueError`` names a pattern that matches none."""
    found: list[Path] = []
    for pattern in patterns:
        if Path(pattern).is_dir():
            matches = [Path(pattern)]
        else:
            matches = [Path(m) for m in sorted(glob.glob(pattern))
                       if (Path(m) / "learning_curve.json").is_file()]
        if not matches:
            raise ValueError(f"{pattern}: no run folder matches")
        found += [m for m in matches if m not in found]
    return found


def main(argv=None) -> int:
    p = build_parser()
    args = p.parse_args(argv)
    if args.plot is None and args.json is None:
        p.error("nothing to write: give --plot FILE, --json FILE or both")
    try:
        recipes = summaries(run_folders(args.runs), args.metric)
    except (ValueError, FileNotFoundError) as error:
        p.error(str(error))
    for s in recipes:
        if "headline" not in s and args.metric:
            p.error(f"--metric {args.metric!r}: not logged by every run of {s['variant']}")
    for s in recipes:
        target, reached = reach_target(s), steps_to_reach(s)
        print(f"{s['env_id']} {s['variant']}: {len(s['runs'])} seeds, "
              f"{s['env_steps'][-1] if s['env_steps'] else 0:,} env steps evaluated"
              + ("" if target is None else f"; {target} " + (
                  f"at {reached:,} env steps" if reached is not None else "not reached")))
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(recipes, indent=1) + "\n")
        print(f"wrote {args.json}")
    if args.plot is not None:
        print(f"wrote {plot_curves(recipes, args.plot)}")
    return 0
