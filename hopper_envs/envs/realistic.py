"""What an env does with its ``realism=`` argument (``hopper_envs.realism``): the hooks that
``HopperEnvBase`` calls at load, reset, step and snapshot.

With ``realism="ideal"`` (the default) none of them changes anything, draws anything or adds
an ``info`` key: the env runs exactly as it did without realism. Otherwise:

* at load, the model's spec is edited (DC motors, the actuators' delay history);
* at each reset, after the dynamics draw, the actuators' episode draw (strength, servo
  gains, latency) is written to the model, and after the task state, the sensors' draw
  (biases, latencies);
* every realism draw comes from ``realism_random``, a generator of its own, seeded with
  ``np_random`` (a child of the same seed, ``realism_generator``): the task's own draws
  (commands, start states, domain randomisation, pushes) are the same at every realism,
  so that a robustness sweep compares one set of episodes;
* every observation the env returns is the sensors' measurement of the true one;
* ``info["realism"]`` holds the episode's draws (flat: ``strength_<actuator>``,
  ``action_delay``, ``bias_<entry>``, ``delay_<entry>``, ...), for an asymmetric critic;
  ``reset(options={"realism": {...}})`` fixes any of them by the same names (an episode's
  ``info["realism"]`` replays its draws);
* a snapshot (and so pickling) keeps the draws and the sensors' state.
"""

from __future__ import annotations

import copy
import dataclasses
from typing import Any

import numpy as np

from hopper_envs.realism import Realism, RealismError, parse_realism, presets
from hopper_envs.realism.actuators import ActuatorModel
from hopper_envs.realism.sensors import SensorModel, SensorState, check_sensor_classes


@dataclasses.dataclass
class RealismState:
    """One episode's realism: the actuators' draw (None: they draw nothing) and the
    sensors' state (None: no sensor is modelled)."""

    actuators: dict[str, Any] | None = None
    sensors: SensorState | None = None


#: the spawn key that makes ``realism_random``'s seed a child of ``np_random``'s
_SPAWN_KEY = 0x5EA1


def realism_generator(np_random: np.random.Generator) -> np.random.Generator:
    """The realism generator of an env whose ``np_random`` was just seeded: seeded with a
    child of ``np_random``'s seed sequence (the same for the same seed), without drawing
    from ``np_random`` (so the task's draws do not depend on realism)."""
    seeds = getattr(np_random.bit_generator, "seed_seq", None)
    if not isinstance(seeds, np.random.SeedSequence):  # a generator a user set
        return np.random.Generator(np.random.PCG64(np_random.bit_generator.random_raw(2)))
    child = np.random.SeedSequence(seeds.entropy, spawn_key=(*seeds.spawn_key, _SPAWN_KEY))
    return np.random.Generator(np.random.PCG64(child))


def episode_seconds(env_class: type, dt: float) -> float | None:
    """The episode's length of ``env_class`` under its registration's time limit (the
    longest of its ids), s; None for a class no id registers."""
    from hopper_envs.tasks import TASKS  # the registry imports no env module

    entry = f"{env_class.__module__}:{env_class.__name__}"
    steps = [spec.max_episode_steps for spec in TASKS.values() if spec.entry_point == entry]
    return max(steps) * dt if steps else None


class RealismHooks:
    """The realism hooks of ``HopperEnvBase`` (see the module docstring)."""

    #: the robot whose presets ``realism`` names (set by each robot's base class)
    robot: str = ""
    #: observation field -> sensor class of the task's measured fields
    sensor_classes: dict[str, str] = {}
    #: the env's resolved realism
    realism: Realism
    #: the episode's draws and sensor state
    realism_state: RealismState

    def setup_realism(self, realism) -> None:
        """Before the model loads: resolve ``realism`` (``RealismError`` names a bad one)."""
        self.realism = parse_realism(realism, presets(self.robot) if self.robot
                                     else {"ideal": Realism()})
        self.realism_enabled = not self.realism.is_ideal
        self.actuator_model = ActuatorModel(self.realism) if self.realism_enabled else None
        self.sensor_model: SensorModel | None = None
        self.realism_state = RealismState()
        #: the generator of every realism draw (see the module docstring)
        self.realism_random: np.random.Generator | None = None

    def edit_model_spec(self, spec, full) -> None:
        """At load: the actuator model's edits of the model's spec."""
        self.actuator_model.edit_spec(spec, full)

    def finish_realism_setup(self) -> None:
        """After the model loads: bind the actuators, build the sensors, check the
        latencies against the episode's length."""
        if not self.realism_enabled:
            return
        seconds = episode_seconds(type(self), self.dt)
        self.actuator_model.bind(self.model, seconds)
        check_sensor_classes(self.sensor_classes, self.observation_layout, type(self).__name__)
        sensors = SensorModel(self.realism, self.observation_layout, self.sensor_classes,
                              self.dt, seconds)
        self.sensor_model = sensors if sensors.enabled else None

    def randomizes_model(self) -> bool:
        """Whether resets change this env's model: domain randomisation, or the actuators'
        episode draws."""
        return super().randomizes_model() or bool(
            self.actuator_model is not None and self.actuator_model.draws)

    # -- reset ---------------------------------------------------------------------------
    def realism_options(self, options: dict | None) -> tuple[dict | None, dict]:
        """Split ``reset``'s options into the task's and the fixed realism draws
        (``options["realism"]``, checked: ``RealismError`` names an unknown draw or a value
        that is not a finite number, before any state changes)."""
        if not options or "realism" not in options:
            return options, {}
        task_options = {k: v for k, v in options.items() if k != "realism"}
        fixed = options["realism"]
        if not self.realism_enabled:
            raise RealismError("reset options: 'realism' fixes realism draws, and this env's "
                               "realism is ideal (it draws nothing)")
        if not isinstance(fixed, dict):
            raise RealismError(f"reset options: 'realism' must be a dict of draws by name, "
                               f"got {fixed!r}")
        known = self._draw_names()
        unknown = sorted(set(fixed) - set(known))
        if unknown:
            raise RealismError(f"reset options: realism draws {unknown} unknown; this env "
                               f"draws {sorted(known)}")
        for key, value in fixed.items():
            if isinstance(value, bool) or not isinstance(value, (int, float, np.number)) \
                    or not np.isfinite(value) or value < 0 and not key.startswith("bias_"):
                raise RealismError(f"reset options: realism[{key!r}]={value!r} must be a "
                                   "finite number (>= 0 but for a bias)")
        if self.actuator_model.draws:
            self.actuator_model.check_fixed(fixed, self.dt)
        if self.sensor_model is not None:
            self.sensor_model.check_fixed(fixed, self.dt)
        return task_options or None, dict(fixed)

    def _draw_names(self) -> set[str]:
        """The names of the draws ``info["realism"]`` reports (and options can fix)."""
        names: set[str] = set()
        if self.actuator_model.draws:
            names |= self.actuator_model.draw_names()
        if self.sensor_model is not None:
            names |= self.sensor_model.draw_names(self.observation_layout)
        return names

    def draw_actuators(self, seeded: bool, fixed: dict | None = None) -> None:
        """At a reset, after the dynamics draw: the actuators' episode draw, on the model;
        ``seeded``: the reset seeded ``np_random`` (``realism_random`` starts again)."""
        if not self.realism_enabled:
            return
        if seeded or self.realism_random is None:
            self.realism_random = realism_generator(self.np_random)
        model = self.actuator_model
        if model.draws:
            draw = model.fix(model.draw(self.realism_random), fixed or {})
            model.apply(draw)
            self.realism_state = RealismState(actuators=draw)
        else:
            self.realism_state = RealismState()

    def reset_sensors(self, fixed: dict | None = None) -> None:
        """At a reset, after the task state: the sensors' episode draw (``fixed``: draws
        by name that replace theirs)."""
        if self.sensor_model is not None:
            state = self.sensor_model.reset(self.realism_random)
            self.realism_state.sensors = self.sensor_model.fix(
                state, fixed or {}, self.observation_layout, self.dt)

    # -- step ----------------------------------------------------------------------------
    def measure(self, observation: np.ndarray, first: bool = False) -> np.ndarray:
        """The observation the policy sees: the sensors' measurement of the true
        ``observation`` (itself, without sensors); ``first``: the episode's first."""
        if self.sensor_model is None:
            return observation
        return self.sensor_model.measure(self.realism_state.sensors, observation,
                                         self.realism_random, first)

    def realism_info(self) -> dict[str, float] | None:
        """``info["realism"]``: the episode's draws (None without realism)."""
        if not self.realism_enabled:
            return None
        state, out = self.realism_state, {}
        if state.actuators is not None:
            out.update(self.actuator_model.info(state.actuators))
        if state.sensors is not None:
            out.update(self.sensor_model.info(state.sensors, self.observation_layout,
                                              self.dt))
        return out

    # -- snapshots -----------------------------------------------------------------------
    def realism_snapshot(self) -> tuple | None:
        """The episode's realism state and ``realism_random``'s (None without realism)."""
        if not self.realism_enabled:
            return None
        rng = None if self.realism_random is None else self.realism_random.bit_generator.state
        return copy.deepcopy(self.realism_state), rng

    def restore_realism(self, snapshot: tuple | None) -> None:
        """Take back ``realism_snapshot``'s state and re-apply its draw to the model."""
        if snapshot is None:
            return
        state, rng = snapshot
        self.realism_state = copy.deepcopy(state)
        if rng is not None:
            self.realism_random = np.random.Generator(np.random.PCG64())
            self.realism_random.bit_generator.state = rng
        if self.realism_state.actuators is not None:
            self.actuator_model.apply(self.realism_state.actuators)
