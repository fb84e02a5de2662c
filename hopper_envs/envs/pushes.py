"""Random horizontal pushes on a body through ``xfrc_applied``, drawn from the env's
``np_random``."""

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
