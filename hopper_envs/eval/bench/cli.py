"""``python -m eval bench``: control steps per second of every env, against MuJoCo itself.

The command line: it parses the flags, calls the measuring functions of ``single``,
``vector`` and ``training`` in turn, and hands each table's results to ``report`` as they
come, so that a long run prints each table when it is measured."""

from __future__ import annotations

import argparse

import hopper_envs
from hopper_envs.eval.bench.report import (eval_record, print_eval, print_footnote,
                                           print_rllib, print_single, print_vector,
                                           write_json)
from hopper_envs.eval.bench.single import bench_env, bench_gymnasium_hopper, time_eval
from hopper_envs.eval.bench.training import bench_ppo, bench_rllib
from hopper_envs.eval.bench.vector import bench_vector
from hopper_envs.tasks import task


def build_parser() -> argparse.ArgumentParser:
    """The parser of ``python -m eval bench``."""
    p = argparse.ArgumentParser(prog="python -m eval bench", description=__doc__.split("\n")[0])
    p.add_argument("--env", action="append", default=None, help="env id (repeatable)")
    p.add_argument("--steps", type=int, default=20_000)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--no-policy", dest="policy", action="store_false",
                   help="skip the residual-with-policy figure (needs torch)")
    p.add_argument("--ppo-steps", type=int, default=65_536,
                   help="env steps of each PPO end-to-end timing")
    p.add_argument("--ppo-repeats", type=int, default=1,
                   help="rounds of the PPO timings, each timing every PPO figure in turn: "
                        "their ratios to 'ppo dummy' are the rounds' median")
    p.add_argument("--no-vector", dest="vector", action="store_false",
                   help="skip the vector-env table")
    p.add_argument("--eval-episodes", type=int, default=20,
                   help="episodes of the evaluation timing (0: skip it)")
    p.add_argument("--rllib", action="store_true",
                   help="also time RLlib PPO with 1 and 2 env runners against SB3 PPO on the "
                        "native vector env (needs the rllib extra)")
    p.add_argument("--json", default=None)
    return p


def main(argv=None) -> int:
    p = build_parser()
    args = p.parse_args(argv)
    if args.steps < 10 or args.repeats < 1 or args.ppo_repeats < 1:
        p.error("--steps must be >= 10, and --repeats and --ppo-repeats >= 1")
    env_ids = args.env or hopper_envs.ENV_IDS
    results = {env_id: bench_env(env_id, args.steps, args.repeats, args.policy)
               for env_id in env_ids}
    results["Hopper-v5 (gymnasium)"] = bench_gymnasium_hopper(args.steps, args.repeats)
    print_single(results)
    vector = {}
    if args.vector:
        for env_id in (e for e in env_ids if task(e).vector_entry_point):
            vector[env_id] = bench_vector(env_id, results[env_id]["raw"], args.steps,
                                          args.repeats, args.policy)
            if args.policy:
                vector[env_id].update(bench_ppo(env_id, args.ppo_steps, args.ppo_repeats))
    if vector:
        print_vector(vector, args.ppo_repeats)
        results["vector"] = vector
    if args.vector and args.policy and args.eval_episodes > 0:
        timings = {env_id: time_eval(env_id, args.eval_episodes) for env_id in env_ids}
        print_eval(timings, args.eval_episodes)
        results.update(eval_record(timings))
    if args.rllib:
        results["rllib"] = bench_rllib(env_ids, args.ppo_steps)
        print_rllib(results["rllib"])
    if args.json:
        write_json(results, args.json)
    print_footnote(args.repeats, args.steps)
    return 0
