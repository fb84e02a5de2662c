"""Single-env figures: control steps per second of each env against MuJoCo itself
(``bench_env``), of Gymnasium's ``Hopper-v5`` against its own (``bench_gymnasium_hopper``),
and the seconds of ``python -m eval``'s episodes (``time_eval``)."""

from __future__ import annotations

import time

import gymnasium as gym
import mujoco
import numpy as np

from hopper_envs.eval.bench.shipped import shipped_residual_runs
from hopper_envs.eval.bench.timing import (best_of, figures_of, random_actions, time_raw,
                                           time_rounds, time_steps)
from hopper_envs.tasks import task


def bench_env(env_id: str, steps: int, repeats: int, with_policy: bool) -> dict:
    """The single-env table's row of ``env_id``: control steps/s on the unwrapped env with
    ``steps`` pre-drawn random actions (``random_actions``), each the best of ``repeats``
    rounds that time every figure in turn (``time_rounds``, ``figures_of``):

    * ``raw``: the MuJoCo limit for the same model (``time_raw``);
    * ``env``: the bare env's ``step``;
    * ``gym.make``: the env through ``gym.make``'s wrappers (order enforcing, checker, time
      limit);
    * ``baseline``: the env driven by its analytic controller (a task without a baseline
      has no such figure);
    * ``residual`` (``with_policy``, and a baseline): the residual wrapper with an SB3
      policy (``time_residual``), timed on its own, ``repeats`` times.

    A figure's ratio to ``raw`` (``"<figure>/raw"``, ``x raw`` in the table) is the median
    over the rounds of the ratio within each round, and every round's ratio is kept
    (``"<figure>/raw rounds"``); ``residual``'s, not timed in the rounds, is to the best
    raw. Many short rounds (``--steps 2000 --repeats 15``) pair each figure with a raw
    timing closest in time. ``frame_skip`` and ``timestep`` give the physics steps per
    control step."""
    env = gym.make(env_id)
    u = env.unwrapped
    actions = random_actions(env, steps)
    out = {"frame_skip": u.frame_skip, "timestep": u.model.opt.timestep}
    resets: set[int] = set()
    timers = {"env": lambda: time_steps(u, actions, resets=resets),  # first: it fills resets
              "raw": lambda: time_raw(env, actions, resets),
              "gym.make": lambda: time_steps(env, actions)}
    if task(env_id).baseline is not None:  # a task without a baseline has neither figure
        controller = task(env_id).make_baseline(u)
        timers["baseline"] = lambda: time_steps(u, actions, lambda e, o: controller.act(e))
    out.update(figures_of(time_rounds(timers, repeats)))
    if task(env_id).baseline is not None and with_policy:
        out["residual"] = 1.0 / best_of(lambda: time_residual(env_id, actions), repeats)
        out["residual/raw"] = out["residual"] / out["raw"]
    env.close()
    return out


def time_residual(env_id: str, actions) -> float:
    """``residual``: seconds per step of the residual wrapper with an SB3 policy choosing
    the learned part, on the first quarter of ``actions``' steps: the first training seed
    of a shipped residual if there is one (its own env and wrappers), else a fresh PPO
    ``MlpPolicy`` on the residual env with scale 0.3."""
    from hopper_envs.train.envs import make_env
    from hopper_envs.train.loading import load_policy

    runs = shipped_residual_runs(env_id)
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
    """The single-env table's ``Hopper-v5`` row: Gymnasium's own bare env (``env``) against
    its own raw limit (``raw``: ``mj_step(nstep=frame_skip)`` on the same seeded random
    actions in its action range, without resets), in the same run and the same rounds as
    ``bench_env``'s figures (``time_rounds``, ``figures_of``)."""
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
           **figures_of(time_rounds({"raw": raw, "env": lambda: time_steps(u, actions)},
                                    repeats))}
    env.close()
    return out


def time_eval(env_id: str, episodes: int) -> dict[str, dict[str, float]]:
    """The evaluation figures: the seconds of ``python -m eval``'s ``episodes`` episodes
    (``--eval-episodes``) of the baseline and of every shipped learned policy (its first
    training seed), and the env steps they took, by policy name: ``{"seconds": s,
    "env_steps": n}``. A policy whose episodes last longer (one that falls less) takes more
    time for the same episodes: ``per_step_ratio`` compares the time per env step."""
    from hopper_envs.eval.evaluate import evaluate
    from hopper_envs.train.policies import resolve

    out = {}
    names = ["baseline"] if task(env_id).baseline is not None else []
    if task(env_id).unshipped is None:
        names += [p.name for p in resolve(env_id, "shipped")]
    for name in names:
        policy = resolve(env_id, "shipped" if name != "baseline" else "baseline")
        policy = next(p for p in policy if p.name == name)
        policy = getattr(policy, "members", [policy])[0]  # one seed of a several-seed policy
        t = time.perf_counter()
        results, _, env = evaluate(env_id, policy, episodes, 10_000, progress=False)
        out[name] = {"seconds": time.perf_counter() - t,
                     "env_steps": sum(len(e.steps) for e in results)}
        env.close()
    return out


def per_step_ratio(timings: dict[str, dict[str, float]], name: str) -> float:
    """A policy's seconds per env step in ``time_eval``'s ``timings`` over the baseline's."""
    per_step = {k: t["seconds"] / t["env_steps"] for k, t in timings.items()}
    return per_step[name] / per_step["baseline"]
