"""The results of ``python -m eval``: the table, the results page and record it writes in
a source checkout, and the record of each shipped policy's median seed.

``format_table`` gives the Markdown table (each figure a mean with its 95 % bootstrap
interval); a 100-episode default run writes it into ``docs/results.md`` between
``TABLE_BEGIN`` and ``TABLE_END`` (``write_results_table``) and its summaries into
``docs/data/results.json`` (``RESULTS_RECORD``, which the learning benchmark page reads);
``median_seeds`` reads ``MEDIAN_SEEDS``, which an ``--all-seeds`` run writes, so that the
quick default run plays each policy's median seed alone.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from hopper_envs.tasks import TASKS
from hopper_envs.train import policies as policy_lib

#: the results page's table is of this many test episodes per policy: a default run with
#: ``--episodes 100`` (and the default seed) rewrites it; a faster default run (20) writes
#: ``results/`` only
RESULTS_EPISODES = 100
#: the results page of a source checkout (docs/results.md), whose table that run rewrites
RESULTS_PAGE = Path(__file__).resolve().parents[2] / "docs" / "results.md"
#: the same run's summaries, beside it (``[{env_id, policy, summary}]``), which the learning
#: benchmark page reads (``hopper_envs.eval.benchmark``)
RESULTS_RECORD = RESULTS_PAGE.parent / "data" / "results.json"
#: the median seed of each policy shipped with several training seeds, on the default run's
#: episodes (written by ``python -m eval --all-seeds`` in a source checkout; read by the
#: quick default run, which then plays that seed alone)
MEDIAN_SEEDS = Path(__file__).resolve().parent / "policies" / "median_seeds.json"
#: the lines around that table
TABLE_BEGIN = "<!-- results table: written by `python -m eval`, do not edit -->"
TABLE_END = "<!-- end of results table -->"


def format_table(rows: list[tuple[str, str, dict]]) -> str:
    """Markdown table: env, policy, return, success, and the env's headline metrics, each a
    mean over the episodes with its 95 % bootstrap interval, ``mean [low, high]``."""
    lines = ["| env | policy | return | success rate | metrics |", "|---|---|---|---|---|"]
    for env_id, name, s in rows:
        metrics = ", ".join(
            f"{k} {with_interval(s[k], s.get(k + '_ci95'))}" if k != "falls" else f"falls {s[k]:.0f}"
            for k in TASKS[env_id].table_metrics)
        if "median_seed" in s:
            metrics += "; " + seed_spread(env_id, s)
        lines.append(f"| {TASKS[env_id].name} | {name} | "
                     f"{with_interval(s['return_mean'], s.get('return_ci95'), 1)} | "
                     f"{with_interval(s['success_rate'], s.get('success_rate_ci95'), 2)} | {metrics} |")
    return "\n".join(lines)


def seed_spread(env_id: str, summary: dict) -> str:
    """``median of 3 training seeds (seed_1); over seeds: success 0.90-1.00, ...``, or,
    where only the median seed played, ``median of 3 training seeds (seed_1; the spread:
    --all-seeds)``"""
    key = TASKS[env_id].headline[0]
    if "seeds" not in summary:
        return (f"median of {summary['training_seeds']} training seeds "
                f"({summary['median_seed']}; the spread: --all-seeds)")
    seeds = summary["seeds"].values()

    def span(k, digits):
        values = [v[k] for v in seeds]
        return f"{min(values):.{digits}f}-{max(values):.{digits}f}"

    return (f"median of {summary['training_seeds']} training seeds ({summary['median_seed']}); "
            f"over seeds: success {span('success_rate', 2)}, falls {span('falls', 0)}, "
            f"{key} {span(key, 4)}")


def with_interval(mean: float, ci: tuple[float, float] | None, digits: int = 4) -> str:
    if ci is None or any(math.isnan(c) for c in ci):
        return f"{mean:.{digits}f}"
    return f"{mean:.{digits}f} [{ci[0]:.{digits}f}, {ci[1]:.{digits}f}]"


def episode_counts(counts: dict[str, int]) -> str:
    """``20 episodes``, or each env's count where they differ."""
    if len(set(counts.values())) == 1:
        return f"{next(iter(counts.values()))} episodes"
    return ", ".join(f"{TASKS[e].name} {n}" for e, n in counts.items()) + " episodes"


def write_results_table(page: Path, table: str) -> bool:
    """Replace the table between ``TABLE_BEGIN`` and ``TABLE_END`` in ``page`` (the results
    page, ``RESULTS_PAGE``) by ``table``; False (and nothing written) when the file has no
    such lines."""
    text = page.read_text()
    begin, end = text.find(TABLE_BEGIN), text.find(TABLE_END)
    if begin < 0 or end < begin:
        return False
    head = text[:begin + len(TABLE_BEGIN)]
    new = f"{head}\n{table}\n{text[end:]}"
    if new != text:
        write_text(page, new)
    return True


def median_seeds(env_id: str, episodes: int, split: str, seed: int,
                 path: Path | None = None) -> dict[str, str]:
    """Policy name -> the ``seed_<k>`` that is its median seed on ``episodes`` episodes of
    ``split`` from ``seed``, as ``path`` (default ``MEDIAN_SEEDS``) records it: only for
    policies whose recorded training seeds are the ones shipped now (a reshipped policy
    plays every seed until the record is rewritten)."""
    path = MEDIAN_SEEDS if path is None else path
    if not path.is_file():
        return {}
    record = json.loads(path.read_text())
    if (record.get("split"), record.get("seed")) != (split, seed):
        return {}
    shipped = {run.name: [f.name for f in policy_lib.seed_folders(run)]
               for run in policy_lib.shipped_runs(env_id)}
    return {name: entry["median_seed"]
            for name, entry in record.get("policies", {}).get(env_id, {}).items()
            if entry.get("episodes") == episodes and entry.get("seeds") == shipped.get(name)
            and entry["median_seed"] in entry["seeds"]}


def write_median_seeds(path: Path, rows: list[tuple[str, str, dict]], counts: dict[str, int],
                       split: str, seed: int) -> None:
    """Record the median seed of every row of several training seeds (``median_seeds``
    reads it back)."""
    policies: dict[str, dict] = {}
    for env_id, name, summary in rows:
        if "seeds" in summary:
            policies.setdefault(env_id, {})[name] = {
                "episodes": counts[env_id], "median_seed": summary["median_seed"],
                "seeds": sorted(summary["seeds"], key=lambda n: int(n.split("_")[-1]))}
    write_json(path, {"about": "the median training seed of each shipped policy on the "
                                "episodes of a default `python -m eval` (written by "
                                "`python -m eval --all-seeds`)",
                       "split": split, "seed": seed, "policies": policies})


def rounded(summary: dict) -> dict:
    def r(v):
        return round(v, 5) if isinstance(v, float) else \
            [r(x) for x in v] if isinstance(v, (list, tuple)) else v
    return {k: r(v) for k, v in summary.items()}


def write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file: a reader never sees half."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    tmp.replace(path)


def write_json(path: Path, data) -> None:
    write_text(path, json.dumps(data, indent=2, default=float) + "\n")
