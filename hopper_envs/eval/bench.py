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
figure is the best of ``--repeats`` timings of ``--steps`` steps, in rounds that time
every figure of a row in turn (``_rounds``, ``_figures``): this machine's speed drifts by tens of
percent over minutes, and a row's ratios hold better when its figures are timed side by
side. A figure's ratio to ``raw`` (``x raw``) is the median over the rounds of the
ratio within each round (``_ratios``), for the figures timed in the rounds (the JSON keeps
every round's ratio, and a table under the vector table gives their lowest and highest for
the native and batch figures); the others'
(``residual``, and in the vector table ``sync``, ``async``, ``residual 64`` and the PPO
figures) is to the best raw. Many short rounds (``--steps 2000 --repeats 15``) pair each
figure with a raw timing closest in time.

For the tasks with a native vector env (``gym.make_vec`` on ``mujoco.batch``) a second
table gives env steps/s, also as a ratio to the raw single-thread limit of the same model,
timed again in turn with the native and batch figures:

* ``native N``: the native vector env at N = 1, 16 and 64 sub-envs (the batch's threads,
  one per core);
* ``native 64 paired``: the native vector env at N = 64 and the raw limit timed in turn
  in chunks of 4 vector steps and the 256 raw steps of the same length (``time_paired``),
  each chunk a few milliseconds, ``--repeats`` times: its ratio to raw is the median of
  the timings' ratios, which share each moment of the machine's drift;
* ``native 64 physics``: the native vector env at N = 64 counted over its ``Batch.step``
  calls alone (the same timing, without the task logic, resets and copies around them):
  the native env's ceiling on this machine, had its Python cost nothing;
* ``batch 64``: the physics alone, its ceiling: ``Batch.step(nstep=frame_skip)`` of 64
  simulations of the env's model on random controls, restarted from the start keyframe
  every 100 steps, with no task logic, per-env resets or copies (``time_batch``);
* ``native 64 python``: the native N = 64 timing less its ``Batch.step`` calls, the task
  logic, resets and copies alone: its ceiling had its physics cost nothing; and ``native
  64 bound``: that Python plus ``batch 64``'s physics, what the native env would reach
  with its physics as fast as the batch runs alone (``_python_and_bound``, round by round):
  an estimate, which ``native 64`` beats where its own physics ran faster than ``batch 64``;
* ``sync 16``, ``async 16``: Gymnasium's ``SyncVectorEnv`` and ``AsyncVectorEnv`` of 16
  single envs;
* ``ppo dummy``, ``ppo native``: PPO end to end (rollouts and updates) with the env's yml
  block, on SB3's ``DummyVecEnv`` (today's path) and on the native vector env, for
  ``--ppo-steps`` steps; and ``ppo native 64``: the same on 64 sub-envs with the block's
  rollout size (``n_steps`` = block ``n_envs * n_steps / 64``);
* ``ppo residual``: PPO end to end with the shipped PPO residual's recipe (its first
  seed's ``config.yml``: block, residual scale, action repeat) on the vector env that
  ``python -m train`` picks for it, and ``ppo residual 16``: the same on 16 native sub-envs
  with the recipe's rollout size. With an action repeat K, each agent step is K env steps
  and the figure counts env steps;
* for each PPO figure, the share of its time in PPO's update (``PPO.train``), and the env
  steps/s it would reach were its rollouts free (its rate over that share): how far a
  faster env could take that recipe, in a table of its own; and each PPO figure against
  ``ppo dummy``, in ``--ppo-repeats`` rounds that time every PPO figure in turn
  (``bench_ppo``): the median of the rounds' ratios, and their lowest and highest;
* ``residual 64``: the residual vector env (its baseline on the batch's arrays, else one
  per sub-env on a looped batch) at N = 64 with batched inference of a shipped residual
  policy (or a fresh PPO policy);

and, per task, the seconds of ``python -m eval``'s 20 episodes of each shipped learned
policy against the baseline's (``--eval-episodes``), and the same per env step: a policy
that falls less plays longer episodes (``time_eval``, ``per_step_ratio``).

``--rllib`` adds PPO end to end on Ray RLlib (``train/rllib.py``) with 1 and 2 env runners
against SB3's PPO on the native vector env, in the same run (needs the ``rllib`` extra).
"""

from __future__ import annotations

import argparse
import functools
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


def _rounds(timers: dict, repeats: int) -> dict[str, list[float]]:
    """Each timer's seconds per step (a timer is a function that returns them) in each of
    ``repeats`` rounds, each round running every timer once, in order. The speed of this
    machine drifts by tens of percent over minutes, so the figures of one row are timed
    side by side, and their ratios hold better than the figures do."""
    seconds: dict[str, list[float]] = {name: [] for name in timers}
    for _ in range(repeats):
        for name, timer in timers.items():
            seconds[name].append(timer())
    return seconds


def _round_ratios(rounds: dict[str, list[float]], base: str = "raw") -> dict[str, list[float]]:
    """Each figure's ratio to ``base`` (steps/s over ``base``'s steps/s) within each round,
    in the order of the rounds."""
    return {name: (np.asarray(rounds[base]) / np.asarray(s)).tolist()
            for name, s in rounds.items() if name != base}


def _ratios(rounds: dict[str, list[float]], base: str = "raw") -> dict[str, float]:
    """Each figure's ratio to ``base``, the median over the rounds of the ratio within each
    round (``_round_ratios``). The ratio of two best figures pairs timings minutes apart;
    within a round the two ran one after the other, and the median leaves out a round that
    a burst of other load hit. Many short rounds (a small ``--steps``, a large
    ``--repeats``) keep the two of a pair closest in time."""
    return {name: float(np.median(r)) for name, r in _round_ratios(rounds, base).items()}


def _figures(rounds: dict[str, list[float]], base: str = "raw"
             ) -> dict[str, float | list[float]]:
    """The figures of a ``_rounds`` record: each timer's steps/s, the best of its rounds,
    and, where the record has a ``base`` timer (``raw`` by default), each other one's
    ``_ratios`` to it under ``"<name>/<base>"`` and the ratio of every round under
    ``"<name>/<base> rounds"`` (their spread is this machine's noise on the ratio)."""
    out = {name: 1.0 / min(s) for name, s in rounds.items()}
    if base in rounds:
        out.update({f"{name}/{base}": r for name, r in _ratios(rounds, base).items()})
        out.update({f"{name}/{base} rounds": r
                    for name, r in _round_ratios(rounds, base).items()})
    return out


def _spread(row: dict, name: str) -> str:
    """``"lowest-highest"`` of a figure's per-round ratios to raw (``_figures``), or ``"-"``."""
    r = row.get(f"{name}/raw rounds")
    return f"{min(r):.2f}-{max(r):.2f}" if r else "-"


def _random_actions(env, steps: int) -> np.ndarray:
    """The ``(steps, nu)`` random actions in [-1, 1] that the single-env figures replay
    (seeded, so the vector table's raw limit replays the single-env table's)."""
    rng = np.random.default_rng(0)
    return rng.uniform(-1, 1, size=(steps, env.unwrapped.model.nu)).astype(np.float32)


def time_raw(env, actions, resets=frozenset()) -> float:
    """Seconds per ``mj_step(nstep=frame_skip)``, resetting the env at the step indices in
    ``resets`` (where the env's own episodes ended) so both visit the same kind of states."""
    env.reset(seed=0)
    return _raw_steps(env, actions, resets, 0, len(actions)) / len(actions)


def _raw_steps(env, actions, resets, start: int, stop: int) -> float:
    """Seconds of the raw limit's steps ``start`` to ``stop`` of ``actions`` (``time_raw``),
    from the env's state now."""
    u = env.unwrapped
    model, data, n = u.model, u.data, u.frame_skip
    t = time.perf_counter()
    for i in range(start, stop):
        data.ctrl[:] = actions[i]
        mujoco.mj_step(model, data, nstep=n)
        if i in resets:
            env.reset()
    return time.perf_counter() - t


def _paired(first, second, chunks: int) -> tuple[float, float]:
    """The total seconds of two timings run in turn, chunk by chunk: ``first(k)`` and then
    ``second(k)`` run chunk ``k`` and return its seconds. Chunks of a few milliseconds put
    the two in the same moments of this machine's drift, which a timing of each after the
    other (``_rounds``) does not."""
    a = b = 0.0
    for k in range(chunks):
        a += first(k)
        b += second(k)
    return a, b


def time_paired(env_id: str, steps: int, n: int = 64, chunk: int = 4) -> tuple[float, float]:
    """Seconds per step of the raw limit and of the native vector env at N = ``n``, timed
    in turn (``_paired``) in chunks of ``chunk`` vector steps and the ``chunk * n`` raw steps
    of the same length: ``(raw, native)``, each over about ``steps`` steps. The raw limit
    replays ``time_raw``'s actions and resets, and the vector env ``time_vector``'s."""
    env, venv = gym.make(env_id), gym.make_vec(env_id, num_envs=n)
    vector_actions = _vector_actions(venv, steps)
    rows = len(vector_actions)
    actions = _random_actions(env, rows * n)
    resets: set[int] = set()
    time_steps(env.unwrapped, actions, resets=resets)
    env.reset(seed=0)
    venv.reset(seed=0)

    def raw(k):
        return _raw_steps(env, actions, resets, k * chunk * n, min(rows, (k + 1) * chunk) * n)

    def native(k):
        t = time.perf_counter()
        for a in vector_actions[k * chunk:(k + 1) * chunk]:
            venv.step(a)
        return time.perf_counter() - t

    seconds = _paired(raw, native, -(-rows // chunk))
    env.close()
    venv.close()
    return seconds[0] / (rows * n), seconds[1] / (rows * n)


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
    env = gym.make(env_id)
    u = env.unwrapped
    actions = _random_actions(env, steps)
    out = {"frame_skip": u.frame_skip, "timestep": u.model.opt.timestep}
    resets: set[int] = set()
    timers = {"env": lambda: time_steps(u, actions, resets=resets),  # first: it fills resets
              "raw": lambda: time_raw(env, actions, resets),
              "gym.make": lambda: time_steps(env, actions)}
    if task(env_id).baseline is not None:  # a task without a baseline has neither figure
        controller = task(env_id).make_baseline(u)
        timers["baseline"] = lambda: time_steps(u, actions, lambda e, o: controller.act(e))
    out.update(_figures(_rounds(timers, repeats)))
    if task(env_id).baseline is not None and with_policy:
        out["residual"] = 1.0 / _best(lambda: time_residual(env_id, actions), repeats)
    env.close()
    return out


def time_residual(env_id: str, actions) -> float:
    from hopper_envs.train.policies import load_policy, make_env, shipped_runs, run_folders

    runs = [r for f in shipped_runs(env_id) for r in run_folders(f)[:1]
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
           **_figures(_rounds({"raw": raw, "env": lambda: time_steps(u, actions)}, repeats))}
    env.close()
    return out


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
    """Seconds per env step (sub-env steps) of a Gymnasium vector env on random actions.
    With a list ``physics`` (a native vector env only), the seconds per env step spent
    in its ``Batch.step`` calls, the physics, are appended to it."""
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
    """Seconds per sub-env step of the physics alone: ``n`` simulations of the env's model
    in one ``mujoco.batch`` (one thread per core), ``Batch.step(nstep=frame_skip)`` on
    random controls, restarted from the start keyframe every 100 steps (about the length
    of a random-action episode)."""
    import os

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


def time_ppo(env_id: str, vec: str, steps: int, n_envs: int | None = None,
             config: dict | None = None, split: dict | None = None) -> float:
    """Seconds per env step of PPO learning ``steps`` env steps with the env's yml block
    (or ``config``, a run's ``config.yml``: with ``residual_scale``, a residual run, and
    with ``action_repeat``, each action held for that many env steps) on ``--vec vec``
    (``n_envs`` sub-envs with the same rollout size, when given). A dict ``split`` gets
    ``"update"``: the share of that time in PPO's update (``PPO.train``), the rest being
    the rollouts (``_update_share``)."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    from hopper_envs.train import policies
    from hopper_envs.train.train import _expression, algo_arguments, load_hyperparams
    from hopper_envs.train.vec_env import make_venv

    torch.set_num_threads(1)
    config = dict(config or load_hyperparams("ppo", env_id))
    if n_envs is not None:
        rollout = config["n_envs"] * config["n_steps"]
        config["n_envs"], config["n_steps"] = n_envs, max(1, rollout // n_envs)
    env_kwargs = config.get("env_kwargs") or {}
    residual = "residual_scale" in config
    scale = float(config.get("residual_scale", 0.0))
    repeat = int(config.get("action_repeat", 1))

    env_fn = functools.partial(policies.make_env, env_id, env_kwargs, residual, scale, repeat)
    venv = make_venv(vec, env_id, config["n_envs"], 0, env_fn, env_kwargs, residual, scale,
                     repeat)
    if config.get("normalize"):
        venv = VecNormalize(venv, **_expression(config["normalize"]))
    kwargs = algo_arguments(config)
    model = PPO(config["policy"], venv, seed=0, device="cpu",
                policy_kwargs=_expression(config.get("policy_kwargs", "dict()")), **kwargs)
    rollout = config["n_envs"] * config["n_steps"]  # agent steps
    total = max(rollout, steps // repeat // rollout * rollout)
    updating = _TimedMethod(model, "train")
    t = time.perf_counter()
    model.learn(total_timesteps=total)
    elapsed = time.perf_counter() - t
    venv.close()
    if split is not None:
        split["update"] = updating.seconds / elapsed
    return elapsed / (total * repeat)


class _TimedMethod:
    """Replaces ``owner.<name>`` with a call that adds its seconds to ``seconds`` (an
    instance attribute, which method lookup finds before the class's method)."""

    def __init__(self, owner, name: str):
        self._method, self.seconds = getattr(owner, name), 0.0
        setattr(owner, name, self)

    def __call__(self, *args, **kwargs):
        t = time.perf_counter()
        try:
            return self._method(*args, **kwargs)
        finally:
            self.seconds += time.perf_counter() - t


def _to_dummy(row: dict, name: str) -> str:
    """``"<ratio> (<lowest>-<highest>)"`` of a PPO figure against ``ppo dummy``
    (``bench_ppo``), or ``"-"``."""
    rounds = row.get(f"{name}/ppo dummy rounds")
    if not rounds:
        return "-"
    return f"{row[f'{name}/ppo dummy']:.2f} ({min(rounds):.2f}-{max(rounds):.2f})"


def _update_share(row: dict, name: str) -> str:
    """``"<share> (<ceiling>)"`` of a PPO figure: the share of its time in PPO's update, and
    the env steps/s it would reach were its rollouts free (its rate over that share), or
    ``"-"``."""
    share = row.get(f"{name} update share")
    if not share:
        return "-"
    return f"{share:.0%} ({row[name] / share:,.0f})"


def shipped_residual_runs(env_id: str, algo: str | None = None) -> list:
    """The run folders of the env's shipped residuals (of ``algo``, when given), one per
    shipped policy: its first training seed's."""
    from hopper_envs.train.policies import run_folders, shipped_runs

    runs = []
    for run in (r for f in shipped_runs(env_id) for r in run_folders(f)[:1]):
        meta = json.loads((run / "run.json").read_text())
        if meta["residual"] and algo in (None, meta.get("algo")):
            runs.append(run)
    return runs


def shipped_residual_config(env_id: str) -> dict | None:
    """The ``config.yml`` of the env's shipped PPO residual (its first training seed), or
    None where none is shipped."""
    import yaml

    runs = shipped_residual_runs(env_id, "ppo")
    return yaml.safe_load((runs[0] / "config.yml").read_text()) if runs else None


def time_residual_vector(env_id: str, steps: int, n: int = 64) -> float:
    """Seconds per env step of the residual vector env at ``n`` sub-envs with batched
    inference (a shipped residual policy, else a fresh PPO policy)."""
    from hopper_envs.train.policies import LearnedPolicy, make_vector_env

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


def time_eval(env_id: str, episodes: int) -> dict[str, dict[str, float]]:
    """Seconds of ``python -m eval``'s ``episodes`` episodes of the baseline and of every
    shipped learned policy (its first training seed), and the env steps they took, by
    policy name: ``{"seconds": s, "env_steps": n}``. A policy whose episodes last longer
    (one that falls less) takes more time for the same episodes: ``per_step_ratio``
    compares the time per env step."""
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


def bench_vector(env_id: str, raw: float, steps: int, repeats: int, ppo_steps: int,
                 ppo: bool, ppo_repeats: int = 1) -> dict:
    from gymnasium.vector import AsyncVectorEnv, SyncVectorEnv

    # the raw limit again, timed in turn with the native vector env and the batch (the
    # single-env table's raw was timed minutes before)
    env = gym.make(env_id)
    actions = _random_actions(env, steps)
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
    rounds = _rounds(timers, repeats)
    rounds["native 64 physics"] = physics  # one per round, from the native 64 timer
    rounds.update(_python_and_bound(rounds))
    out = {"raw single env table": raw, **_figures(rounds)}
    paired = [time_paired(env_id, steps) for _ in range(repeats)]  # (raw, native) seconds
    out["native 64 paired"] = 1.0 / min(native for _, native in paired)
    out["native 64 paired/raw rounds"] = [r / native for r, native in paired]
    out["native 64 paired/raw"] = float(np.median(out["native 64 paired/raw rounds"]))
    env.close()
    for name, cls in (("sync 16", SyncVectorEnv), ("async 16", AsyncVectorEnv)):
        venv = cls([lambda: gym.make(env_id)] * 16)
        out[name] = 1.0 / _best(lambda: time_vector(venv, steps), repeats)
        venv.close()
    if ppo and task(env_id).baseline is not None:
        out["residual 64"] = 1.0 / time_residual_vector(env_id, steps)
    if ppo:
        out.update(bench_ppo(env_id, ppo_steps, ppo_repeats))
    return out


def _python_and_bound(rounds: dict[str, list[float]]) -> dict[str, list[float]]:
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


def bench_ppo(env_id: str, steps: int, repeats: int = 1) -> dict:
    """The PPO figures of the vector table (``time_ppo``), in ``repeats`` rounds that time
    each in turn: each figure's best round, the share of its time in PPO's update (its
    rounds' median) and its ratio to ``ppo dummy`` (the median of the rounds' ratios, under
    ``"<figure>/ppo dummy"``; each round's under ``"<figure>/ppo dummy rounds"``)."""
    from hopper_envs.train.vec_env import default_vec

    shares: dict[str, list[float]] = {}

    def timer(name, *args, **kwargs):
        def run():
            split: dict = {}
            seconds = time_ppo(env_id, *args, split=split, **kwargs)
            shares.setdefault(name, []).append(split["update"])
            return seconds
        return run

    timers = {"ppo dummy": timer("ppo dummy", "dummy", steps),
              "ppo native": timer("ppo native", "native", steps),
              "ppo native 64": timer("ppo native 64", "native", steps, n_envs=64)}
    recipe = shipped_residual_config(env_id)
    if recipe is not None:
        timers["ppo residual"] = timer("ppo residual", default_vec(env_id, recipe["n_envs"]),
                                       steps, config=recipe)
        timers["ppo residual 16"] = timer("ppo residual 16", "native", steps, n_envs=16,
                                          config=recipe)
    out = _figures(_rounds(timers, repeats), base="ppo dummy")
    out.update({f"{name} update share": float(np.median(s)) for name, s in shares.items()})
    return out


def bench_rllib(env_ids, steps: int) -> dict:
    """PPO env steps/s: SB3 on the native vector env (the env's ppo.yml block) and RLlib
    with 1 and 2 env runners (its rllib_ppo.yml block), each for ``steps`` steps, in one
    local Ray cluster."""
    from hopper_envs.train import rllib

    out = {}
    for env_id in env_ids:
        out[env_id] = {"sb3 native": 1.0 / time_ppo(env_id, "native", steps)}
        for runners in (1, 2):
            out[env_id][f"rllib {runners}"] = 1.0 / rllib.time_ppo(env_id, runners, steps)
    columns = ("sb3 native", "rllib 1", "rllib 2")
    print("\n| env (PPO, env steps/s) | SB3, native vector env | RLlib, 1 env runner | "
          "RLlib, 2 env runners |\n|---|---|---|---|")
    for env_id, r in out.items():
        print(f"| {env_id.split('/')[-1]} | " + " | ".join(f"{r[c]:,.0f}" for c in columns)
              + " |")
    return out


def _ratio_to_raw(row: dict, name: str) -> float:
    """A figure's ratio to raw in a table row: its rounds' median (``_figures``) where it
    was timed in the rounds, else against the row's best raw."""
    return row.get(f"{name}/raw", row[name] / row["raw"])


def main(argv=None) -> int:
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
    args = p.parse_args(argv)
    if args.steps < 10 or args.repeats < 1 or args.ppo_repeats < 1:
        p.error("--steps must be >= 10, and --repeats and --ppo-repeats >= 1")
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
                r[f"{k}/raw"] = _ratio_to_raw(r, k)
        cells = [f"{r[k]:,.0f} ({_ratio_to_raw(r, k):.3f})" if k in r else "-"
                 for k in columns]
        print(f"| {env_id.split('/')[-1]} | {r['frame_skip']} x {r['timestep'] * 1e3:g} ms | "
              + " | ".join(cells) + " |")
    vector = {}
    if args.vector:
        for env_id in args.env or hopper_envs.ENV_IDS:
            if task(env_id).vector_entry_point:
                vector[env_id] = bench_vector(env_id, results[env_id]["raw"], args.steps,
                                              args.repeats, args.ppo_steps, args.policy,
                                              args.ppo_repeats)
    if vector:
        columns = ("native 1", "native 16", "native 64", "native 64 paired",
                   "native 64 physics", "batch 64", "native 64 python", "native 64 bound",
                   "sync 16", "async 16",
                   "residual 64", "ppo dummy", "ppo native", "ppo native 64",
                   "ppo residual", "ppo residual 16")
        print("\n| env (vector) | " + " | ".join(f"{c} (steps/s, x raw)" for c in columns)
              + " |")
        print("|---|" + "---|" * len(columns))
        for env_id, r in vector.items():
            cells = [f"{r[k]:,.0f} ({_ratio_to_raw(r, k):.2f})" if k in r else "-"
                     for k in columns]
            print(f"| {env_id.split('/')[-1]} | " + " | ".join(cells) + " |")
        spread = ("native 16", "native 64", "native 64 paired", "native 64 physics",
                  "batch 64", "native 64 python", "native 64 bound")
        print("\nx raw, lowest-highest over the rounds (the table gives their median):\n\n"
              "| env (vector) | " + " | ".join(spread) + " |\n|---|" + "---|" * len(spread))
        for env_id, r in vector.items():
            print(f"| {env_id.split('/')[-1]} | "
                  + " | ".join(_spread(r, k) for k in spread) + " |")
        ppo_columns = ("ppo dummy", "ppo native", "ppo native 64", "ppo residual",
                       "ppo residual 16")
        if any(f"{k} update share" in r for r in vector.values() for k in ppo_columns):
            print("\nPPO's update (PPO.train) as a share of its time, and in brackets the env "
                  "steps/s were the rollouts free:\n\n| env (vector) | "
                  + " | ".join(ppo_columns) + " |\n|---|" + "---|" * len(ppo_columns))
            for env_id, r in vector.items():
                print(f"| {env_id.split('/')[-1]} | "
                      + " | ".join(_update_share(r, k) for k in ppo_columns) + " |")
            print(f"\nPPO against `ppo dummy`, the median of {args.ppo_repeats} round(s)' "
                  "ratios (lowest-highest):\n\n| env (vector) | "
                  + " | ".join(ppo_columns[1:]) + " |\n|---|" + "---|" * len(ppo_columns[1:]))
            for env_id, r in vector.items():
                print(f"| {env_id.split('/')[-1]} | "
                      + " | ".join(_to_dummy(r, k) for k in ppo_columns[1:]) + " |")
        results["vector"] = vector
    if args.vector and args.policy and args.eval_episodes > 0:
        timings = {env_id: time_eval(env_id, args.eval_episodes)
                   for env_id in args.env or hopper_envs.ENV_IDS}
        print(f"\n| env | policy | eval: {args.eval_episodes} episodes (s) | / baseline | "
              "env steps | per step / baseline |\n|---|---|---|---|---|---|")
        for env_id, t in timings.items():
            for name, timed in t.items():
                base = "baseline" in t
                ratio = f"{timed['seconds'] / t['baseline']['seconds']:.2f}" if base else "-"
                step_ratio = f"{per_step_ratio(t, name):.2f}" if base else "-"
                print(f"| {env_id.split('/')[-1]} | {name} | {timed['seconds']:.1f} | {ratio} "
                      f"| {timed['env_steps']:,} | {step_ratio} |")
        results["eval_seconds"] = {env_id: {name: timed["seconds"] for name, timed in t.items()}
                                   for env_id, t in timings.items()}
        results["eval_env_steps"] = {env_id: {name: timed["env_steps"]
                                              for name, timed in t.items()}
                                     for env_id, t in timings.items()}
    if args.rllib:
        results["rllib"] = bench_rllib(args.env or hopper_envs.ENV_IDS, args.ppo_steps)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)
    print(f"(best of {args.repeats} rounds x {args.steps} steps, x raw the median of the rounds' "
          f"ratios; residual: {args.steps // 4} steps)",
          file=sys.stderr)
    return 0
