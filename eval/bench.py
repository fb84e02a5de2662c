"""``python -m eval bench``: control steps per second of every env, against MuJoCo itself.

For each env it measures, on the unwrapped env with pre-drawn random actions:

* ``raw``: the MuJoCo limit for the same model, ``mj_step(model, data, nstep=frame_skip)``
  with the control set, i.e. the same physics steps per control step, on the same actions
  and reset where the env's episodes ended (a fallen robot costs MuJoCo more contacts);
* ``env``: the bare env's ``step``;
* ``gym.make``: the env through ``gym.make``'s wrappers (order enforcing, checker, time limit);
* ``baseline``: the env driven by its analytic controller;
* ``residual``: the residual wrapper with an SB3 policy (a shipped one if any, else a fresh
  PPO policy of the yml architecture) choosing the learned part;

and Gymnasium's ``Hopper-v5`` bare env against its own raw limit, in the same run. Each
figure is the best of ``--repeats`` timings of ``--steps`` steps.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import gymnasium as gym
import mujoco
import numpy as np

import hopper_envs
from hopper_envs.tasks import task


def _best(fn, repeats: int) -> float:
    best = float("inf")
    for _ in range(repeats):
        best = min(best, fn())
    return best


def time_raw(env, actions, resets=frozenset()) -> float:
    """Seconds per ``mj_step(nstep=frame_skip)``, resetting the env at the step indices in
    ``resets`` (where the env's own episodes ended) so both visit the same kind of states."""
    u = env.unwrapped
    model, data, n = u.model, u.data, u.frame_skip
    env.reset(seed=0)
    t = time.perf_counter()
    for i, a in enumerate(actions):
        data.ctrl[:] = a
        mujoco.mj_step(model, data, nstep=n)
        if i in resets:
            env.reset()
    return (time.perf_counter() - t) / len(actions)


def time_steps(env, actions, act=None, resets=None) -> float:
    """Seconds per step; ``act(env, obs)`` replaces the pre-drawn action when given. The
    indices of steps that ended an episode are added to ``resets`` when given."""
    obs, _ = env.reset(seed=0)
    step = env.step
    t = time.perf_counter()
    for i, a in enumerate(actions):
        if act is not None:
            a = act(env, obs)
        obs, _, terminated, truncated, _ = step(a)
        if terminated or truncated:
            obs, _ = env.reset()
            if resets is not None:
                resets.add(i)
    return (time.perf_counter() - t) / len(actions)


def bench_env(env_id: str, steps: int, repeats: int, with_policy: bool) -> dict:
    rng = np.random.default_rng(0)
    env = gym.make(env_id)
    u = env.unwrapped
    actions = rng.uniform(-1, 1, size=(steps, u.model.nu)).astype(np.float32)
    out = {"frame_skip": u.frame_skip, "timestep": u.model.opt.timestep}
    resets: set[int] = set()
    out["env"] = 1.0 / _best(lambda: time_steps(u, actions, resets=resets), repeats)
    out["raw"] = 1.0 / _best(lambda: time_raw(env, actions, resets), repeats)
    out["gym.make"] = 1.0 / _best(lambda: time_steps(env, actions), repeats)
    if task(env_id).baseline is not None:  # a task without a baseline has neither figure
        controller = task(env_id).make_baseline(u)
        out["baseline"] = 1.0 / _best(
            lambda: time_steps(u, actions, lambda e, o: controller.act(e)), repeats)
        if with_policy:
            out["residual"] = 1.0 / _best(lambda: time_residual(env_id, actions), repeats)
    env.close()
    return out


def time_residual(env_id: str, actions) -> float:
    from train.policies import load_policy, make_env, shipped_runs

    runs = [r for r in shipped_runs(env_id)
            if json.loads((r / "run.json").read_text())["residual"]]
    if runs:
        policy = load_policy(runs[0])
        env = policy.make_env()
        act = lambda e, o: policy.act(o)  # noqa: E731
    else:
        from stable_baselines3 import PPO

        env = make_env(env_id, residual=True, residual_scale=0.3)
        model = PPO("MlpPolicy", env, device="cpu", seed=0)
        act = lambda e, o: model.predict(o, deterministic=True)[0]  # noqa: E731
    seconds = time_steps(env, actions[: max(1, len(actions) // 4)], act)
    env.close()
    return seconds


def bench_gymnasium_hopper(steps: int, repeats: int) -> dict:
    env = gym.make("Hopper-v5")
    u = env.unwrapped
    rng = np.random.default_rng(0)
    lo, hi = u.action_space.low, u.action_space.high
    actions = rng.uniform(lo, hi, size=(steps, u.model.nu)).astype(np.float32)

    def raw():
        env.reset(seed=0)
        model, data, n = u.model, u.data, u.frame_skip
        t = time.perf_counter()
        for a in actions:
            data.ctrl[:] = a
            mujoco.mj_step(model, data, nstep=n)
        return (time.perf_counter() - t) / len(actions)

    out = {"frame_skip": u.frame_skip, "timestep": u.model.opt.timestep,
           "raw": 1.0 / _best(raw, repeats),
           "env": 1.0 / _best(lambda: time_steps(u, actions), repeats)}
    env.close()
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m eval bench", description=__doc__.split("\n")[0])
    p.add_argument("--env", action="append", default=None, help="env id (repeatable)")
    p.add_argument("--steps", type=int, default=20_000)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--no-policy", dest="policy", action="store_false",
                   help="skip the residual-with-policy figure (needs torch)")
    p.add_argument("--json", default=None)
    args = p.parse_args(argv)
    if args.steps < 10 or args.repeats < 1:
        p.error("--steps must be >= 10 and --repeats >= 1")
    results = {}
    for env_id in args.env or hopper_envs.ENV_IDS:
        results[env_id] = bench_env(env_id, args.steps, args.repeats, args.policy)
    results["Hopper-v5 (gymnasium)"] = bench_gymnasium_hopper(args.steps, args.repeats)

    columns = ("raw", "env", "gym.make", "baseline", "residual")
    print("| env | physics steps / control step | " + " | ".join(
        f"{c} (steps/s, x raw)" for c in columns) + " |")
    print("|---|---|" + "---|" * len(columns))
    for env_id, r in results.items():
        for k in columns[1:]:
            if k in r:
                r[f"{k}/raw"] = r[k] / r["raw"]
        cells = [f"{r[k]:,.0f} ({r[k] / r['raw']:.3f})" if k in r else "-" for k in columns]
        print(f"| {env_id.split('/')[-1]} | {r['frame_skip']} x {r['timestep'] * 1e3:g} ms | "
              + " | ".join(cells) + " |")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)
    print(f"(best of {args.repeats} x {args.steps} steps; residual: {args.steps // 4} steps)",
          file=sys.stderr)
    return 0
