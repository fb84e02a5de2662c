"""Vector figures: env steps per second of the native vector envs (``gym.make_vec`` on
``mujoco.batch``), of the bare batch and of Gymnasium's vector envs, each also against the
raw single-thread limit of the same model, timed again in turn with the native and batch
figures (``bench_vector``)."""

from __future__ import annotations

import os
import time

import gymnasium as gym
import numpy as np

from hopper_envs.eval.bench.shipped import shipped_residual_runs
from hopper_envs.eval.bench.timing import (best_of, figures_of, random_actions, raw_steps,
                                           time_in_turn, time_raw, time_rounds, time_steps)
from hopper_envs.tasks import task


class _TimedBatch:
    """A native vector env's ``mujoco.batch.Batch`` whose ``step`` adds the seconds it
    takes to ``seconds`` (everything else passes through)."""

    def __init__(self, batch):
        self._batch, self.seconds = batch, 0.0

    def step(self, *args, **kwargs):
        t = time.perf_counter()
        try:
            return self._batch.step(*args, **kwargs)
        finally:
            self.seconds += time.perf_counter() - t

    def __getattr__(self, name):
        return getattr(self._batch, name)


def _vector_actions(venv, steps: int) -> np.ndarray:
    """The seeded random actions in [-1, 1] of about ``steps`` sub-env steps of the vector
    env ``venv``: ``(steps // num_envs, num_envs, nu)`` (at least one row)."""
    rng = np.random.default_rng(0)
    return rng.uniform(-1, 1, size=(max(1, steps // venv.num_envs),)
                       + venv.action_space.shape).astype(np.float32)


def time_vector(venv, steps: int, physics: list | None = None) -> float:
    """``native N`` (on a native vector env of N sub-envs), ``sync 16``, ``async 16``:
    seconds per env step (sub-env steps) of a Gymnasium vector env on about ``steps``
    sub-env steps of seeded random actions, from ``reset(seed=0)``.

    ``native 64 physics``: with a list ``physics`` (a native vector env only), the seconds
    per env step spent in its ``Batch.step`` calls are appended to it: the same timing
    without the task logic, resets and copies around them, the native env's ceiling on
    this machine had its Python cost nothing."""
    actions = _vector_actions(venv, steps)
    venv.reset(seed=0)
    if physics is not None:
        timed = venv.batch = _TimedBatch(venv.batch)
    t = time.perf_counter()
    for a in actions:
        venv.step(a)
    seconds = (time.perf_counter() - t) / (len(actions) * venv.num_envs)
    if physics is not None:
        venv.batch = timed._batch
        physics.append(timed.seconds / (len(actions) * venv.num_envs))
    return seconds


def time_batch(env_id: str, steps: int, n: int = 64) -> float:
    """``batch 64``: seconds per sub-env step of the physics alone, its ceiling: ``n``
    simulations of the env's model in one ``mujoco.batch`` (one thread per core),
    ``Batch.step(nstep=frame_skip)`` on random controls, restarted from the start keyframe
    every 100 steps (about the length of a random-action episode), with no task logic,
    per-env resets or copies."""
    import mujoco.batch

    env = gym.make(env_id).unwrapped
    batch = mujoco.batch.Batch(env.model, n, nthread=min(n, os.cpu_count() or 1))
    ctrl = batch.bind("ctrl")
    rng = np.random.default_rng(0)
    rows = max(1, steps // n)
    controls = env._ctrl_center + env._ctrl_half * rng.uniform(
        -1, 1, size=(rows, n, env.model.nu))
    key = env._start_key
    batch.reset(None, key)
    t = time.perf_counter()
    for i, c in enumerate(controls):
        if i and i % 100 == 0:
            batch.reset(None, key)
        ctrl[:] = c
        batch.step(None, nstep=env.frame_skip)
    seconds = (time.perf_counter() - t) / (rows * n)
    env.close()
    return seconds


def time_paired(env_id: str, steps: int, n: int = 64, chunk: int = 4) -> tuple[float, float]:
    """``native 64 paired``: seconds per step of the raw limit and of the native vector env
    at N = ``n``, timed in turn (``time_in_turn``) in chunks of ``chunk`` vector steps and
    the ``chunk * n`` raw steps of the same length, each chunk a few milliseconds:
    ``(raw, native)``, each over about ``steps`` steps. The raw limit replays
    ``time_raw``'s actions and resets, and the vector env ``time_vector``'s.
    ``bench_vector`` times it ``--repeats`` times; its ratio to raw is the median of the
    timings' ratios, which share each moment of the machine's drift."""
    env, venv = gym.make(env_id), gym.make_vec(env_id, num_envs=n)
    vector_actions = _vector_actions(venv, steps)
    rows = len(vector_actions)
    actions = random_actions(env, rows * n)
    resets: set[int] = set()
    time_steps(env.unwrapped, actions, resets=resets)
    env.reset(seed=0)
    venv.reset(seed=0)

    def raw(k):
        return raw_steps(env, actions, resets, k * chunk * n, min(rows, (k + 1) * chunk) * n)

    def native(k):
        t = time.perf_counter()
        for a in vector_actions[k * chunk:(k + 1) * chunk]:
            venv.step(a)
        return time.perf_counter() - t

    seconds = time_in_turn(raw, native, -(-rows // chunk))
    env.close()
    venv.close()
    return seconds[0] / (rows * n), seconds[1] / (rows * n)


def time_residual_vector(env_id: str, steps: int, n: int = 64) -> float:
    """``residual 64``: seconds per env step of the residual vector env at ``n`` sub-envs
    (its baseline on the batch's arrays, else one per sub-env on a looped batch) with
    batched inference: the first training seed of a shipped residual policy, else a fresh
    PPO ``MlpPolicy`` with scale 0.3."""
    from hopper_envs.train.envs import make_vector_env
    from hopper_envs.train.policies import LearnedPolicy

    runs = shipped_residual_runs(env_id)
    if runs:
        policy = LearnedPolicy(env_id, runs[0])
        venv = policy.make_vector_env(n)
        act = policy.loaded.act_batch
    else:
        from stable_baselines3 import PPO

        venv = make_vector_env(env_id, n, residual=True, residual_scale=0.3)
        model = PPO("MlpPolicy", gym.make(env_id), device="cpu", seed=0)
        act = lambda o: model.predict(o, deterministic=True)[0]  # noqa: E731
    obs, _ = venv.reset(seed=0)
    count = max(1, steps // n)
    t = time.perf_counter()
    for _ in range(count):
        obs, *_ = venv.step(act(obs))
    seconds = (time.perf_counter() - t) / (count * n)
    venv.close()
    return seconds


def python_and_bound(rounds: dict[str, list[float]]) -> dict[str, list[float]]:
    """Two figures derived, round by round, from ``native 64``, ``native 64 physics`` and
    ``batch 64`` (seconds per env step):

    * ``native 64 python``: the native step's time outside its ``Batch.step`` calls (the
      task logic, resets and copies): the rate the native env would reach were its
      physics free;
    * ``native 64 bound``: that time plus ``batch 64``'s, the physics alone on its own
      states: what the native env would reach with its Python as timed and its physics as
      fast as the batch runs on its own (an estimate: ``native 64`` beats it where its own
      physics ran faster than ``batch 64``)."""
    python = [n - p for n, p in zip(rounds["native 64"], rounds["native 64 physics"])]
    return {"native 64 python": python,
            "native 64 bound": [b + t for b, t in zip(rounds["batch 64"], python)]}


def native_to_batch(rounds: dict[str, list[float]]) -> dict[str, float | list[float]]:
    """``native 64 / batch 64``: how close the native vector env at N = 64 runs to the bare
    physics of the same model (``batch 64``, ``time_batch``), the ratio of their steps/s
    within each round of one run, timed one after the other, and its median over the
    rounds: ``"native 64/batch 64"``, and every round's under ``"native 64/batch 64
    rounds"`` (``figures_of`` with ``batch 64`` as the base). 1 is the physics ceiling; the
    rest is the native env's own Python."""
    ratios = figures_of({k: rounds[k] for k in ("batch 64", "native 64")}, base="batch 64")
    return {k: ratios[k] for k in ("native 64/batch 64", "native 64/batch 64 rounds")}


def bench_vector(env_id: str, raw: float, steps: int, repeats: int,
                 with_policy: bool) -> dict:
    """The vector table's row of ``env_id``, in env steps/s. In ``repeats`` rounds
    (``time_rounds``, ``figures_of``), in turn: the raw limit again (``raw``,
    ``time_raw``: the single-env table's raw, ``raw`` there and ``"raw single env table"``
    here, was timed minutes before), ``native 1``, ``native 16`` and ``native 64``, the
    native vector env at N sub-envs (the batch's threads, one per core; ``time_vector``,
    which also gives ``native 64 physics``), and ``batch 64`` (``time_batch``). From those
    rounds, ``native 64 python`` and ``native 64 bound`` (``python_and_bound``). Each
    figure's ratio to raw is the median of its rounds' (``"<figure>/raw"``; every round's
    under ``"<figure>/raw rounds"``), and ``native 64``'s to ``batch 64`` is
    ``native 64 / batch 64`` (``native_to_batch``).

    Then ``native 64 paired`` (``time_paired``, ``repeats`` times), and, each the best of
    ``repeats`` timings and against the best raw: ``sync 16`` and ``async 16``, Gymnasium's
    ``SyncVectorEnv`` and ``AsyncVectorEnv`` of 16 single envs (``time_vector``), and, with
    a policy and a baseline, ``residual 64`` (``time_residual_vector``)."""
    from gymnasium.vector import AsyncVectorEnv, SyncVectorEnv

    env = gym.make(env_id)
    actions = random_actions(env, steps)
    resets: set[int] = set()
    time_steps(env.unwrapped, actions, resets=resets)
    timers = {"raw": lambda: time_raw(env, actions, resets)}
    physics: list[float] = []  # native 64's seconds in Batch.step per env step, by round
    for n in (1, 16, 64):
        def native(n=n):
            venv = gym.make_vec(env_id, num_envs=n)
            seconds = time_vector(venv, steps, physics if n == 64 else None)
            venv.close()
            return seconds
        timers[f"native {n}"] = native
    timers["batch 64"] = lambda: time_batch(env_id, steps)
    rounds = time_rounds(timers, repeats)
    rounds["native 64 physics"] = physics  # one per round, from the native 64 timer
    rounds.update(python_and_bound(rounds))
    out = {"raw single env table": raw, **figures_of(rounds), **native_to_batch(rounds)}
    paired = [time_paired(env_id, steps) for _ in range(repeats)]  # (raw, native) seconds
    out["native 64 paired"] = 1.0 / min(native for _, native in paired)
    out["native 64 paired/raw rounds"] = [r / native for r, native in paired]
    out["native 64 paired/raw"] = float(np.median(out["native 64 paired/raw rounds"]))
    env.close()
    for name, cls in (("sync 16", SyncVectorEnv), ("async 16", AsyncVectorEnv)):
        venv = cls([lambda: gym.make(env_id)] * 16)
        out[name] = 1.0 / best_of(lambda: time_vector(venv, steps), repeats)
        venv.close()
    if with_policy and task(env_id).baseline is not None:
        out["residual 64"] = 1.0 / time_residual_vector(env_id, steps)
    return out
