"""The observation side of realism: noise, bias (with its random walk) and latency on the
measured fields of an observation, per sub-env.

``SensorModel`` is compiled once per env from a ``Realism``, the task's observation layout
and its ``sensor_classes``: per-entry arrays of what each entry suffers. ``reset(rng)``
draws an episode's ``SensorState`` (biases, then latencies), and ``measure(state, true,
rng)`` turns the true observation into the measured one, in Isaac Lab's order: noise,
then bias (advanced by its walk), then the delay (a ring buffer of the corrupted
observations, read ``lag`` control steps back). Every draw comes from the generator
passed in, the env's ``np_random``, in a fixed order: a sub-env of a native vector env
draws exactly what its single env draws.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from hopper_envs.realism.config import SENSOR_CLASSES, Realism, RealismError, Sensor


@dataclasses.dataclass
class SensorState:
    """One episode's sensor state.

    Attributes:
        bias: each entry's bias now (its draw at reset plus its walk), in its unit.
        lags: each delayed entry's latency now, in control steps.
        ring: the latest corrupted observations, ``(depth, dim)``, row ``head`` newest.
        head: the ring's newest row.
    """

    bias: np.ndarray
    lags: np.ndarray
    ring: np.ndarray
    head: int = 0


class SensorModel:
    """The sensors of one env (see the module docstring).

    Args:
        realism: the env's ``Realism``.
        layout: the task's ``ObservationLayout``.
        sensor_classes: observation field -> sensor class (``SENSOR_CLASSES``) of the
            task's measured fields; the others are exact.
        dt: the control step, s.
        episode_seconds: the episode's length, s (no latency may reach it); None: unchecked.

    Raises:
        RealismError: ``realism.sensors`` names a field or class that is neither the
            layout's measured field nor a sensor class; a latency reaches the episode's end.
    """

    def __init__(self, realism: Realism, layout, sensor_classes: dict[str, str], dt: float,
                 episode_seconds: float | None = None):
        unknown = sorted(set(realism.sensors) - set(SENSOR_CLASSES) - set(sensor_classes))
        if unknown:
            raise RealismError(
                f"realism.sensors: unknown key(s) {unknown}; valid: the sensor classes "
                f"{sorted(SENSOR_CLASSES)} or this task's measured fields "
                f"{sorted(sensor_classes)}")
        n = len(layout)
        level = realism.noise_level
        self.dim = n
        mean, std, low, high = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
        gaussian, uniform, scale = (np.zeros(n, dtype=bool) for _ in range(3))
        bias, walk = np.zeros(n), np.zeros(n)
        min_lag, max_lag = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64)
        hold = np.ones(n)
        for name, cls in sensor_classes.items():
            sensor = realism.sensors.get(name, realism.sensors.get(cls))
            if sensor is None:
                continue
            ids = list(layout.indices(name))
            noise = sensor.noise
            if noise.enabled and level > 0:
                if noise.distribution == "gaussian":
                    gaussian[ids], mean[ids], std[ids] = True, noise.mean * level, \
                        noise.std * level
                else:
                    uniform[ids], low[ids], high[ids] = True, noise.n_min * level, \
                        noise.n_max * level
                scale[ids] = noise.operation == "scale"
            bias[ids] = sensor.bias * level
            walk[ids] = sensor.bias_walk * level * math.sqrt(dt)
            lo, hi = (round(sensor.delay.min_delay / dt), round(sensor.delay.max_delay / dt))
            if episode_seconds is not None and sensor.delay.max_delay >= episode_seconds:
                raise RealismError(
                    f"realism.sensors[{name!r} or {cls!r}].delay.max_delay="
                    f"{sensor.delay.max_delay} s reaches the episode's end "
                    f"({episode_seconds} s)")
            min_lag[ids], max_lag[ids], hold[ids] = lo, hi, sensor.delay.delay_hold_prob
        self._gaussian, self._uniform = np.flatnonzero(gaussian), np.flatnonzero(uniform)
        self._mean, self._std = mean[self._gaussian], std[self._gaussian]
        self._low, self._high = low[self._uniform], high[self._uniform]
        self._scale = scale
        self._any_scale = bool(scale.any())
        self._biased = np.flatnonzero(bias > 0)
        self._bias_half = bias[self._biased]
        self._walking = np.flatnonzero(walk > 0)
        self._walk_std = walk[self._walking]
        self._delayed = np.flatnonzero(max_lag > 0)
        self._min_lag, self._max_lag = min_lag[self._delayed], max_lag[self._delayed]
        self._redraw = self._delayed[hold[self._delayed] < 1.0]
        self._hold = hold[self._redraw]
        self.depth = int(max_lag.max(initial=0)) + 1
        self._columns = np.arange(n)
        self.enabled = bool(len(self._gaussian) or len(self._uniform) or len(self._biased)
                            or len(self._walking) or len(self._delayed))

    def reset(self, rng: np.random.Generator) -> SensorState:
        """An episode's sensor state: the biases drawn (uniform in +-bias), then the
        latencies (uniform integers in [min, max] control steps)."""
        bias = np.zeros(self.dim)
        if len(self._biased):
            bias[self._biased] = rng.uniform(-self._bias_half, self._bias_half)
        lags = np.zeros(self.dim, dtype=np.int64)
        if len(self._delayed):
            lags[self._delayed] = rng.integers(self._min_lag, self._max_lag + 1)
        return SensorState(bias=bias, lags=lags, ring=np.zeros((self.depth, self.dim)))

    def measure(self, state: SensorState, true: np.ndarray, rng: np.random.Generator,
                first: bool = False) -> np.ndarray:
        """The measured observation from the ``true`` one (a new array); ``first``: the
        episode's first (after ``reset``: the bias does not walk, and the delay line fills
        with it)."""
        if not first and len(self._walking):
            state.bias[self._walking] += rng.normal(0.0, self._walk_std)
        noise = np.zeros(self.dim)
        if len(self._gaussian):
            noise[self._gaussian] = rng.normal(self._mean, self._std)
        if len(self._uniform):
            noise[self._uniform] = rng.uniform(self._low, self._high)
        value = true + noise
        if self._any_scale:
            value = np.where(self._scale, true * (1.0 + noise), value)
        value += state.bias
        if self.depth == 1:
            return value
        if first:
            state.ring[:] = value
            state.head = 0
        else:
            state.head = (state.head + 1) % self.depth
            state.ring[state.head] = value
            if len(self._redraw):
                again = rng.random(len(self._redraw)) >= self._hold
                if again.any():
                    ids = self._redraw[again]
                    positions = np.searchsorted(self._delayed, ids)
                    state.lags[ids] = rng.integers(self._min_lag[positions],
                                                   self._max_lag[positions] + 1)
        rows = (state.head - state.lags) % self.depth
        return state.ring[rows, self._columns]

    def draw_names(self, layout) -> set[str]:
        """The names of the draws ``info`` reports: ``bias_<entry>``, ``delay_<entry>``."""
        return ({f"bias_{layout.names[i]}" for i in np.union1d(self._biased, self._walking)}
                | {f"delay_{layout.names[i]}" for i in self._delayed})

    def check_fixed(self, fixed: dict[str, float], dt: float) -> None:
        """``RealismError`` for a fixed ``delay_<entry>`` beyond the delay line
        (``depth - 1`` control steps)."""
        longest = (self.depth - 1) * dt
        for key, value in fixed.items():
            if key.startswith("delay_") and round(value / dt, 9) > round(longest / dt, 9):
                raise RealismError(f"reset options: realism[{key!r}]={value} is beyond the "
                                   f"longest delay this realism allows ({longest} s)")

    def fix(self, state: SensorState, fixed: dict[str, float], layout, dt: float) -> SensorState:
        """``state`` with the draws ``fixed`` names (``info``'s names) in place of its own
        (``check_fixed`` checked them); a fixed delay is rounded to control steps."""
        for key, value in fixed.items():
            kind, _, entry = key.partition("_")
            if kind == "bias" and entry in layout.index:
                state.bias[layout.index[entry]] = float(value)
            elif kind == "delay" and entry in layout.index:
                state.lags[layout.index[entry]] = round(float(value) / dt)
        return state

    def info(self, state: SensorState, layout, dt: float) -> dict[str, float]:
        """The episode's draws for ``info["realism"]``: ``bias_<entry>`` (now, in the
        entry's unit) and ``delay_<entry>`` (s) of each biased or delayed entry."""
        out = {f"bias_{layout.names[i]}": float(state.bias[i])
               for i in np.union1d(self._biased, self._walking)}
        out.update((f"delay_{layout.names[i]}", float(state.lags[i] * dt))
                   for i in self._delayed)
        return out


def check_sensor_classes(sensor_classes: dict[str, str], layout, owner: str) -> None:
    """A task's ``sensor_classes`` name only its layout's fields and known classes."""
    fields = {f.name for f in layout.fields}
    bad_fields = sorted(set(sensor_classes) - fields)
    bad_classes = sorted({c for c in sensor_classes.values()} - set(SENSOR_CLASSES))
    if bad_fields or bad_classes:
        raise RuntimeError(f"{owner}.sensor_classes: fields {bad_fields} not in the "
                           f"observation, classes {bad_classes} not in {sorted(SENSOR_CLASSES)}")


__all__ = ["Sensor", "SensorModel", "SensorState", "check_sensor_classes"]
