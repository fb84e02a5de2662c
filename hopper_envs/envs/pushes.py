"""Random horizontal pushes on a body through ``xfrc_applied``, drawn from the env's
``np_random``: ``PushSchedule`` in a single env, ``BatchPushes`` on a vector env's batch
view (each sub-env's own schedule, the forces written into the batch)."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np


@dataclass
class PushSchedule:
    """Pushes of a random magnitude and sign, each lasting ``duration`` s, separated by
    random intervals; ``force_range = (0, 0)`` disables them.

    Attributes:
        force_range: ``(low, high)`` of the force magnitude, N; the sign is random.
        duration: how long each push lasts, s.
        interval_range: ``(low, high)`` of the time from one push's start to the next, s
            (the first starts one interval after the reset).
    """

    force_range: tuple[float, float] = (0.0, 0.0)
    duration: float = 0.1
    interval_range: tuple[float, float] = (2.0, 4.0)
    next_start: float = np.inf
    end: float = -np.inf
    force: float = 0.0
    count: int = 0

    @property
    def enabled(self) -> bool:
        return self.force_range[1] > 0.0

    def reset(self, rng: np.random.Generator, time: float) -> None:
        self.count, self.force, self.end = 0, 0.0, -np.inf
        self.next_start = time + float(rng.uniform(*self.interval_range)) if self.enabled \
            else np.inf

    def update(self, rng: np.random.Generator, time: float, data: mujoco.MjData,
               body: int) -> None:
        """Set the force for the next control step (applied through ``xfrc_applied``)."""
        if time >= self.next_start:
            sign = 1.0 if rng.uniform() < 0.5 else -1.0
            self.force = sign * float(rng.uniform(*self.force_range))
            self.end = time + self.duration
            self.next_start = time + float(rng.uniform(*self.interval_range))
            self.count += 1
        elif time >= self.end:
            self.force = 0.0
        data.xfrc_applied[body, 0] = self.force


class BatchPushes:
    """A batch view's pushes: each sub-env's own ``PushSchedule`` (in its single env, on its
    generator), with the forces written into the batch's ``xfrc_applied``. Their times and
    forces are held as arrays (``refresh`` re-reads them after resets), so that a step
    advances only the schedules whose push starts or ends in it, exactly as each single
    env's ``PushSchedule.update`` would, and a step before the earliest such time (``_due``)
    changes nothing; ``force`` and ``count`` are their values as arrays."""

    def __init__(self, envs: list, time: np.ndarray, xfrc_applied: np.ndarray, body: int):
        self._envs, self._time, self._xfrc, self._body = envs, time, xfrc_applied, body
        self._enabled = envs[0]._pushes.enabled
        self.refresh()

    def refresh(self, ids: list[int] | None = None) -> None:
        """Re-read the schedules of the sub-envs ``ids`` (None: every sub-env's)."""
        if ids is not None:
            for i in ids:
                self._read(i)
                self._xfrc[i, self._body, 0] = self._force[i]
        else:
            schedules = [env._pushes for env in self._envs]
            self._next = np.array([p.next_start for p in schedules], dtype=float)
            self._end = np.array([p.end for p in schedules], dtype=float)
            self._force = np.array([p.force for p in schedules], dtype=float)
            self._count = np.array([p.count for p in schedules])
            self._xfrc[:, self._body, 0] = self._force
        self._set_due()

    def _read(self, i: int) -> None:
        """Copy sub-env ``i``'s schedule into the arrays."""
        pushes = self._envs[i]._pushes
        self._next[i], self._end[i] = pushes.next_start, pushes.end
        self._force[i], self._count[i] = pushes.force, pushes.count

    def _set_due(self) -> None:
        """The earliest time at which a schedule starts or ends a push: before it, a step
        changes no schedule and no force."""
        ending = self._end[self._force != 0.0]
        self._due = min(float(self._next.min()), float(ending.min()) if len(ending) else np.inf)

    def update(self) -> None:
        if not self._enabled:  # the forces stay 0
            return
        time = self._time
        if time.max() < self._due:  # no push starts or ends in this step
            return
        starts = time >= self._next
        ends = ~starts & (time >= self._end) & (self._force != 0.0)
        for i in np.flatnonzero(starts | ends):  # else the schedule does not change
            env = self._envs[i]
            pushes = env._pushes
            pushes.update(env.np_random, float(time[i]), env.data, self._body)
            self._read(i)
        self._xfrc[:, self._body, 0] = self._force
        self._set_due()

    @property
    def force(self) -> np.ndarray:
        return self._force.copy()

    @property
    def count(self) -> np.ndarray:
        return self._count.copy()
