"""``python -m eval sweep``: how each policy degrades as one realism parameter grows.

    python -m eval sweep --env hopper_envs/ForwardHop-v0 --param action_latency_ms 0 5 10 20 \\
        --policy baseline shipped --episodes 20 --plot sweep.png --json sweep.json

Every policy plays the same test episodes (seeds from ``--seed``, commands on
``hopper_envs.rollout.command_grid``) at every value: realism has a generator of its own,
so the commands, start states and pushes are the same at each value
(``docs/guides/realism.md``). A value replaces one part of the base realism
(``--realism``, ``ideal`` by default):

* ``action_latency_ms``: the action delay, ms (``Realism.action_delay``, min = max);
* ``noise_level``: the factor on the hardware preset's sensor noise and bias (with the
  ideal base, the hardware sensors at that level);
* ``motor_strength``: the factor on every actuator's force (min = max);
* ``sensor_latency_ms``: every measured field's delay, ms.

The baselines read the true state (the oracle mode): only the action side (latency,
strength) reaches them; the learned policies read the measured observation. A policy
shipped with several seeds plays each and reports its median seed, as ``python -m eval``.

Output: a table (success rate and the task's headline with 95 % intervals, per value and
policy), ``--json`` the records and ``--plot`` a figure of both against the value.
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import sys
from pathlib import Path

from hopper_envs.protocol import first_seed
from hopper_envs.realism import Delay, Realism, hardware, parse_realism, presets
from hopper_envs.tasks import load_reference, task

#: the parameters a sweep can vary, and what each sets
PARAMETERS = ("action_latency_ms", "noise_level", "motor_strength", "sensor_latency_ms")


def realism_at(base: Realism, robot: str, parameter: str, value: float) -> Realism:
    """``base`` with ``parameter`` at ``value`` (see the module docstring)."""
    if parameter == "action_latency_ms":
        return base.replace(action_delay=Delay(value / 1000.0, value / 1000.0))
    if parameter == "motor_strength":
        return base.replace(motor_strength=(value, value))
    sensors = base.sensors or hardware(robot).sensors
    if parameter == "noise_level":
        return base.replace(sensors=sensors, noise_level=value)
    if parameter == "sensor_latency_ms":
        delay = Delay(value / 1000.0, value / 1000.0)
        return base.replace(sensors={name: dataclasses.replace(sensor, delay=delay)
                                     for name, sensor in sensors.items()})
    raise ValueError(f"--param {parameter!r}: unknown; parameters: {list(PARAMETERS)}")


class UnderRealism:
    """A policy whose envs (``make_env``, ``make_vector_env``) are built with ``realism``;
    everything else is the policy's."""

    def __init__(self, policy, realism: Realism):
        self.policy, self.realism = policy, realism

    def __getattr__(self, name):
        return getattr(self.policy, name)

    def make_env(self, **make_kwargs):
        return self.policy.make_env(realism=self.realism, **make_kwargs)

    def make_vector_env(self, num_envs: int, **make_kwargs):
        return self.policy.make_vector_env(num_envs, realism=self.realism, **make_kwargs)


def under_realism(policy, realism: Realism):
    """``policy`` (a ``SeedGroup``: each of its seeds) acting under ``realism``."""
    from hopper_envs.train.policies import SeedGroup

    if isinstance(policy, SeedGroup):
        group = copy.copy(policy)
        group.members = [UnderRealism(m, realism) for m in policy.members]
        return group
    return UnderRealism(policy, realism)


def sweep(env_id: str, parameter: str, values: list[float], policies: list, episodes: int,
          seed: int, base: Realism, progress: bool = True) -> list[dict]:
    """One record per (value, policy): its summary's success rate and headline, with 95 %
    intervals."""
    from hopper_envs.eval.evaluate import evaluate

    spec = task(env_id)
    robot = load_reference(spec.entry_point).robot
    key = spec.headline[0]
    records = []
    for value in values:
        realism = realism_at(base, robot, parameter, value)
        for policy in policies:
            _, summary, env = evaluate(env_id, under_realism(policy, realism), episodes,
                                       seed, progress=progress)
            env.close()
            records.append({
                "env_id": env_id, "parameter": parameter, "value": value,
                "policy": policy.name, "episodes": episodes, "seed": seed,
                "success_rate": summary["success_rate"],
                "success_rate_ci95": summary["success_rate_ci95"],
                "headline": key, key: summary.get(key), f"{key}_ci95": summary.get(f"{key}_ci95"),
                "falls": summary["falls"], "median_seed": summary.get("median_seed")})
    return records


def format_sweep(records: list[dict]) -> str:
    """The records as a Markdown table."""
    key = records[0]["headline"]
    lines = [f"| {records[0]['parameter']} | policy | success | {key} | falls |",
             "|---|---|---|---|---|"]
    for r in records:
        low, high = r["success_rate_ci95"]
        ci = r[f"{key}_ci95"] or (float("nan"), float("nan"))
        lines.append(f"| {r['value']:g} | {r['policy']} | {r['success_rate']:.2f} "
                     f"[{low:.2f}, {high:.2f}] | {r[key]:.4g} [{ci[0]:.4g}, {ci[1]:.4g}] | "
                     f"{r['falls']:g} |")
    return "\n".join(lines)


def plot_sweep(records: list[dict], path: Path) -> None:
    """Success rate and headline against the value, one line per policy, 95 % bands."""
    from hopper_envs.eval.plots import pyplot, save

    plt = pyplot()
    key = records[0]["headline"]
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    for name in dict.fromkeys(r["policy"] for r in records):
        rows = [r for r in records if r["policy"] == name]
        x = [r["value"] for r in rows]
        for ax, metric in zip(axes, ("success_rate", key)):
            y = [r[metric] for r in rows]
            band = [r[f"{metric}_ci95"] or (r[metric], r[metric]) for r in rows]
            ax.plot(x, y, marker="o", label=name)
            ax.fill_between(x, [b[0] for b in band], [b[1] for b in band], alpha=0.2)
    for ax, label in zip(axes, ("success rate", key)):
        ax.set_xlabel(records[0]["parameter"])
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].set_ylim(-0.05, 1.05)
    axes[0].legend(fontsize=8)
    fig.suptitle(f"{records[0]['env_id'].split('/')[-1]}: {records[0]['episodes']} test "
                 "episodes per point")
    save(plt, fig, path)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m eval sweep",
        description="Evaluate policies at each value of one realism parameter, on the same "
                    "test episodes.")
    parser.add_argument("--env", required=True, help="env id")
    parser.add_argument("--param", nargs="+", required=True, metavar="NAME V",
                        help=f"the parameter ({', '.join(PARAMETERS)}) and its values")
    parser.add_argument("--policy", nargs="+", default=["baseline", "shipped"],
                        help="policies, as python -m eval takes them: baseline, shipped (every "
                             "shipped policy), a run folder (default: baseline shipped)")
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--seed", type=int, default=first_seed("test"))
    parser.add_argument("--realism", default="ideal",
                        help="the base realism the values change: ideal or hardware")
    parser.add_argument("--json", type=Path, help="write the records here")
    parser.add_argument("--plot", type=Path, help="write the figure here (PNG)")
    parser.add_argument("--no-progress-bar", action="store_true")
    return parser


def main(argv=None) -> int:
    from hopper_envs.train.policies import resolve

    parser = build_parser()
    args = parser.parse_args(argv)
    parameter, *raw = args.param
    if parameter not in PARAMETERS or not raw:
        parser.error(f"--param: a parameter of {list(PARAMETERS)} and at least one value, "
                     f"got {args.param}")
    try:
        values = [float(v) for v in raw]
    except ValueError:
        parser.error(f"--param {parameter}: values must be numbers, got {raw}")
    spec = task(args.env)
    robot = load_reference(spec.entry_point).robot
    base = parse_realism(args.realism, presets(robot))
    try:
        for value in values:
            realism_at(base, robot, parameter, value)
    except ValueError as exc:
        parser.error(f"--param {parameter}: {exc}")
    policies = [p for name in args.policy for p in resolve(args.env, name)]
    records = sweep(args.env, parameter, values, policies, args.episodes, args.seed, base,
                    not args.no_progress_bar)
    print(format_sweep(records))
    if args.json:
        from hopper_envs.eval.results import write_json

        write_json(args.json, records)
    if args.plot:
        plot_sweep(records, args.plot)
    return 0


if __name__ == "__main__":
    sys.exit(main())
