"""``python -m eval select``: model selection on the validation seeds, and shipping.

    python -m eval select --env hopper_envs/ForwardHop-v0 runs/RUN_SEED0 runs/RUN_SEED1 \\
        runs/RUN_SEED2 --episodes 50 --ship ppo_residual

Each run's candidate models (``final``, ``best``, an ``--imitate`` run's ``clone`` and its
complete checkpoints; ``--models``
narrows them) play the same ``--episodes`` validation episodes (seeds 5000 up, commands
spread over the range; ``hopper_envs/protocol.py``), and within each run the first by
``protocol.rank_key`` is that training seed's model: the highest success rate, then the
fewest falls, then the best headline metric. No test seed is looked at. The table of every
candidate is printed and, with ``--json``, written; ``--plot`` draws each run's scores
against the training step, with the baseline's on the same episodes. ``--ship NAME`` ships
every run's selected model as one training seed of ``eval/policies/<Env>/NAME/``
(``train.ship.ship_seeds``), with the selection in its ``shipped.json``; ``python -m eval``
then reports the median seed and the spread.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from hopper_envs.protocol import check_seeds, first_seed, rank_key
from hopper_envs.tasks import TASKS
from hopper_envs.train import runs
from hopper_envs.train.policies import BaselinePolicy, LearnedPolicy

MIN_EPISODES = 50  # the protocol's floor for a selection that ships


def candidates(run_dir: Path) -> list[tuple[str, Path]]:
    """``(model name, path)`` of every model of ``run_dir`` that a policy loads from."""
    out = []
    if (run_dir / "final").is_dir():
        out.append(("final", run_dir / "final"))
    if (run_dir / "best").is_dir():
        out.append(("best", run_dir / "best"))
    if (run_dir / "clone").is_dir():  # an --imitate run's clone, before PPO
        out.append(("clone", run_dir / "clone"))
    final = run_dir / "final" / "model.zip"
    out += [(c.name, c) for c in runs.complete_checkpoints(run_dir)  # less final's copy
            if not (final.is_file() and runs.same_model(c / "model.zip", final))]
    if not out and (run_dir / "model.zip").is_file():  # a shipped run folder
        out.append(("shipped", run_dir))
    return out


def candidate_step(run_dir: Path, name: str) -> int | None:
    """The training step of candidate ``name`` of ``run_dir``: a checkpoint's own;
    ``final``'s where the newest checkpoint is the final model (as ``python -m train``
    writes it); ``best``'s, the first evaluation of the highest mean return in
    ``evaluations.npz`` (the one the EvalCallback saved), unless the run was resumed (a
    resumed callback starts its best afresh); else ``None`` (``clone``, a shipped
    folder's model)."""
    if name.startswith("step_"):
        return int(name.removeprefix("step_"))
    if name == "best":
        meta = json.loads((run_dir / "run.json").read_text())
        evaluations = run_dir / "evaluations.npz"
        if len(meta.get("training_time", [])) > 1 or not evaluations.is_file():
            return None
        with np.load(evaluations) as data:
            means = data["results"].mean(axis=1)
            return int(data["timesteps"][int(np.argmax(means))]) if len(means) else None
    newest = runs.newest_checkpoint(run_dir)
    if name == "final" and newest is not None and runs.same_model(
            newest / "model.zip", run_dir / "final" / "model.zip"):
        return runs.checkpoint_step(newest)
    return None


def select(env_id: str, run_dirs: list[Path], episodes: int, progress: bool = True,
           models: list[str] | None = None) -> dict:
    """Evaluate every candidate of every run (those named in ``models``, when given: e.g.
    ``final``, ``best``, ``checkpoints`` for all of them) on the validation episodes; the
    record of the selection: per run its candidates' summaries, ranked, and the chosen one."""
    from hopper_envs.eval.evaluate import evaluate

    seed = first_seed("validation")
    check_seeds("validation", seed, episodes, "--episodes")
    spec = TASKS[env_id]
    record = {"env_id": env_id, "split": "validation", "seeds": [seed, seed + episodes - 1],
              "episodes": episodes,
              "rank": f"success rate, then falls, then {spec.headline[0]} "
                      f"({spec.headline[1]} is better)",
              "runs": []}
    for run_dir in run_dirs:
        meta = json.loads((Path(run_dir) / "run.json").read_text())
        scored = []
        for name, path in candidates(Path(run_dir)):
            if models is not None and name not in models and not (
                    "checkpoints" in models and name.startswith("step_")):
                continue
            policy = LearnedPolicy(env_id, path)
            t = time.time()
            _, summary, env = evaluate(env_id, policy, episodes, seed, progress=progress)
            env.close()
            scored.append({"model": name, "step": candidate_step(Path(run_dir), name),
                           "summary": summary})
            print(f"{Path(run_dir).name} {name}: success {summary['success_rate']:.2f}, "
                  f"falls {summary['falls']:.0f}, {spec.headline[0]} "
                  f"{summary.get(spec.headline[0], float('nan')):.4g} "
                  f"({time.time() - t:.0f} s)", file=sys.stderr)
        if not scored:
            raise ValueError(f"{run_dir}: none of its models is one of {models}")
        scored.sort(key=lambda c: rank_key(c["summary"], spec.headline))
        record["runs"].append({"run": str(run_dir), "training_seed": meta["seed"],
                               "selected": scored[0]["model"], "candidates": scored})
    return record


def format_selection(record: dict) -> str:
    env_id = record["env_id"]
    key = TASKS[env_id].headline[0]
    lines = [f"| run | training seed | model | success rate | falls | {key} | selected |",
             "|---|---|---|---|---|---|---|"]
    for run in record["runs"]:
        for c in run["candidates"]:
            s = c["summary"]
            lines.append(f"| {Path(run['run']).name} | {run['training_seed']} | {c['model']} | "
                         f"{s['success_rate']:.2f} | {s['falls']:.0f} | "
                         f"{s.get(key, float('nan')):.4g} | "
                         f"{'yes' if c['model'] == run['selected'] else ''} |")
    return "\n".join(lines)


def build_parser() -> argparse.ArgumentParser:
    """The parser of ``python -m eval select``."""
    p = argparse.ArgumentParser(prog="python -m eval select",
                                description=__doc__.split("\n")[0])
    p.add_argument("runs", nargs="+", type=Path, help="run folders, one per training seed")
    p.add_argument("--env", required=True)
    p.add_argument("--episodes", type=int, default=MIN_EPISODES,
                   help=f"validation episodes per candidate (>= {MIN_EPISODES} to --ship)")
    p.add_argument("--models", default=None,
                   help="comma-separated candidates: final, best, clone, checkpoints (all of "
                        "them), step_N, shipped; default: every model of each run")
    p.add_argument("--json", type=Path, default=None)
    p.add_argument("--ship", default=None, metavar="NAME",
                   help="ship each run's selected model as eval/policies/<Env>/NAME/")
    p.add_argument("--plot", type=Path, default=None, metavar="PNG",
                   help="plot each run's validation success and falls against the training "
                        "step, with the baseline on the same episodes")
    p.add_argument("--no-progress", dest="progress", action="store_false")
    return p


def main(argv=None) -> int:
    p = build_parser()
    args = p.parse_args(argv)
    if args.env not in TASKS:
        p.error(f"--env {args.env!r}: unknown; known: {sorted(TASKS)}")
    for run_dir in args.runs:
        if not (run_dir / "run.json").is_file():
            p.error(f"{run_dir}: not a run folder (no run.json)")
        if not candidates(run_dir):
            p.error(f"{run_dir}: no model to select from")
    if args.ship and args.episodes < MIN_EPISODES:
        p.error(f"--ship needs --episodes >= {MIN_EPISODES}, got {args.episodes}")
    try:
        record = select(args.env, args.runs, args.episodes, args.progress,
                        args.models.split(",") if args.models else None)
    except ValueError as error:
        p.error(str(error))
    print(format_selection(record))
    if args.plot:
        from hopper_envs.eval.evaluate import evaluate
        from hopper_envs.eval.plots import selection_curves

        _, record["baseline"], env = evaluate(args.env, BaselinePolicy(args.env),
                                              args.episodes, record["seeds"][0],
                                              progress=args.progress)
        env.close()
        print(f"wrote {selection_curves(record, args.plot, record['baseline'])}")
    if args.json:
        args.json.write_text(json.dumps(record, indent=2, default=float) + "\n")
    if args.ship:
        from hopper_envs.train.ship import ship_seeds

        print(f"shipped to {ship_seeds(record, args.ship)}")
    return 0
