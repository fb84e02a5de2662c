"""Shared MuJoCo plumbing for every hopper_envs environment.

``HopperEnvBase`` owns what all tasks share, so task classes only describe their task:

* the model: loaded through :func:`hopper_envs._assets.load_model`, with joints a task
  locks removed at load time;
* normalised actions in [-1, 1] scaled to the actuators' ``ctrlrange``, with input checks
  (wrong shape, NaN or inf raise ``ValueError`` and leave the state untouched; finite
  out-of-range values are clipped, and costs see the clipped action);
* the simulation step and fault detection: MuJoCo's automatic reset after a diverged
  step, or a non-finite state, ends the episode with ``info["physics_error"]``;
* the reward dictionary: ``reward == sum(info["reward_<term>"])`` exactly;
* ``step`` as ``begin_step`` (the action check, the controls), ``mj_step`` and
  ``end_step`` (the fault, ``update_task``, then the observation, reward, termination and
  info): its pieces are ``hopper_envs.envs.step``'s, which the native vector env runs on
  its batch view, and its looped path calls ``begin_step`` and ``end_step`` around the
  batch's physics;
* keyframe + seeded-noise resets, ``reset(options=...)`` validation, and pickling that
  keeps the full simulation state, the task state and the random generator;
* the observation's layout: a task declares its named fields once
  (``observation_layout``, an :class:`ObservationLayout`), which gives
  ``observation_structure`` (field name -> size, Gymnasium v5's meaning),
  ``observation_index`` (entry name -> index) and the builder ``observe`` fills by name;
* Gymnasium's MuJoCo surface: ``init_qpos``/``init_qvel`` (the start keyframe),
  ``camera_id`` or ``camera_name``, and the render modes ``human``, ``rgb_array``,
  ``depth_array`` and ``rgbd_tuple``.

Subclasses implement the task protocol (``hopper_envs.envs.task``): the hooks
``setup_task``, ``init_task``, ``update_task``, ``observe``, ``reward_terms``,
``is_terminated``, ``task_info``, ``sample_command`` and ``command_from_options``, and one
``TaskState`` dataclass, the episode state that snapshots, pickling and vector envs move.
"""

from __future__ import annotations

import keyword
import math
from typing import Any, NamedTuple

import mujoco
import numpy as np
from gymnasium import spaces
from gymnasium.envs.mujoco.mujoco_env import MujocoEnv

from hopper_envs._assets import load_model, model_path
from hopper_envs.envs.step import (bad_state_warnings, clip_action, diverged,
                                   divergence_message, finish_step, reward_keys, step_info)
from hopper_envs.envs.realistic import RealismHooks
from hopper_envs.envs.task import Task
from hopper_envs.ops import SCALAR

DEFAULT_SIZE = 480
#: observation bound: MuJoCo treats |qpos|, |qvel| above mjMAXVAL = 1e10 as diverged (and the
#: env then ends the episode), so the state entries of an observation stay within it
OBS_BOUND = 1e10


class ObsField(NamedTuple):
    """One named field of an observation: a scalar, or a vector of named entries.

    Attributes:
        name: the builder's keyword and the field's ``observation_structure`` key; for a
            scalar also its ``observation_index`` key.
        unit: the unit of every entry, or one unit per entry of a vector.
        entries: a vector's entry names (its ``observation_index`` keys), in order;
            empty for a scalar.
    """

    name: str
    unit: str | tuple[str, ...]
    entries: tuple[str, ...] = ()


class ObservationLayout:
    """The fields of a task's observation, declared once, in order.

    ``ObservationLayout(("torso_height", "m"), ObsField("joint_angles", "rad", ("hip1",
    "knee1")), ...)`` gives ``structure`` (field name -> its number of entries, in order:
    Gymnasium v5's ``observation_structure``, whose sizes add up to the observation's),
    ``index`` (entry name -> index), ``units`` (entry name -> unit) and
    ``build(**values)``, which returns the observation array from the fields' values passed
    by name (a vector field takes a flat sequence of its entries' values; a list of floats
    is the fastest, as ``build`` unpacks it). A missing or unknown field
    raises ``TypeError``. ``build`` is generated once, as a function whose keyword
    parameters are the field names, so that filling by name costs about what listing the
    values in order does (the per-step hot path).
    """

    def __init__(self, *fields: ObsField | tuple[str, str]):
        self.fields = tuple(ObsField(*f) for f in fields)
        names, units = [], []
        for field in self.fields:
            if not field.name.isidentifier() or keyword.iskeyword(field.name):
                raise ValueError(f"observation field name {field.name!r} is not an identifier")
            entries = field.entries or (field.name,)
            field_units = (field.unit,) * len(entries) if isinstance(field.unit, str) \
                else tuple(field.unit)
            if len(field_units) != len(entries):
                raise ValueError(f"observation field {field.name!r}: {len(field_units)} "
                                 f"units for {len(entries)} entries")
            names.extend(entries)
            units.extend(field_units)
        for what, values in (("field", [f.name for f in self.fields]), ("entry", names)):
            duplicates = sorted({v for v in values if values.count(v) > 1})
            if duplicates:
                raise ValueError(f"observation {what} names repeat: {duplicates}")
        self.names: tuple[str, ...] = tuple(names)
        self.index: dict[str, int] = {name: i for i, name in enumerate(names)}
        self.structure: dict[str, int] = {f.name: len(f.entries) or 1 for f in self.fields}
        self.units: dict[str, str] = dict(zip(names, units))
        items = ", ".join(f"*{f.name}" if f.entries else f.name for f in self.fields)
        parameters = ", ".join(f.name for f in self.fields)
        namespace: dict[str, Any] = {}
        exec(f"def build(*, {parameters}):\n    return _array([{items}])\n",
             {"_array": np.array}, namespace)
        self.build = namespace["build"]
        self.build.__doc__ = "The observation from its fields, by name: " + parameters

    def indices(self, *fields: str) -> tuple[int, ...]:
        """The observation indices of the named fields (a vector field's every entry), in
        the order named; ``ValueError`` names a field the layout does not have."""
        by_name = {f.name: f.entries or (f.name,) for f in self.fields}
        unknown = [name for name in fields if name not in by_name]
        if unknown:
            raise ValueError(f"no observation field {', '.join(map(repr, unknown))}; "
                             f"fields: {', '.join(by_name)}")
        return tuple(self.index[entry] for name in fields for entry in by_name[name])

    def __len__(self) -> int:
        return len(self.names)

    def __repr__(self) -> str:
        return f"ObservationLayout({', '.join(f.name for f in self.fields)})"


class HopperEnvBase(RealismHooks, Task, MujocoEnv):
    """Base class: see the module docstring. Not registered by itself."""

    metadata = {"render_modes": ["human", "rgb_array", "depth_array", "rgbd_tuple"]}

    #: joint names the task removes from the model (welded at 0)
    locked_joints: tuple[str, ...] = ()
    #: keyframe the episode starts from
    start_keyframe: str = "stand"
    #: the camera rendered when neither ``camera_id`` nor ``camera_name`` is given
    default_camera_name: str = "side"
    #: the task's observation fields, in order (set by each task)
    observation_layout: ObservationLayout
    #: observation field name -> its number of entries, in observation order (Gymnasium
    #: v5's meaning; the sizes add up to the observation's), from ``observation_layout``
    observation_structure: dict[str, int]
    #: observation entry name -> its index in the observation, from ``observation_layout``
    observation_index: dict[str, int]
    #: the number type of the task logic (``hopper_envs.ops``): floats here; a vector env
    #: runs the same methods on a copy that holds arrays, with ``ARRAY``
    _ops = SCALAR

    @property
    def ops(self):
        """The number type of the task state (``hopper_envs.ops``): ``SCALAR`` here,
        ``ARRAY`` on a vector env's batch view. A baseline written over it acts on both
        (``baselines.batch``)."""
        return self._ops

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if "observation_layout" in cls.__dict__:
            cls.observation_structure = cls.observation_layout.structure
            cls.observation_index = cls.observation_layout.index

    def __init__(
        self,
        xml_file: str,
        frame_skip: int,
        reset_noise_scale: float,
        render_mode: str | None = None,
        width: int = DEFAULT_SIZE,
        height: int = DEFAULT_SIZE,
        camera_name: str | None = None,
        default_camera_config: dict[str, float] | None = None,
        actuator_limits: dict[str, float] | None = None,
        camera_id: int | None = None,
        realism: Any = "ideal",
    ):
        check_positive_int("frame_skip", frame_skip)
        check_nonnegative("reset_noise_scale", reset_noise_scale)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be one of {self.metadata['render_modes']} or None, "
                f"got {render_mode!r}")
        if camera_id is not None and camera_name is not None:
            raise ValueError(f"camera_id={camera_id!r} and camera_name={camera_name!r}: give "
                             "one of them, not both (as MujocoEnv)")
        if camera_id is not None and (isinstance(camera_id, bool)
                                      or not isinstance(camera_id, (int, np.integer))):
            raise ValueError(f"camera_id must be an int (-1 for the free camera), "
                             f"got {camera_id!r}")
        if camera_id is None and camera_name is None:
            camera_name = self.default_camera_name
        self._xml_file = xml_file
        self._actuator_limits = dict(actuator_limits or {})
        path = model_path(xml_file)  # fails here, naming xml_file, if it does not exist
        self._reset_noise_scale = float(reset_noise_scale)
        self.setup_realism(realism)  # RealismError, naming the bad part, before the model

        MujocoEnv.__init__(
            self, str(path), int(frame_skip), observation_space=None,
            render_mode=render_mode, width=width, height=height, camera_id=camera_id,
            camera_name=camera_name, default_camera_config=default_camera_config,
        )
        self.metadata = {**self.metadata, "render_fps": int(round(1.0 / self.dt))}
        self._check_camera(camera_id, camera_name)

        self._ctrl_center = self.model.actuator_ctrlrange.mean(axis=1)
        self._ctrl_half = 0.5 * (self.model.actuator_ctrlrange[:, 1]
                                 - self.model.actuator_ctrlrange[:, 0])
        self._ctrl = self.data.ctrl
        self._ctrl_center_list = self._ctrl_center.tolist()
        self._ctrl_half_list = self._ctrl_half.tolist()
        self._reward_keys = reward_keys(self.reward_term_names)
        self._min_advance = (self.frame_skip - 0.5) * self.model.opt.timestep
        self._action_shape = (self.model.nu,)
        self._last_action = (0.0,) * self.model.nu
        self._start_key = self.model.key(self.start_keyframe).id
        self.setup_task()
        self.init_task()
        #: the state an episode starts from before its noise (Gymnasium's ``init_qpos`` and
        #: ``init_qvel``): with ``reset_noise_scale=0`` a reset starts exactly there
        self.init_qpos, self.init_qvel = self.start_state()
        self.finish_realism_setup()
        self._obs = self.observe()
        if self._obs.shape != (len(self.observation_layout),):
            raise RuntimeError(
                f"{type(self).__name__}: observation of shape {self._obs.shape}, its layout "
                f"has {len(self.observation_layout)} entries")
        self.observation_space = spaces.Box(
            -OBS_BOUND, OBS_BOUND, shape=self._obs.shape, dtype=np.float64)

    # -- model ---------------------------------------------------------------------------
    def _initialize_simulation(self) -> tuple[mujoco.MjModel, mujoco.MjData]:
        model = load_model(self._xml_file, self.locked_joints, self._actuator_limits,
                           self.edit_model_spec if self.realism_enabled else None)
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, self.width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, self.height)
        return model, mujoco.MjData(model)

    def _check_camera(self, camera_id: int | None, camera_name: str | None) -> None:
        """``ValueError`` naming a ``camera_id`` or ``camera_name`` the model lacks."""
        ncam = self.model.ncam
        if camera_id is not None and not -1 <= camera_id < ncam:
            raise ValueError(f"camera_id={camera_id!r}: the model has {ncam} cameras "
                             f"(0..{ncam - 1}), or -1 for the free camera")
        if camera_name is not None and mujoco.mj_name2id(
                self.model, mujoco.mjtObj.mjOBJ_CAMERA, camera_name) < 0:
            names = [self.model.camera(i).name for i in range(ncam)]
            raise ValueError(f"camera_name={camera_name!r}: the model's cameras are {names}")

    def start_state(self) -> tuple[np.ndarray, np.ndarray]:
        """``(init_qpos, init_qvel)``: the start keyframe's qpos and qvel, where a reset
        with ``reset_noise_scale=0`` starts (a task that sets more of its start state at
        reset adds it here)."""
        return (self.model.key_qpos[self._start_key].copy(),
                self.model.key_qvel[self._start_key].copy())

    def _set_action_space(self) -> spaces.Box:
        self.action_space = spaces.Box(-1.0, 1.0, shape=(self.model.nu,), dtype=np.float32)
        return self.action_space

    @property
    def actuator_names(self) -> tuple[str, ...]:
        """Names of the actuators, in action order."""
        return tuple(self.model.actuator(i).name for i in range(self.model.nu))

    @property
    def time(self) -> float:
        """Simulation time, s."""
        return self.data.time

    # -- step ----------------------------------------------------------------------------
    def step(self, action):
        clipped, t0, n_bad = self.begin_step(action)
        mujoco.mj_step(self.model, self.data, nstep=self.frame_skip)
        return self.end_step(clipped, t0, n_bad)

    def begin_step(self, action) -> tuple[tuple[float, ...], float, int]:
        """The first half of ``step``, before the physics: check the action
        (``clip_action``) and write the controls. Returns what ``end_step`` takes: the
        clipped action, the clock and, in an episode's first step, the bad-state warning
        count (else 0). A looped vector env steps the physics in its batch between the
        two."""
        clipped = clip_action(action, self._action_shape)
        ctrl, center, half = self._ctrl, self._ctrl_center_list, self._ctrl_half_list
        for i, a in enumerate(clipped):
            ctrl[i] = center[i] + half[i] * a
        self._last_action = clipped
        t0 = self.data.time
        return clipped, t0, (bad_state_warnings(self.data.warning.number)
                             if t0 < self._min_advance else 0)

    def end_step(self, clipped: tuple[float, ...], t0: float, n_bad: int):
        """The second half of ``step``, after the physics: the physics fault
        (``diverged``), ``update_task``, then ``finish_step``; returns ``step``'s
        five-tuple. A failed step returns the previous observation."""
        min_advance = self._min_advance
        n_bad_after = (bad_state_warnings(self.data.warning.number)
                       if t0 < min_advance else 0)
        error = (self._divergence() if diverged(self.data.time, t0, min_advance, n_bad,
                                                n_bad_after) else None)
        self.update_task()
        healthy = error is None
        observation, reward, terminated, info = finish_step(
            self, clipped, healthy, error, self._reward_keys, healthy)
        if observation is None:
            observation = self._obs.copy()
        elif self.sensor_model is not None:
            observation = self.measure(observation)
        if self.realism_enabled:
            info["realism"] = self.realism_info()
        self._obs = observation
        if self.render_mode == "human":
            self.render()
        return observation, reward, terminated, False, info

    def _divergence(self) -> str:
        """``info["physics_error"]`` of a diverged step (``diverged``: MuJoCo reset the
        simulation, setting its clock back to 0), from MuJoCo's warning counters."""
        return divergence_message(self.data.warning.number)

    # -- reset ---------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        self.reset_state(seed, options)
        self._obs = self.measure(self.observe(), first=True)
        info = step_info(self.task_info(), self._reward_keys, (0.0,) * len(self._reward_keys),
                         None)
        if self.realism_enabled:
            info["realism"] = self.realism_info()
        if self.render_mode == "human":
            self.render()
        return self._obs, info

    def reset_state(self, seed: int | None, options: dict | None) -> None:
        """Everything of ``reset`` but its observation and info: the generator, the
        keyframe, the command, the randomised model, the noise and the task state. (A
        native vector env resets its sub-envs' simulations with it, and reads their
        observations and infos from its batch.)"""
        options, fixed = self.realism_options(options)  # validated before touching state
        command = self.command_from_options(options)
        super(MujocoEnv, self).reset(seed=seed)
        mujoco.mj_resetDataKeyframe(self.model, self.data, self._start_key)
        if command is None:
            command = self.sample_command()
        self.randomize_dynamics()
        self.draw_actuators(seeded=seed is not None, fixed=fixed)
        self.apply_reset_noise()
        mujoco.mj_forward(self.model, self.data)
        self._last_action = (0.0,) * self.model.nu
        self.init_task(command)
        self.reset_sensors(fixed)

    def apply_reset_noise(self) -> None:
        """The start state's noise: uniform in ``[-reset_noise_scale, reset_noise_scale]`` on
        every qpos and qvel entry (a task with another start overrides it)."""
        s = self._reset_noise_scale
        self.data.qpos[:] += self.np_random.uniform(-s, s, size=self.model.nq)
        self.data.qvel[:] += self.np_random.uniform(-s, s, size=self.model.nv)


class ScalarCommandMixin:
    """One scalar task command ``command_name`` drawn uniformly from ``command_range`` at
    reset, or fixed with ``reset(options={command_name: value})``. The task class sets
    ``self._command_range`` before ``HopperEnvBase.__init__``. A task without a command
    sets ``command_name = None`` (and ``_command_range = None``): its ``reset`` accepts no
    options and ``command_options`` is empty."""

    #: name of the scalar task command, its ``reset(options=...)`` key and obs entry;
    #: None for a task without a command
    command_name: str | None = None
    _command_range: tuple[float, float] | None

    # -- commands ------------------------------------------------------------------------
    @property
    def command_range(self) -> tuple[float, float] | None:
        """(low, high) of the task command ``command_name`` (None without a command)."""
        return self._command_range

    def command_options(self, fraction: float) -> dict[str, float]:
        """``reset`` options that fix the command at ``fraction`` (0..1) of its range
        (none for a task without a command)."""
        if not self.command_name:
            return {}
        low, high = self._command_range
        return {self.command_name: low + float(fraction) * (high - low)}

    def sample_command(self) -> dict[str, float]:
        if not self.command_name:
            return {}
        low, high = self._command_range
        return {self.command_name: float(self.np_random.uniform(low, high))}

    def command_from_options(self, options: dict | None) -> dict[str, float] | None:
        accepted = [self.command_name] if self.command_name else []
        options = check_reset_options(options, accepted)
        if not accepted or self.command_name not in options:
            return None
        low, high = self._command_range
        value = check_command_value(self.command_name, options[self.command_name], low, high,
                                    f"(the env's {self.command_name}_range)")
        return {self.command_name: value}


def check_positive_int(name: str, value, allow_none: bool = False) -> None:
    """Validate a positive integer argument (or None, with ``allow_none``); raise
    ``ValueError`` naming it."""
    if value is None and allow_none:
        return
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{name} must be a positive integer{' or None' if allow_none else ''}"
                         f", got {value!r}")


def check_bool_mask(name: str, mask, n: int) -> np.ndarray:
    """A ``(n,)`` bool array argument, as an array; else ``ValueError`` naming it."""
    mask = np.asarray(mask)
    if mask.shape != (n,) or mask.dtype != bool:
        raise ValueError(f"{name} must be a bool array of shape ({n},), got {mask!r}")
    return mask


def check_reset_options(options: dict | None, accepted: list[str]) -> dict:
    """``reset(options=...)`` with only ``accepted`` keys (``{}`` for None); raise
    ``ValueError`` naming the unknown ones."""
    options = {} if options is None else options
    unknown = set(options) - set(accepted)
    if unknown:
        raise ValueError(f"reset options: unknown keys {sorted(unknown)}; "
                         f"accepted: {accepted}")
    return options


def check_command_value(name: str, value, low: float, high: float, source: str) -> float:
    """A scalar command of ``reset(options=...)``: a finite number in ``[low, high]``, as a
    float; else ``ValueError`` naming it and ``source`` (where the range comes from)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.number)) \
            or not math.isfinite(value) or not low <= value <= high:
        raise ValueError(
            f"reset options: {name}={value!r} must be a number in [{low}, {high}] {source}")
    return float(value)


def check_nonnegative(name: str, value: float) -> None:
    """Validate a finite, non-negative number argument; raise ``ValueError`` naming it."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)) \
            or not math.isfinite(value) or value < 0:
        raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")


def check_positive(name: str, value: float) -> None:
    """Validate a finite number argument > 0; raise ``ValueError`` naming it."""
    check_nonnegative(name, value)
    if value == 0:
        raise ValueError(f"{name} must be > 0, got {value!r}")


def check_range(name: str, value, lower: float = -math.inf) -> tuple[float, float]:
    """Validate a ``(low, high)`` constructor argument; raise ``ValueError`` naming it."""
    try:
        low, high = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(
            f"{name} must be a pair (low, high) of numbers, got {value!r}") from None
    if not (math.isfinite(low) and math.isfinite(high)) or low > high or low < lower:
        raise ValueError(f"{name} must satisfy {lower} <= low <= high, finite; got {value!r}")
    return low, high

