"""``python -m eval``: baselines and learned policies on the same seeded episodes.

    python -m eval                                   # every env: baseline vs shipped
    python -m eval --env hopper_envs/VerticalHop-v0 --policy baseline --episodes 20 \\
        --seed 10000 --json out.json --plots plots/ --video run.mp4 --rerun run.rrd
    python -m eval bench                             # steps/s benchmark

Episode i uses seed ``seed + i`` and the command at fraction i/(N-1) of the env's
command range, so every policy sees the same starting states and commands.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path


import hopper_envs
from eval import policies as policy_lib
from eval.metrics import METRICS
from eval.plots import PLOTS, learning_curves
from eval.rollout import command_grid, run_episode, summarize

DEFAULT_EPISODES = 20
DEFAULT_SEED = 10_000  # training uses seeds < 10000 (runs: 0.., EvalCallback: 5000)
RESULTS = Path("results")


def evaluate(env_id: str, policy, episodes: int, seed: int, video: Path | None = None,
             rerun: Path | None = None, progress: bool = True):
    """Run ``episodes`` seeded episodes of ``policy``; return (episodes, summary, env)."""
    from eval.record import RerunRecorder, VideoRecorder

    env = policy.make_env(render_mode="rgb_array" if video else None)
    grid = command_grid(env, episodes)
    results = []
    for i in _progress(range(episodes), f"{env_id} {policy.name}", progress):
        hooks = []
        if i == 0 and video:
            hooks.append(VideoRecorder(video))
        if i == 0 and rerun:
            hooks.append(RerunRecorder(rerun, env_id))

        def on_step(e, o, info, hooks=hooks):
            for hook in hooks:
                hook(e, o, info)

        results.append(run_episode(env, policy, env_id, seed + i, grid[i],
                                   on_step if hooks else None))
        for hook in hooks:
            hook.close(fps=env.unwrapped.metadata["render_fps"] / getattr(hook, "every", 1))
    return results, summarize(results, env_id), env


def _progress(iterable, desc: str, enabled: bool):
    if not (enabled and sys.stderr.isatty()):
        return iterable
    try:
        from tqdm import tqdm
    except ImportError:
        return iterable
    return tqdm(iterable, desc=desc, unit="ep", leave=False, file=sys.stderr)


def format_table(rows: list[tuple[str, str, dict]]) -> str:
    """Markdown table: env, policy, return, success, and the env's headline metrics."""
    lines = ["| env | policy | return | success rate | metrics |", "|---|---|---|---|---|"]
    for env_id, name, s in rows:
        metrics = ", ".join(
            f"{k} {_pm(s[k], s.get(k + '_std'))}" if k != "falls" else f"falls {s[k]:.0f}"
            for k in METRICS[env_id][2])
        lines.append(f"| {env_id.split('/')[-1]} | {name} | "
                     f"{_pm(s['return_mean'], s['return_std'], 1)} | "
                     f"{s['success_rate']:.2f} | {metrics} |")
    return "\n".join(lines)


def _pm(mean: float, std: float | None, digits: int = 4) -> str:
    if std is None or math.isnan(std):
        return f"{mean:.{digits}f}"
    return f"{mean:.{digits}f} ± {std:.{digits}f}"


def _write_json(path: Path, env_id: str, name: str, episodes, summary) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({
        "env_id": env_id, "policy": name, "episodes": [e.record() for e in episodes],
        "summary": summary}, indent=2, default=float) + "\n")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m eval", description=__doc__.split("\n")[0])
    p.add_argument("--env", action="append", default=None,
                   help="env id (repeatable; default: every registered env)")
    p.add_argument("--policy", action="append", default=None,
                   help="baseline|zero|random|shipped|RUN_OR_ZIP (repeatable; "
                        "default: baseline and shipped, where the env has shipped runs)")
    p.add_argument("--episodes", type=int, default=DEFAULT_EPISODES)
    p.add_argument("--seed", type=int, default=DEFAULT_SEED)
    p.add_argument("--json", type=Path, default=None, help="JSON file (one env and policy)")
    p.add_argument("--plots", type=Path, default=None, help="folder for PNG plots")
    p.add_argument("--video", type=Path, default=None, help="MP4 of the first episode")
    p.add_argument("--rerun", type=Path, default=None, help=".rrd of the first episode")
    p.add_argument("--out", type=Path, default=RESULTS,
                   help="folder for the default run's table, JSON and plots")
    p.add_argument("--no-progress", dest="progress", action="store_false")
    args = p.parse_args(argv)
    if args.episodes < 1:
        p.error(f"--episodes must be >= 1, got {args.episodes}")
    env_ids = args.env or list(hopper_envs.ENV_IDS)
    for env_id in env_ids:
        if env_id not in METRICS:
            p.error(f"--env {env_id!r}: unknown; known: {sorted(METRICS)}")
    default_run = args.env is None and args.policy is None
    specs = args.policy or ["baseline", "shipped"]

    rows = []
    for env_id in env_ids:
        try:
            # by default an env without shipped policies is evaluated with its baseline
            policies = [pol for spec in specs
                        if not (args.policy is None and spec == "shipped"
                                and not policy_lib.shipped_runs(env_id))
                        for pol in policy_lib.resolve(env_id, spec)]
        except ValueError as exc:
            p.error(str(exc))
        if (args.json or args.video or args.rerun) and len(policies) * len(env_ids) > 1:
            p.error("--json, --video and --rerun take one env and one policy")
        results, env = {}, None
        for policy in policies:
            t0 = time.time()
            episodes, summary, env = evaluate(env_id, policy, args.episodes, args.seed,
                                              args.video, args.rerun, args.progress)
            results[policy.name] = episodes
            rows.append((env_id, policy.name, summary))
            print(f"{env_id} {policy.name}: {json.dumps(_round(summary))} "
                  f"({time.time() - t0:.0f} s)", file=sys.stderr)
            if args.json:
                _write_json(args.json, env_id, policy.name, episodes, summary)
            if default_run:
                _write_json(args.out / env_id.split("/")[-1] / f"{policy.name}.json",
                            env_id, policy.name, episodes, summary)
        plot_dir = args.plots or (args.out / env_id.split("/")[-1] if default_run else None)
        if plot_dir is not None and env_id in PLOTS:
            written = PLOTS[env_id](results, plot_dir, env)
            curves = {pol.name: pol.path / "learning_curve.json" for pol in policies
                      if isinstance(pol, policy_lib.LearnedPolicy)
                      and (pol.path / "learning_curve.json").is_file()}
            curve = learning_curves(curves, METRICS[env_id][2][0],
                                    plot_dir / "learning_curves.png")
            for path in written + ([curve] if curve else []):
                print(f"wrote {path}", file=sys.stderr)
        if env is not None:
            env.close()

    table = format_table(rows)
    print(table)
    if default_run:
        args.out.mkdir(parents=True, exist_ok=True)
        header = (f"Evaluation: {args.episodes} episodes per policy, seeds {args.seed}.."
                  f"{args.seed + args.episodes - 1}, commands spread over each env's range.\n"
                  "Produced by `python -m eval`.\n\n")
        (args.out / "summary.md").write_text(header + table + "\n")
        print(f"wrote {args.out / 'summary.md'}", file=sys.stderr)
    return 0


def _round(summary: dict) -> dict:
    return {k: (round(v, 5) if isinstance(v, float) else v) for k, v in summary.items()}
