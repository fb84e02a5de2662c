"""Random search over the Raibert baseline's gains (how ``RaibertGains``' defaults were found).

    python -m baselines.tune_raibert --trials 200 --seed 0

Each trial runs the controller on ``--episodes`` short episodes spread over the command
range (seeds 20000+, never used by evaluation) and scores survival first, then forward
speed error and pitch. Prints the best gains found.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from concurrent.futures import ProcessPoolExecutor

import gymnasium as gym
import numpy as np

import hopper_envs  # noqa: F401
from hopper_envs.baselines.raibert import RaibertController, RaibertGains

#: (low, high) of each searched gain; sampled log-uniformly when low > 0
SPACE = {
    "hop_height": (0.03, 0.10), "k_r": (0.0, 0.2), "k_ri": (0.0, 0.1),
    "max_speed_step": (0.02, 0.3),
    "k_rp": (3.0, 40.0), "k_rd": (0.1, 1.5),
    "k_hp": (3.0, 50.0), "k_hd": (0.1, 4.0), "k_fp": (0.0, 20.0), "k_fd": (0.0, 1.5),
    "k_tp": (0.0, 10.0), "k_td": (0.0, 0.8), "k_tm": (0.0, 2.0), "k_load": (0.0, 1.0),
    "tail_rest": (-0.4, 0.4), "k_ts": (0.0, 10.0),
}
SEED = 20_000


def score(gains: RaibertGains, episodes: int, steps: int) -> dict:
    env = gym.make("hopper_envs/ForwardHop-v0")
    u = env.unwrapped
    controller = RaibertController(u, gains)
    low, high = u.command_range
    alive, speed_err, pitch = [], [], []
    for i, v in enumerate(np.linspace(low, high, episodes)):
        env.reset(seed=SEED + i, options={"target_speed": float(v)})
        controller.reset()
        xs, ts, ps = [], [], []
        for _ in range(steps):
            _, _, terminated, _, info = env.step(controller.act(u))
            xs.append(info["x_position"])
            ts.append(info["time"])
            ps.append(info["body_pitch"])
            if terminated:
                break
        n = len(xs)
        alive.append(n / steps)
        h = n // 2
        speed = (xs[-1] - xs[h]) / max(1e-6, ts[-1] - ts[h]) if n > 20 else 0.0
        speed_err.append(abs(speed - v))
        pitch.append(math.sqrt(np.mean(np.square(ps))))
    env.close()
    alive_m, err_m, pitch_m = float(np.mean(alive)), float(np.mean(speed_err)), float(np.mean(pitch))
    return {"alive": alive_m, "speed_error": err_m, "pitch_rms": pitch_m,
            "cost": 10 * (1 - alive_m) + 3 * err_m + 0.5 * pitch_m}


def _trial(args):
    values, episodes, steps = args
    gains = dataclasses.replace(RaibertGains(), **values)
    return values, score(gains, episodes, steps)


def sample(rng: np.random.Generator) -> dict:
    out = {}
    for name, (low, high) in SPACE.items():
        out[name] = float(math.exp(rng.uniform(math.log(low), math.log(high)))) \
            if low > 0 else float(rng.uniform(low, high))
    return out


def main(argv=None) -> None:
    p = argparse.ArgumentParser(prog="python -m baselines.tune_raibert")
    p.add_argument("--trials", type=int, default=200)
    p.add_argument("--episodes", type=int, default=5)
    p.add_argument("--steps", type=int, default=2500, help="control steps per episode")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--refine", type=int, default=0,
                   help="trials of local perturbation around the best after the search")
    p.add_argument("--start", default=None,
                   help="gains to start from, 'name=value,...' (default: RaibertGains())")
    args = p.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    jobs = [(sample(rng), args.episodes, args.steps) for _ in range(args.trials)]
    start = {k: getattr(RaibertGains(), k) for k in SPACE}
    if args.start:
        start.update({k: float(v) for k, v in (kv.split("=") for kv in args.start.split(","))})
    jobs.insert(0, (start, args.episodes, args.steps))
    best = None
    with ProcessPoolExecutor(args.workers) as pool:
        for values, result in pool.map(_trial, jobs):
            if best is None or result["cost"] < best[1]["cost"]:
                best = (values, result)
                print(f"best {result}  {values}", flush=True)
        for _ in range(args.refine // args.workers):
            batch = []
            for _ in range(args.workers):
                values = {}
                for name, (low, high) in SPACE.items():
                    step = 0.15 * (high - low)
                    values[name] = float(np.clip(best[0][name] + rng.normal(0, step), low, high))
                batch.append((values, args.episodes, args.steps))
            for values, result in pool.map(_trial, batch):
                if result["cost"] < best[1]["cost"]:
                    best = (values, result)
                    print(f"refined {result}  {values}", flush=True)
    print("BEST", best)


if __name__ == "__main__":
    main()
