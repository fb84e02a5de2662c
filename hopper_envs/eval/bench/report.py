"""The benchmark's report: its Markdown tables on stdout, the ``--json`` record and the
footnote on stderr. It formats what the measuring functions return and measures nothing."""

from __future__ import annotations

import json
import sys

from hopper_envs.eval.bench.single import per_step_ratio

SINGLE_COLUMNS = ("raw", "env", "gym.make", "baseline", "residual")
#: the vector table's ``native 64 / batch 64`` column, a ratio alone (``native_to_batch``),
#: the median of the rounds' ratios under the record's ``"native 64/batch 64"``
NATIVE_TO_BATCH = "native 64 / batch 64"
VECTOR_COLUMNS = ("native 1", "native 16", "native 64", "native 64 paired",
                  "native 64 physics", "batch 64", "native 64 python", "native 64 bound",
                  NATIVE_TO_BATCH, "sync 16", "async 16",
                  "residual 64", "ppo dummy", "ppo native", "ppo native 64",
                  "ppo residual", "ppo residual 16")
SPREAD_COLUMNS = ("native 16", "native 64", "native 64 paired", "native 64 physics",
                  "batch 64", "native 64 python", "native 64 bound", NATIVE_TO_BATCH)
PPO_COLUMNS = ("ppo dummy", "ppo native", "ppo native 64", "ppo residual", "ppo residual 16")


def _name(env_id: str) -> str:
    return env_id.split("/")[-1]


def _header(columns) -> str:
    return " | ".join(columns) + " |\n|---|" + "---|" * len(columns)


def ratio_to_raw(row: dict, name: str) -> float:
    """A figure's ratio to raw in a table row: its rounds' median (``figures_of``) where it
    was timed in the rounds, else against the row's best raw."""
    return row.get(f"{name}/raw", row[name] / row["raw"])


def spread(row: dict, name: str, base: str = "raw") -> str:
    """``"lowest-highest"`` of a figure's per-round ratios to ``base`` (``figures_of``), or
    ``"-"``."""
    r = row.get(f"{name}/{base} rounds")
    return f"{min(r):.2f}-{max(r):.2f}" if r else "-"


def to_dummy(row: dict, name: str) -> str:
    """``"<ratio> (<lowest>-<highest>)"`` of a PPO figure against ``ppo dummy``
    (``bench_ppo``), or ``"-"``."""
    rounds = row.get(f"{name}/ppo dummy rounds")
    if not rounds:
        return "-"
    return f"{row[f'{name}/ppo dummy']:.2f} ({min(rounds):.2f}-{max(rounds):.2f})"


def update_share(row: dict, name: str) -> str:
    """``"<share> (<ceiling>)"`` of a PPO figure: the share of its time in PPO's update, and
    the env steps/s it would reach were its rollouts free (its rate over that share), or
    ``"-"``."""
    share = row.get(f"{name} update share")
    if not share:
        return "-"
    return f"{share:.0%} ({row[name] / share:,.0f})"


def print_single(results: dict) -> None:
    """The single-env table (``bench_env``, ``bench_gymnasium_hopper``): steps/s and, in
    brackets, the ratio to raw."""
    print("| env | physics steps / control step | " + " | ".join(
        f"{c} (steps/s, x raw)" for c in SINGLE_COLUMNS) + " |")
    print("|---|---|" + "---|" * len(SINGLE_COLUMNS))
    for env_id, r in results.items():
        cells = [f"{r[k]:,.0f} ({ratio_to_raw(r, k):.3f})" if k in r else "-"
                 for k in SINGLE_COLUMNS]
        print(f"| {_name(env_id)} | {r['frame_skip']} x {r['timestep'] * 1e3:g} ms | "
              + " | ".join(cells) + " |")


def _vector_cell(row: dict, column: str) -> str:
    if column == NATIVE_TO_BATCH:
        ratio = row.get("native 64/batch 64")
        return "-" if ratio is None else f"{ratio:.2f}"
    return f"{row[column]:,.0f} ({ratio_to_raw(row, column):.2f})" if column in row else "-"


def print_vector(vector: dict, ppo_repeats: int) -> None:
    """The vector table (``bench_vector``, ``bench_ppo``): steps/s and the ratio to raw, and
    the native env against the bare physics; the lowest and highest round of the figures
    timed in rounds; and, where PPO was timed, its update's share and PPO against ``ppo
    dummy``."""
    print("\n| env (vector) | " + " | ".join(
        c if c == NATIVE_TO_BATCH else f"{c} (steps/s, x raw)" for c in VECTOR_COLUMNS)
        + " |")
    print("|---|" + "---|" * len(VECTOR_COLUMNS))
    for env_id, r in vector.items():
        print(f"| {_name(env_id)} | "
              + " | ".join(_vector_cell(r, k) for k in VECTOR_COLUMNS) + " |")
    print("\nx raw, lowest-highest over the rounds (the table gives their median):\n\n"
          "| env (vector) | " + _header(SPREAD_COLUMNS))
    for env_id, r in vector.items():
        print(f"| {_name(env_id)} | " + " | ".join(
            spread(r, "native 64", "batch 64") if k == NATIVE_TO_BATCH else spread(r, k)
            for k in SPREAD_COLUMNS) + " |")
    if any(f"{k} update share" in r for r in vector.values() for k in PPO_COLUMNS):
        print("\nPPO's update (PPO.train) as a share of its time, and in brackets the env "
              "steps/s were the rollouts free:\n\n| env (vector) | " + _header(PPO_COLUMNS))
        for env_id, r in vector.items():
            print(f"| {_name(env_id)} | "
                  + " | ".join(update_share(r, k) for k in PPO_COLUMNS) + " |")
        print(f"\nPPO against `ppo dummy`, the median of {ppo_repeats} round(s)' "
              "ratios (lowest-highest):\n\n| env (vector) | " + _header(PPO_COLUMNS[1:]))
        for env_id, r in vector.items():
            print(f"| {_name(env_id)} | "
                  + " | ".join(to_dummy(r, k) for k in PPO_COLUMNS[1:]) + " |")


def print_eval(timings: dict, episodes: int) -> None:
    """The evaluation table (``time_eval``): each policy's seconds for the episodes, and
    against the baseline's, in all and per env step (``per_step_ratio``)."""
    print(f"\n| env | policy | eval: {episodes} episodes (s) | / baseline | "
          "env steps | per step / baseline |\n|---|---|---|---|---|---|")
    for env_id, t in timings.items():
        for name, timed in t.items():
            base = "baseline" in t
            ratio = f"{timed['seconds'] / t['baseline']['seconds']:.2f}" if base else "-"
            step_ratio = f"{per_step_ratio(t, name):.2f}" if base else "-"
            print(f"| {_name(env_id)} | {name} | {timed['seconds']:.1f} | {ratio} "
                  f"| {timed['env_steps']:,} | {step_ratio} |")


def eval_record(timings: dict) -> dict:
    """The ``--json`` record's ``eval_seconds`` and ``eval_env_steps``, by env and policy."""
    return {"eval_seconds": {env_id: {name: timed["seconds"] for name, timed in t.items()}
                             for env_id, t in timings.items()},
            "eval_env_steps": {env_id: {name: timed["env_steps"] for name, timed in t.items()}
                               for env_id, t in timings.items()}}


def print_rllib(rllib: dict) -> None:
    """The ``--rllib`` table (``bench_rllib``)."""
    columns = ("sb3 native", "rllib 1", "rllib 2")
    print("\n| env (PPO, env steps/s) | SB3, native vector env | RLlib, 1 env runner | "
          "RLlib, 2 env runners |\n|---|---|---|---|")
    for env_id, r in rllib.items():
        print(f"| {_name(env_id)} | " + " | ".join(f"{r[c]:,.0f}" for c in columns) + " |")


def write_json(results: dict, path: str) -> None:
    """The ``--json`` record: every figure of every table, by env id, and every round's
    ratios."""
    with open(path, "w") as f:
        json.dump(results, f, indent=2)


def print_footnote(repeats: int, steps: int) -> None:
    """The run's sizes, on stderr."""
    print(f"(best of {repeats} rounds x {steps} steps, x raw the median of the rounds' "
          f"ratios; residual: {steps // 4} steps)", file=sys.stderr)
