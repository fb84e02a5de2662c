"""The realism configuration: what separates a simulated robot from a real one.

One frozen dataclass, ``Realism``, passed to any env as ``realism=`` (or a preset name,
``"ideal"`` or ``"hardware"``, or a mapping of its fields). Its parts, in the processing
order of Isaac Lab and mjlab (``docs/guides/realism.md``):

* **actions**: the normalised action is scaled to the actuator's command, delayed
  (``action_delay``: MuJoCo's native actuator ``delay``, at the physics step's resolution)
  and passed through the actuator model: a DC motor's torque-speed line and torque limit
  (``motors``: MuJoCo's ``<dcmotor>``), a motor strength drawn per episode
  (``motor_strength``) and, for position servos, drawn gains (``stiffness_scale``,
  ``damping_scale``);
* **observations**: each measured field (the task's ``sensor_classes``) is corrupted by
  noise and by a bias drawn at reset that may random-walk (``sensors``, scaled by
  ``noise_level``), then delayed (each field's ``Sensor.delay``, in control steps).

``Realism()`` (the preset ``"ideal"``) changes nothing: an env built with it gives today's
trajectories bit for bit. The names follow Isaac Lab's actuator and noise configurations
(``saturation_effort``, ``velocity_limit``, ``effort_limit``; ``min_delay``, ``max_delay``,
``delay_hold_prob``; ``gaussian(mean, std)``, ``uniform(n_min, n_max)`` with an
``operation``), so that their users recognise them.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

#: the sensor classes a task's ``sensor_classes`` assigns its measured fields to, with
#: what each stands for on the robot
SENSOR_CLASSES = {
    "imu_attitude": "body attitude from the IMU's estimator (rad)",
    "imu_rate": "body angular rate from the IMU's gyroscope (rad/s)",
    "encoder": "joint position from a joint encoder (rad or m)",
    "encoder_rate": "joint rate, differentiated from a joint encoder (rad/s or m/s)",
    "position_estimate": "a position from the state estimator (m)",
    "velocity_estimate": "a velocity from the state estimator (m/s)",
    "contact": "a foot contact switch (0/1)",
}


class RealismError(ValueError):
    """A bad realism argument (a ``ValueError``): the message names the argument and what
    is valid."""


def _number(name: str, value, *, low: float = 0.0, high: float = math.inf) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) and not hasattr(
            value, "__float__"):
        raise RealismError(f"{name} must be a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value) or not low <= value <= high:
        bounds = f">= {low}" if high == math.inf else f"in [{low}, {high}]"
        raise RealismError(f"{name} must be a finite number {bounds}, got {value!r}")
    return value


def _pair(name: str, value, *, low: float = 0.0) -> tuple[float, float]:
    try:
        first, second = value
    except (TypeError, ValueError):
        raise RealismError(f"{name} must be a pair (low, high), got {value!r}") from None
    first, second = _number(f"{name}[0]", first, low=low), _number(f"{name}[1]", second, low=low)
    if first > second:
        raise RealismError(f"{name}: low {first} > high {second}")
    return first, second


@dataclasses.dataclass(frozen=True)
class Delay:
    """A latency, drawn per episode uniformly in ``[min_delay, max_delay]`` seconds.

    Attributes:
        min_delay: the shortest latency, s.
        max_delay: the longest latency, s.
        delay_hold_prob: the probability that a step keeps the previous step's latency;
            else it is drawn again (1: one latency per episode). Observation delays only:
            an action delay is one per episode (MuJoCo's actuator ``delay``).
    """

    min_delay: float = 0.0
    max_delay: float = 0.0
    delay_hold_prob: float = 1.0

    def __post_init__(self):
        low = _number("min_delay", self.min_delay)
        high = _number("max_delay", self.max_delay)
        if low > high:
            raise RealismError(f"min_delay {low} > max_delay {high}")
        _number("delay_hold_prob", self.delay_hold_prob, high=1.0)

    @property
    def enabled(self) -> bool:
        return self.max_delay > 0.0


@dataclasses.dataclass(frozen=True)
class Noise:
    """Noise on one observation entry, drawn every step: ``gaussian(mean, std)`` or
    ``uniform(n_min, n_max)``, added to the value (``operation="add"``) or multiplying it
    by ``1 + noise`` (``"scale"``). Build it with ``Noise.gaussian`` or ``Noise.uniform``.
    """

    distribution: str = "gaussian"
    mean: float = 0.0
    std: float = 0.0
    n_min: float = 0.0
    n_max: float = 0.0
    operation: str = "add"

    def __post_init__(self):
        if self.distribution not in ("gaussian", "uniform"):
            raise RealismError(f"noise distribution must be 'gaussian' or 'uniform', got "
                               f"{self.distribution!r}")
        if self.operation not in ("add", "scale"):
            raise RealismError(f"noise operation must be 'add' or 'scale', got "
                               f"{self.operation!r}")
        _number("noise mean", self.mean, low=-math.inf)
        _number("noise std", self.std)
        low = _number("noise n_min", self.n_min, low=-math.inf)
        high = _number("noise n_max", self.n_max, low=-math.inf)
        if low > high:
            raise RealismError(f"noise n_min {low} > n_max {high}")

    @classmethod
    def gaussian(cls, std: float, mean: float = 0.0, operation: str = "add") -> "Noise":
        return cls("gaussian", mean=mean, std=std, operation=operation)

    @classmethod
    def uniform(cls, n_min: float, n_max: float, operation: str = "add") -> "Noise":
        return cls("uniform", n_min=n_min, n_max=n_max, operation=operation)

    @property
    def enabled(self) -> bool:
        if self.distribution == "gaussian":
            return self.std > 0.0 or self.mean != 0.0
        return self.n_min != 0.0 or self.n_max != 0.0


@dataclasses.dataclass(frozen=True)
class Sensor:
    """How one sensor class (or one observation field) departs from the true value.

    Attributes:
        noise: the per-step noise (``Noise``).
        bias: the half-width of a uniform bias drawn at reset and added, in the field's unit.
        bias_walk: the standard deviation of the bias's random walk, unit per sqrt(s): each
            control step adds gaussian noise of ``bias_walk * sqrt(dt)`` to the bias.
        delay: the observation latency (``Delay``), rounded to whole control steps.
    """

    noise: Noise = Noise()
    bias: float = 0.0
    bias_walk: float = 0.0
    delay: Delay = Delay()

    def __post_init__(self):
        _number("bias", self.bias)
        _number("bias_walk", self.bias_walk)
        if not isinstance(self.noise, Noise):
            raise RealismError(f"noise must be a Noise, got {self.noise!r}")
        if not isinstance(self.delay, Delay):
            raise RealismError(f"delay must be a Delay, got {self.delay!r}")

    @property
    def enabled(self) -> bool:
        return (self.noise.enabled or self.bias > 0.0 or self.bias_walk > 0.0
                or self.delay.enabled)


@dataclasses.dataclass(frozen=True)
class DCMotor:
    """A voltage-driven DC motor on one torque actuator (MuJoCo's ``<dcmotor>``): the torque
    is ``saturation_effort * (u - omega / velocity_limit)`` for the command ``u`` (the
    normalised action, scaled as the ideal motor's), clipped to ``effort_limit``.

    Attributes:
        velocity_limit: the no-load speed at full command, rad/s (m/s for a slide).
        saturation_effort: the stall torque at full command, N m; None: the actuator's
            peak (its ``ctrlrange``), so that at rest the motor gives the ideal torque.
        effort_limit: the largest torque the drive delivers (its current limit), N m;
            None: no limit beyond the torque-speed line.
    """

    velocity_limit: float
    saturation_effort: float | None = None
    effort_limit: float | None = None

    def __post_init__(self):
        _number("velocity_limit", self.velocity_limit)
        if self.velocity_limit <= 0:
            raise RealismError(f"velocity_limit must be > 0, got {self.velocity_limit!r}")
        for name in ("saturation_effort", "effort_limit"):
            value = getattr(self, name)
            if value is not None and _number(name, value) <= 0:
                raise RealismError(f"{name} must be > 0 or None, got {value!r}")


@dataclasses.dataclass(frozen=True)
class Realism:
    """The realism of one env (see the module docstring); ``Realism()`` is ideal.

    Attributes:
        motors: actuator name -> ``DCMotor``; the others stay ideal torque sources (or, for
            the 3D tail, its position servos).
        motor_strength: ``(low, high)`` of a factor on each actuator's force, drawn
            uniformly per episode and actuator (operation: scale).
        stiffness_scale: ``(low, high)`` of a factor on each position servo's stiffness
            (kp), per episode and actuator; torque actuators have none.
        damping_scale: the same, on each position servo's damping (kv).
        action_delay: the latency from action to actuator (``Delay``, one per episode;
            MuJoCo's actuator ``delay`` with a zero-order hold).
        sensors: sensor class (``SENSOR_CLASSES``) or observation field name -> ``Sensor``;
            a field's own entry replaces its class's. Fields of no measured class
            (commands, clocks, counters) are exact.
        noise_level: a factor on every sensor's noise, bias and bias walk (Playground's
            ``noise_level``; 0 turns them off, delays stay).
    """

    motors: Mapping[str, DCMotor] = dataclasses.field(default_factory=dict)
    motor_strength: tuple[float, float] = (1.0, 1.0)
    stiffness_scale: tuple[float, float] = (1.0, 1.0)
    damping_scale: tuple[float, float] = (1.0, 1.0)
    action_delay: Delay = Delay()
    sensors: Mapping[str, Sensor] = dataclasses.field(default_factory=dict)
    noise_level: float = 1.0

    def __post_init__(self):
        for name in ("motor_strength", "stiffness_scale", "damping_scale"):
            object.__setattr__(self, name, _pair(name, getattr(self, name)))
        _number("noise_level", self.noise_level)
        if not isinstance(self.action_delay, Delay):
            raise RealismError(f"action_delay must be a Delay, got {self.action_delay!r}")
        if self.action_delay.delay_hold_prob != 1.0:
            raise RealismError("action_delay.delay_hold_prob must be 1: an action delay is "
                               "drawn once per episode (MuJoCo's actuator delay)")
        for key, motor in dict(self.motors).items():
            if not isinstance(motor, DCMotor):
                raise RealismError(f"motors[{key!r}] must be a DCMotor, got {motor!r}")
        for key, sensor in dict(self.sensors).items():
            if not isinstance(sensor, Sensor):
                raise RealismError(f"sensors[{key!r}] must be a Sensor, got {sensor!r}")
        object.__setattr__(self, "motors", dict(self.motors))
        object.__setattr__(self, "sensors", dict(self.sensors))

    def __hash__(self) -> int:
        return hash(repr(self))

    @property
    def is_ideal(self) -> bool:
        """Whether this changes nothing (then the env runs exactly as without it)."""
        return (not self.motors and self.motor_strength == (1.0, 1.0)
                and self.stiffness_scale == (1.0, 1.0) and self.damping_scale == (1.0, 1.0)
                and not self.action_delay.enabled
                and not any(s.enabled for s in self.sensors.values()))

    def replace(self, **changes) -> "Realism":
        """A copy with ``changes`` (``dataclasses.replace``)."""
        return dataclasses.replace(self, **changes)


_NESTED = {"action_delay": Delay, "delay": Delay, "noise": Noise}


def _from_mapping(cls, name: str, values: Mapping[str, Any]):
    """``cls(**values)``, with nested mappings built into their dataclasses and unknown
    keys refused by name."""
    fields = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(values) - fields)
    if unknown:
        raise RealismError(f"{name}: unknown field(s) {unknown}; valid: {sorted(fields)}")
    out = {}
    for key, value in values.items():
        if key in _NESTED and isinstance(value, Mapping):
            value = _from_mapping(_NESTED[key], f"{name}.{key}", value)
        elif key == "motors" and isinstance(value, Mapping):
            value = {k: _from_mapping(DCMotor, f"{name}.motors[{k!r}]", v)
                     if isinstance(v, Mapping) else v for k, v in value.items()}
        elif key == "sensors" and isinstance(value, Mapping):
            value = {k: _from_mapping(Sensor, f"{name}.sensors[{k!r}]", v)
                     if isinstance(v, Mapping) else v for k, v in value.items()}
        out[key] = value
    try:
        return cls(**out)
    except RealismError as exc:
        raise RealismError(f"{name}: {exc}") from None
    except TypeError as exc:
        raise RealismError(f"{name}: {exc}") from None


def parse_realism(value, presets: Mapping[str, Realism]) -> Realism:
    """A ``Realism`` from an env's ``realism`` argument: a ``Realism``, a preset name of
    ``presets``, a mapping of ``Realism``'s fields (nested mappings for its parts), or a
    mapping with a ``"preset"`` key and fields that replace the preset's."""
    if value is None:
        value = "ideal"
    if isinstance(value, Realism):
        return value
    if isinstance(value, str):
        if value not in presets:
            raise RealismError(f"realism={value!r}: unknown preset; presets: "
                               f"{sorted(presets)}")
        return presets[value]
    if isinstance(value, Mapping):
        values = dict(value)
        base = values.pop("preset", None)
        realism = _from_mapping(Realism, "realism", values)
        if base is None:
            return realism
        preset = parse_realism(base, presets)
        return preset.replace(**{k: getattr(realism, k) for k in values})
    raise RealismError(f"realism must be a preset name {sorted(presets)}, a Realism or a "
                       f"mapping of its fields, got {value!r}")
