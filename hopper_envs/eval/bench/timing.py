"""Timing primitives of the benchmark: rounds that time every figure of a row in turn, the
figures and ratios drawn from them, and the step loops that the env figures share.

This machine's speed drifts by tens of percent over minutes, so the figures of one row are
timed side by side, round after round (``time_rounds``), or chunk by chunk in the same
moments (``time_in_turn``), and their ratios hold better than the figures do."""

from __future__ import annotations

import time

import mujoco
import numpy as np


def best_of(fn, repeats: int) -> float:
    """The least of ``repeats`` calls of ``fn`` (a timer: it returns seconds)."""
    best = float("inf")
    for _ in range(repeats):
        best = min(best, fn())
    return best


def time_rounds(timers: dict, repeats: int) -> dict[str, list[float]]:
    """Each timer's seconds per step (a timer is a function that returns them) in each of
    ``repeats`` rounds, each round running every timer once, in order. The speed of this
    machine drifts by tens of percent over minutes, so the figures of one row are timed
    side by side, and their ratios hold better than the figures do."""
    seconds: dict[str, list[float]] = {name: [] for name in timers}
    for _ in range(repeats):
        for name, timer in timers.items():
            seconds[name].append(timer())
    return seconds


def round_ratios(rounds: dict[str, list[float]], base: str = "raw") -> dict[str, list[float]]:
    """Each figure's ratio to ``base`` (steps/s over ``base``'s steps/s) within each round,
    in the order of the rounds."""
    return {name: (np.asarray(rounds[base]) / np.asarray(s)).tolist()
            for name, s in rounds.items() if name != base}


def median_ratios(rounds: dict[str, list[float]], base: str = "raw") -> dict[str, float]:
    """Each figure's ratio to ``base``, the median over the rounds of the ratio within each
    round (``round_ratios``). The ratio of two best figures pairs timings minutes apart;
    within a round the two ran one after the other, and the median leaves out a round that
    a burst of other load hit. Many short rounds (a small ``--steps``, a large
    ``--repeats``) keep the two of a pair closest in time."""
    return {name: float(np.median(r)) for name, r in round_ratios(rounds, base).items()}


def figures_of(rounds: dict[str, list[float]], base: str = "raw"
               ) -> dict[str, float | list[float]]:
    """The figures of a ``time_rounds`` record.

    * ``"<name>"``: each timer's steps/s, the best of its rounds (the best of ``--repeats``
      timings of ``--steps`` steps);
    * ``"<name>/<base>"``, where the record has a ``base`` timer (``raw`` by default): each
      other one's ratio to it (``x raw`` in the tables), the median over the rounds of the
      ratio within each round (``median_ratios``);
    * ``"<name>/<base> rounds"``: the ratio of every round, in order (their spread is this
      machine's noise on the ratio)."""
    out = {name: 1.0 / min(s) for name, s in rounds.items()}
    if base in rounds:
        out.update({f"{name}/{base}": r for name, r in median_ratios(rounds, base).items()})
        out.update({f"{name}/{base} rounds": r
                    for name, r in round_ratios(rounds, base).items()})
    return out


def time_in_turn(first, second, chunks: int) -> tuple[float, float]:
    """The total seconds of two timings run in turn, chunk by chunk: ``first(k)`` and then
    ``second(k)`` run chunk ``k`` and return its seconds. Chunks of a few milliseconds put
    the two in the same moments of this machine's drift, which a timing of each after the
    other (``time_rounds``) does not."""
    a = b = 0.0
    for k in range(chunks):
        a += first(k)
        b += second(k)
    return a, b


def random_actions(env, steps: int) -> np.ndarray:
    """The ``(steps, nu)`` random actions in [-1, 1] that the single-env figures replay
    (seeded, so the vector table's raw limit replays the single-env table's)."""
    rng = np.random.default_rng(0)
    return rng.uniform(-1, 1, size=(steps, env.unwrapped.model.nu)).astype(np.float32)


def time_steps(env, actions, act=None, resets=None) -> float:
    """Seconds per step of ``env.step`` on the pre-drawn ``actions``, from ``reset(seed=0)``
    and resetting where an episode ends; ``act(env, obs)`` replaces the pre-drawn action
    when given. The indices of steps that ended an episode are added to ``resets`` when
    given (``time_raw`` resets there)."""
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


def time_raw(env, actions, resets=frozenset()) -> float:
    """``raw``: the MuJoCo limit for the env's model, in seconds per control step.

    ``mj_step(model, data, nstep=frame_skip)`` with the control set to each of ``actions``:
    the same physics steps per control step as the env, on the same actions, and reset at
    the step indices in ``resets``, where the env's own episodes ended (``time_steps``), so
    both visit the same kind of states (a fallen robot costs MuJoCo more contacts)."""
    env.reset(seed=0)
    return raw_steps(env, actions, resets, 0, len(actions)) / len(actions)


def raw_steps(env, actions, resets, start: int, stop: int) -> float:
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


class TimedMethod:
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
