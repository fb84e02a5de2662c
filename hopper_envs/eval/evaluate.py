"""``python -m eval``: baselines and learned policies on the same seeded episodes.

    python -m eval                                   # every env: baseline vs shipped
    python -m eval --env hopper_envs/VerticalHop-v0 --policy baseline --episodes 20 \\
        --seed 10000 --json out.json --plots plots/ --video run.mp4 --rerun run.rrd
    python -m eval --policy baseline --episodes 1 --gif docs/media/   # the docs' animations
    python -m eval --episodes 100                    # docs/results.md (every training seed)
    python -m eval bench                             # steps/s benchmark

Episode i uses seed ``seed + i`` and the command at fraction i/(N-1) of the env's
command range, so every policy sees the same starting states and commands.

A default run (no ``--env``, no ``--policy``) writes ``results/``: the table as
``summary.md``, one JSON per (env, policy) and the plots; in a source checkout, a default
run of ``--episodes 100`` (``RESULTS_EPISODES``) also rewrites the results table of
``docs/results.md`` (between ``TABLE_BEGIN`` and ``TABLE_END``).

A policy shipped with several training seeds is one row: its median seed, the middle one
by ``hopper_envs.protocol.rank_key``, with the spread over the seeds. Every seed plays the
episodes, except in the quick default run (no ``--env``, ``--policy`` or ``--episodes``,
no ``--all-seeds``): there each such policy plays only the seed that is the median on
those very episodes, as ``MEDIAN_SEEDS`` records from the last ``--all-seeds`` run of
them, so its row's figures are those of the full run, to the last digit, and the spread
over seeds is left to ``--all-seeds``. A policy whose seeds the record does not name plays
every seed.

``--json FILE`` writes a list with one record per (env, policy) evaluated; ``--video``,
``--rerun`` and ``--gif`` record the first episode of each (env, policy), one file each.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path


import hopper_envs
from hopper_envs.eval import learning
from hopper_envs.protocol import SPLITS, check_seeds, first_seed, rank_key
from hopper_envs.rollout import (BATCH_EPISODES, command_grid, run_episode, run_seeded,
                                 summarize)
from hopper_envs.tasks import TASKS
from hopper_envs.eval.results import (MEDIAN_SEEDS, RESULTS_EPISODES, RESULTS_PAGE, RESULTS_RECORD,
                                      episode_counts, format_table,
                                      median_seeds, rounded, write_json, write_median_seeds,
                                      write_results_table)
from hopper_envs.train import policies as policy_lib

DEFAULT_SEED = first_seed("test")  # hopper_envs/protocol.py: the reported figures' seeds
RESULTS = Path("results")


def evaluate(env_id: str, policy, episodes: int, seed: int, video: Path | None = None,
             rerun: Path | None = None, progress: bool = True, gif: Path | None = None,
             median_seed: str | None = None):
    """Run ``episodes`` seeded episodes of ``policy``; return (episodes, summary, env).

    ``video`` (MP4), ``rerun`` (.rrd) and ``gif`` are files that record the first episode.
    Without them, where ``hopper_envs.rollout.batched(env_id, policy)``, the episodes run
    in batches of ``BATCH_EPISODES`` (``hopper_envs.rollout.run_seeded``, with batched
    policy inference): the same episodes as one by one, to the last bit. For a policy
    shipped with several training seeds, ``median_seed`` (a ``seed_<k>`` name known to be
    the median on these episodes) plays that seed alone (see ``evaluate_seeds``).
    """
    from hopper_envs.eval import record

    if isinstance(policy, policy_lib.SeedGroup):
        return evaluate_seeds(env_id, policy, episodes, seed, video, rerun, progress, gif,
                              median_seed)
    env = policy.make_env(render_mode="rgb_array" if video else None)
    grid = command_grid(env, episodes)
    if not (video or rerun or gif):
        def bar(iterable, batches):
            desc = f"{env_id} {policy.name}" + (f" (batches of {BATCH_EPISODES})"
                                                 if batches else "")
            return _progress(iterable, desc, progress and (len(iterable) > 1 or not batches))

        results = run_seeded(policy, env_id, [seed + i for i in range(episodes)], grid, env,
                             bar)
        return results, summarize(results, env_id), env
    results = []
    for i in _progress(range(episodes), f"{env_id} {policy.name}", progress):
        hooks = []
        if i == 0 and video:
            hooks.append(record.VideoRecorder(video))
        if i == 0 and rerun:
            hooks.append(record.RerunRecorder(rerun, env_id))
        if i == 0 and gif:
            hooks.append(record.GifRecorder(gif))

        def on_step(e, o, info, hooks=hooks):
            for hook in hooks:
                hook(e, o, info)

        results.append(run_episode(env, policy, env_id, seed + i, grid[i],
                                   on_step if hooks else None))
        for hook in hooks:
            hook.close(fps=env.unwrapped.metadata["render_fps"] / getattr(hook, "every", 1))
    return results, summarize(results, env_id), env


def evaluate_seeds(env_id: str, group, episodes: int, seed: int, video=None, rerun=None,
                   progress: bool = True, gif=None, median_seed: str | None = None):
    """``evaluate`` for a policy trained with several seeds (``train.policies.SeedGroup``):
    every seed's model plays the same episodes; the result is the median seed's (the
    middle one by ``hopper_envs.protocol.rank_key``: success rate, falls, headline metric),
    whose summary also holds ``training_seeds`` and, per seed, its success rate, falls and
    headline metric (``seeds``: the spread over training seeds). Recordings are of the
    median seed.

    With ``median_seed`` (the ``seed_<k>`` folder name that is the median on these
    episodes, from ``MEDIAN_SEEDS``) only that seed plays: its episodes and summary are the
    ones the full evaluation picks, and the summary has no ``seeds``."""
    spec = TASKS[env_id]
    key = spec.headline[0]
    if median_seed is not None:
        member = next(m for m in group.members if m.loaded.run_dir.name == median_seed)
        results, summary, env = evaluate(env_id, member, episodes, seed, video, rerun,
                                         progress, gif)
        return results, {**summary, "median_seed": median_seed,
                         "training_seeds": len(group.members)}, env
    scored = []
    for member in group.members:
        results, summary, env = evaluate(env_id, member, episodes, seed, progress=progress)
        env.close()
        scored.append((member.loaded.run_dir.name, member, results, summary))
    scored.sort(key=lambda item: rank_key(item[3], spec.headline))
    name, member, results, summary = scored[len(scored) // 2]
    if video or rerun or gif:
        results, summary, env = evaluate(env_id, member, episodes, seed, video, rerun,
                                         progress, gif)
    else:
        env = member.make_env()
    summary = {**summary, "median_seed": name, "training_seeds": len(scored),
               "seeds": {n: {"success_rate": s["success_rate"], "falls": s["falls"],
                             key: s.get(key, math.nan)}
                         for n, _, _, s in sorted(scored, key=lambda t: t[0])}}
    return results, summary, env


def _progress(iterable, desc: str, enabled: bool):
    if not (enabled and sys.stderr.isatty()):
        return iterable
    try:
        from tqdm import tqdm
    except ImportError:
        return iterable
    return tqdm(iterable, desc=desc, unit="ep", leave=False, file=sys.stderr)


def _record(env_id: str, name: str, episodes, summary) -> dict:
    """The JSON record of one (env, policy): its per-episode records and summary."""
    return {"env_id": env_id, "policy": name, "episodes": [e.record() for e in episodes],
            "summary": summary}


def recording_path(path: Path | None, env_id: str, policy_name: str, several_envs: bool,
                   several_policies: bool) -> Path | None:
    """Where the recording of (env, policy) goes: ``path`` itself when the run evaluates one
    (env, policy); else ``path``'s stem suffixed with the env and/or policy name."""
    if path is None or not (several_envs or several_policies):
        return path
    parts = [path.stem] + ([TASKS[env_id].name] if several_envs else []) \
        + ([policy_name] if several_policies else [])
    return path.with_name("_".join(parts) + path.suffix)


def build_parser() -> argparse.ArgumentParser:
    """The parser of ``python -m eval``."""
    p = argparse.ArgumentParser(prog="python -m eval", description=__doc__.split("\n")[0])
    p.add_argument("--env", action="append", default=None,
                   help="env id (repeatable; default: every registered env)")
    p.add_argument("--policy", action="append", default=None,
                   help="baseline|zero|random|shipped|RUN_OR_ZIP (repeatable; "
                        "default: baseline and shipped, where the env has shipped runs)")
    p.add_argument("--episodes", type=int, default=None,
                   help="episodes per policy (default: the task's, 20)")
    p.add_argument("--split", choices=list(SPLITS), default="test",
                   help="the seeds to evaluate on (hopper_envs/protocol.py): test (from "
                        "10000, the reported figures) or validation (5000-9999, model "
                        "selection); train (below 5000) is training's")
    p.add_argument("--seed", type=int, default=None,
                   help="first episode seed (default: the split's first, 10000 for test)")
    p.add_argument("--json", type=Path, default=None,
                   help="JSON file: a list with one record per (env, policy)")
    p.add_argument("--plots", type=Path, default=None, help="folder for PNG plots")
    p.add_argument("--video", type=Path, default=None,
                   help="MP4 of the first episode (suffixed _<Env>_<policy> when several)")
    p.add_argument("--rerun", type=Path, default=None,
                   help=".rrd of the first episode (suffixed as --video)")
    p.add_argument("--gif", type=Path, default=None,
                   help="folder for a small animated GIF of each env's first episode")
    p.add_argument("--out", type=Path, default=RESULTS,
                   help="folder for the default run's table, JSON and plots")
    p.add_argument("--all-seeds", action="store_true",
                   help="play every training seed of a policy shipped with several, for the "
                        "spread over seeds (the quick default run plays the median seed "
                        "alone; any run with --env, --policy or --episodes plays them all)")
    p.add_argument("--no-progress", dest="progress", action="store_false")
    return p


def main(argv=None) -> int:
    p = build_parser()
    args = p.parse_args(argv)
    if args.episodes is not None and args.episodes < 1:
        p.error(f"--episodes must be >= 1, got {args.episodes}")
    env_ids = args.env or list(hopper_envs.ENV_IDS)
    for env_id in env_ids:
        if env_id not in TASKS:
            p.error(f"--env {env_id!r}: unknown; known: {sorted(TASKS)}")
    if args.seed is None:
        args.seed = first_seed(args.split)
    try:
        check_seeds(args.split, args.seed, max(args.episodes or TASKS[e].eval_episodes
                                               for e in env_ids), "--seed")
    except ValueError as error:
        p.error(str(error))
    default_run = args.env is None and args.policy is None
    names = args.policy or ["baseline", "shipped"]

    try:
        # by default each env is evaluated with the policies it has: its baseline (if it
        # has one) and its shipped runs (if any)
        plan = {env_id: _unique_names([
            pol for name in names if args.policy is not None or _has(env_id, name)
            for pol in policy_lib.resolve(env_id, name)]) for env_id in env_ids}
    except ValueError as exc:
        p.error(str(exc))

    counts = {env_id: args.episodes or TASKS[env_id].eval_episodes for env_id in env_ids}
    # the quick default run: each policy of several training seeds plays its median seed
    quick = default_run and args.episodes is None and not args.all_seeds
    medians = {env_id: median_seeds(env_id, counts[env_id], args.split, args.seed)
               if quick else {} for env_id in env_ids}
    total = sum(len(policies) for policies in plan.values())
    overall = _overall_progress(total, args.progress)
    done = 0
    rows, records = [], []
    for env_id, policies in plan.items():
        results, env = {}, None
        for policy in policies:
            t0 = time.time()
            done += 1
            overall.set_description(f"{TASKS[env_id].name} {policy.name}")
            several = (len(env_ids) > 1, len(policies) > 1)
            # --gif is a folder: <Env>.gif there, suffixed by the policy as the others are
            gif = None if args.gif is None else args.gif / f"{TASKS[env_id].name}.gif"
            episodes, summary, env = evaluate(
                env_id, policy, counts[env_id], args.seed,
                recording_path(args.video, env_id, policy.name, *several),
                recording_path(args.rerun, env_id, policy.name, *several), args.progress,
                recording_path(gif, env_id, policy.name, False, several[1]),
                medians[env_id].get(policy.name) if isinstance(policy, policy_lib.SeedGroup)
                else None)
            results[policy.name] = episodes
            rows.append((env_id, policy.name, summary))
            records.append(_record(env_id, policy.name, episodes, summary))
            overall.update()
            overall.write(f"[{done}/{total}] {env_id} {policy.name}: "
                          f"{json.dumps(rounded(summary))} ({time.time() - t0:.0f} s)")
            if args.json:  # rewritten after each policy: a long run keeps what it has done
                write_json(args.json, records)
            if default_run:
                write_json(args.out / TASKS[env_id].name / f"{policy.name}.json",
                            records[-1])
        _print_headline(env_id, rows)
        plot_dir = args.plots or (args.out / TASKS[env_id].name if default_run else None)
        if plot_dir is not None and TASKS[env_id].plots:
            written = TASKS[env_id].plot(results, plot_dir, env)
            curves = {pol.name: pol.learning_curve for pol in policies
                      if isinstance(pol, policy_lib.LearnedPolicy)
                      and pol.learning_curve.is_file()}
            for pol in policies:
                if isinstance(pol, policy_lib.SeedGroup):
                    curves.update(pol.learning_curves)
            curve = learning.plot_curves(
                learning.summaries([path.parent for path in curves.values()]),
                plot_dir / "learning_curves.png") if curves else None
            for path in written + ([curve] if curve else []):
                print(f"wrote {path}", file=sys.stderr)
        if env is not None:
            env.close()
    overall.close()

    table = format_table(rows)
    print(table)
    if default_run:
        args.out.mkdir(parents=True, exist_ok=True)
        episodes = max(counts.values())
        header = (f"Evaluation: {episode_counts(counts)} per policy, seeds {args.seed}.."
                  f"{args.seed + episodes - 1}, commands spread over each env's range.\n"
                  "Produced by `python -m eval`.\n\n")
        (args.out / "summary.md").write_text(header + table + "\n")
        print(f"wrote {args.out / 'summary.md'}", file=sys.stderr)
        checkout = args.out == RESULTS and RESULTS_PAGE.is_file()
        if checkout and args.episodes == RESULTS_EPISODES \
                and args.seed == first_seed("test") and write_results_table(RESULTS_PAGE, table):
            print(f"wrote the results table of {RESULTS_PAGE}", file=sys.stderr)
            write_json(RESULTS_RECORD, [{"env_id": e, "policy": name, "summary": rounded(s)}
                                         for e, name, s in rows])
            print(f"wrote {RESULTS_RECORD}", file=sys.stderr)
        if checkout and args.all_seeds and args.episodes is None:
            write_median_seeds(MEDIAN_SEEDS, rows, counts, args.split, args.seed)
            print(f"wrote {MEDIAN_SEEDS}", file=sys.stderr)
    return 0


class _Overall:
    """The default run's overall progress: a bar over (env, policy) on a terminal; else
    one line per (env, policy) done, ``[k/N] ...``."""

    def __init__(self, total: int, bar: bool):
        self.bar = None
        if bar:
            try:
                from tqdm import tqdm
            except ImportError:
                pass
            else:
                self.bar = tqdm(total=total, unit="policy", file=sys.stderr,
                                bar_format="{l_bar}{bar}| {n_fmt}/{total_fmt} "
                                           "[{elapsed}<{remaining}]")

    def set_description(self, text: str) -> None:
        if self.bar is not None:
            self.bar.set_description(text)

    def update(self) -> None:
        if self.bar is not None:
            self.bar.update()

    def write(self, line: str) -> None:
        if self.bar is not None:
            self.bar.write(line, file=sys.stderr)
        else:
            print(line, file=sys.stderr)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _overall_progress(total: int, enabled: bool) -> _Overall:
    return _Overall(total, enabled and sys.stderr.isatty())


def _print_headline(env_id: str, rows: list[tuple[str, str, dict]]) -> None:
    """Name the best policy of ``env_id`` on its headline figure (stderr)."""
    key, direction = TASKS[env_id].headline
    scored = [(s[key], name) for e, name, s in rows if e == env_id and key in s]
    if len(scored) > 1:
        best = scored[0]
        for candidate in scored[1:]:
            if TASKS[env_id].better(candidate[0], best[0]):
                best = candidate
        print(f"{env_id}: best {key} ({direction} is better): {best[1]} {best[0]:.4g}",
              file=sys.stderr)


def _has(env_id: str, name: str) -> bool:
    """Whether the default policy ``name`` (``baseline`` or ``shipped``) exists for the env."""
    if name == "baseline":
        return TASKS[env_id].baseline is not None
    return bool(policy_lib.shipped_runs(env_id))


def _unique_names(policies: list) -> list:
    """Give policies of one env distinct names (``name``, ``name_2``, ...): they name the
    table rows and the recording files."""
    seen: dict[str, int] = {}
    for policy in policies:
        count = seen[policy.name] = seen.get(policy.name, 0) + 1
        if count > 1:
            policy.name = f"{policy.name}_{count}"
    return policies


