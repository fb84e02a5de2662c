"""Learning curves of training runs: what each run's evaluations during training scored,
against env steps and wall-clock seconds, grouped into recipes with the spread over their
training seeds.

A run folder of either engine (SB3 or RLlib) holds ``learning_curve.json``: at each
evaluation, the mean return and task metrics of the validation episodes
(``hopper_envs.train.scoring``: seeds from 5000, never a test seed), and the analytic
baseline's on the same episodes. ``run.json`` gives the env, the action repeat (a run
with repeat K logs agent steps, K env steps each) and ``training_time``, the wall-clock
seconds of each training segment, from which each evaluation's time is read.

``load_curve`` reads one run, ``group_curves`` puts the seeds of one recipe together,
``summarize`` gives a group's median and spread, and ``plot_curves`` draws them:
``python -m eval curves`` (``hopper_envs.eval.curves``) is the command.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hopper_envs.tasks import task

#: a training seed's suffix of a run folder name (``FH_res__2``), or a shipped seed folder
_SEED_SUFFIX = re.compile(r"__\d+$")


@dataclass(frozen=True)
class RunCurve:
    """One run's learning curve, in env steps."""

    run: Path  #: the run folder
    env_id: str
    variant: str  #: the recipe's name: runs of one variant are seeds of one recipe
    env_steps: np.ndarray  #: (k,) env steps of each evaluation
    wall_s: np.ndarray | None  #: (k,) training seconds at each evaluation, where recorded
    metrics: dict[str, np.ndarray]  #: (k,) each task metric every evaluation logged
    baseline: dict | None  #: the baseline's scores on the same episodes


def variant_of(run: Path) -> str:
    """A run's recipe name: a shipped ``<policy>/seed_<k>`` folder's policy, or the folder
    name less a ``__<seed>`` suffix (``FH_res__1`` and ``FH_res__2`` are one recipe)."""
    if re.fullmatch(r"seed_\d+", run.name):
        return run.parent.name
    return _SEED_SUFFIX.sub("", run.name)


def headline_key(env_id: str) -> str:
    """The learning-curve metric drawn beside the success rate: the task's headline
    figure, or the falls where the headline is the success rate itself."""
    key = task(env_id).headline[0]
    return "falls" if key == "success_rate" else key


def _better(env_id: str) -> str:
    """``"lower"`` or ``"higher"``: the better direction of ``headline_key``."""
    return "lower" if headline_key(env_id) == "falls" else task(env_id).headline[1]


def wall_clock(agent_steps: np.ndarray, segments: list[dict]) -> np.ndarray | None:
    """Training seconds at each of ``agent_steps``, from ``run.json``'s ``training_time``
    segments (``steps: [start, end]``, ``wall_s``), linear within a segment; None where
    a step lies outside every segment (a run from before the segments were recorded)."""
    if not segments:
        return None
    out = np.full(len(agent_steps), np.nan)
    before = 0.0
    for segment in segments:
        start, end = segment["steps"]
        seconds = float(segment["wall_s"])
        inside = (agent_steps >= start) & (agent_steps <= end)
        span = max(end - start, 1)
        out[inside] = before + seconds * (agent_steps[inside] - start) / span
        before += seconds
    return None if np.isnan(out).any() else out


def load_curve(run: Path) -> RunCurve:
    """The learning curve of the run folder ``run``. ``FileNotFoundError`` names a folder
    without ``learning_curve.json``."""
    run = Path(run)
    path = run / "learning_curve.json"
    if not path.is_file():
        raise FileNotFoundError(f"{run}: no learning_curve.json in it")
    data = json.loads(path.read_text())
    meta_path = run / "run.json"
    meta = json.loads(meta_path.read_text()) if meta_path.is_file() else {}
    env_id = meta.get("env_id", data["env_id"])
    agent_steps = np.asarray(data["timesteps"], dtype=np.int64)
    repeat = int(meta.get("action_repeat", 1))
    logged = data["metrics"]
    keys = set.intersection(*(set(m) for m in logged)) if logged else set()
    metrics = {k: np.array([m[k] for m in logged], dtype=float) for k in sorted(keys)}
    return RunCurve(run, env_id, variant_of(run), agent_steps * repeat,
                    wall_clock(agent_steps, meta.get("training_time") or []), metrics,
                    data.get("baseline"))


def group_curves(curves: list[RunCurve]) -> dict[tuple[str, str], list[RunCurve]]:
    """The curves by ``(env_id, variant)``, in the order first seen."""
    groups: dict[tuple[str, str], list[RunCurve]] = {}
    for curve in curves:
        groups.setdefault((curve.env_id, curve.variant), []).append(curve)
    return groups


def _spread(rows: list[np.ndarray]) -> dict[str, list[float]]:
    stacked = np.vstack(rows)
    return {"median": np.median(stacked, axis=0).tolist(),
            "low": stacked.min(axis=0).tolist(), "high": stacked.max(axis=0).tolist()}


def summarize(curves: list[RunCurve], metric: str | None = None) -> dict:
    """One recipe's seeds on the env steps that all of them evaluated: the median, lowest
    and highest success rate (``success``) and task metric (``headline``: ``metric``, by
    default ``headline_key``'s, named by ``headline_metric``) over the seeds at each, the
    median wall-clock seconds (``wall_s``, where every seed recorded its time), and the
    baseline."""
    steps = sorted(set.intersection(*(set(c.env_steps.tolist()) for c in curves)))
    first = curves[0]
    metric = metric or headline_key(first.env_id)
    out = {"env_id": first.env_id, "variant": first.variant,
           "runs": [str(c.run) for c in curves], "env_steps": steps,
           "headline_metric": metric, "baseline": first.baseline}
    at = [np.searchsorted(c.env_steps, steps) for c in curves]
    for name, key in (("success", "success"), ("headline", metric)):
        if steps and all(key in c.metrics for c in curves):
            out[name] = _spread([c.metrics[key][i] for c, i in zip(curves, at)])
    if steps and all(c.wall_s is not None for c in curves):
        out["wall_s"] = np.median(np.vstack([c.wall_s[i] for c, i in zip(curves, at)]),
                                  axis=0).tolist()
    return out


def summaries(runs: list[Path], metric: str | None = None) -> list[dict]:
    """``summarize`` of each recipe among the run folders ``runs`` (``group_curves``)."""
    return [summarize(group, metric)
            for group in group_curves([load_curve(run) for run in runs]).values()]


def reach_target(summary: dict, success: float = 0.8) -> str | None:
    """What ``steps_to_reach`` looks for in ``summary``, in words (None: nothing)."""
    if "success" in summary:
        return f"{success:g} success"
    if "headline" in summary and summary["baseline"] and \
            summary["headline_metric"] in summary["baseline"]:
        return f"the baseline's {summary['headline_metric']}"
    return None


def steps_to_reach(summary: dict, success: float = 0.8) -> int | None:
    """The first evaluated env step where the seeds' median success rate reached
    ``success`` or, where the curves log no success, where the median headline metric
    reached the baseline's (None: never)."""
    if "success" in summary:
        values, target, better = summary["success"]["median"], success, "higher"
    elif "headline" in summary and summary["baseline"] and \
            summary["headline_metric"] in summary["baseline"]:
        values = summary["headline"]["median"]
        target = summary["baseline"][summary["headline_metric"]]
        better = _better(summary["env_id"]) \
            if summary["headline_metric"] == headline_key(summary["env_id"]) else "lower"
    else:
        return None
    for step, value in zip(summary["env_steps"], values):
        if (value >= target) if better == "higher" else (value <= target):
            return int(step)
    return None


def plot_curves(summaries: list[dict], out_path: Path) -> Path:
    """One row per task: its success rate and headline metric against env steps and
    against wall-clock seconds, a line per recipe (the seeds' median) with the band of
    their lowest to highest, and the baseline on the same episodes as a dashed line."""
    from hopper_envs.eval.plots import pyplot, save

    plt = pyplot()
    env_ids = list(dict.fromkeys(s["env_id"] for s in summaries))
    fig, axes = plt.subplots(len(env_ids), 4, figsize=(16, 3.4 * len(env_ids)),
                             squeeze=False)
    for row, env_id in zip(axes, env_ids):
        name = task(env_id).name
        for summary in (s for s in summaries if s["env_id"] == env_id):
            label = f"{summary['variant']} ({len(summary['runs'])} seeds)"
            for col, (key, x_key) in enumerate((("success", "env_steps"),
                                                ("headline", "env_steps"),
                                                ("success", "wall_s"),
                                                ("headline", "wall_s"))):
                if key not in summary or x_key not in summary:
                    continue
                x = summary[x_key]
                line, = row[col].plot(x, summary[key]["median"], ".-", label=label)
                row[col].fill_between(x, summary[key]["low"], summary[key]["high"],
                                      color=line.get_color(), alpha=0.2)
        baseline = next((s["baseline"] for s in summaries
                         if s["env_id"] == env_id and s["baseline"]), None)
        metric = next(s["headline_metric"] for s in summaries if s["env_id"] == env_id)
        for col in (1, 3):
            if baseline and metric in baseline:
                row[col].axhline(baseline[metric], color="k", ls="--", lw=1,
                                 label="baseline")
        for col, (what, x_label) in enumerate((("success rate", "environment steps"),
                                               (metric, "environment steps"),
                                               ("success rate", "wall-clock s"),
                                               (metric, "wall-clock s"))):
            row[col].set(xlabel=x_label, ylabel=what, title=f"{name}: {what}")
            if row[col].has_data():
                row[col].legend(fontsize=7)
            else:  # e.g. runs from before training_time was recorded
                row[col].text(0.5, 0.5, "not recorded", ha="center",
                              transform=row[col].transAxes)
    out_path = Path(out_path)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    return save(plt, fig, out_path)
