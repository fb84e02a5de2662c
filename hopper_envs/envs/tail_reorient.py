"""``TailReorient3D-v0``: attitude reorientation in flight with a 2-DOF extensible tail
(``assets/tail3d``); and the task's episode metrics."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from hopper_envs import quaternion, rewards
from hopper_envs.quaternion import quat_from_axis_angle, quat_multiply
from hopper_envs.analytic.tail3d import tail_from_motor
from hopper_envs.envs.base import (DEFAULT_SIZE, HopperEnvBase, ObservationLayout, ObsField,
                                   check_command_value, check_nonnegative, check_positive,
                                   check_reset_options)
from hopper_envs.envs.task import TaskState
from hopper_envs.envs.batch_state import batch_copy
from hopper_envs.envs.step import clip_action
from hopper_envs.physics.tail3d import TAIL_JOINTS, BatchTail3DPhysics, Tail3DPhysics
from hopper_envs.envs.vector import vector_env_class

_DEFAULT_XML = "tail3d/scene.xml"
_JOINT_LIMIT_MARGIN = 0.1  # fraction of a tail joint's half-range where the limit cost starts
#: target axis distributions: "sphere" (any axis), "driven" (perpendicular to the tail at
#: rest, the body axes the tail drives directly), "twist" (along the tail's rest direction)
AXIS_DISTRIBUTIONS = ("sphere", "driven", "twist")
_XYZ = ("x", "y", "z")
_HINGES = slice(0, 2)  # the hinges (pitch, yaw) among TAIL_JOINTS (limit cost, motor map)
_TWIST = 2  # z_b (along the tail at rest) among the body-frame components (x, y, z)

_OBSERVATION = ObservationLayout(
    ObsField("body_rotation", "1",
             tuple(f"body_rotation_{i}{j}" for i in range(3) for j in range(3))),
    ObsField("body_angular_velocity", "rad/s",
             tuple(f"body_angular_velocity_{a}" for a in _XYZ)),
    ObsField("tail_state", ("rad", "rad", "m"), TAIL_JOINTS),
    ObsField("tail_rates", ("rad/s", "rad/s", "m/s"), tuple(f"{j}_rate" for j in TAIL_JOINTS)),
    ObsField("attitude_error", "rad", tuple(f"attitude_error_{a}" for a in _XYZ)),
    ("target_angle", "rad"), ("time_left", "s"),
)


@dataclasses.dataclass
class TailReorientState(TaskState):
    """The episode state of ``TailReorient3D-v0`` (``command``: ``target_angle``).

    Target and flight: ``axis`` (the target rotation's unit axis, body frame at the start),
    ``target_quat`` (the target attitude (w, x, y, z), world from body), ``steps`` (control
    steps since the reset). Attitude, read from the physics after each step (placeholders
    until ``init_task`` reads them): ``quat`` (the body's), ``error_vec`` (the rotation
    vector from the body to the target, body frame, rad), ``error`` (its norm, the geodesic
    error, rad), ``tail`` (pitch and yaw in rad, extension in m).
    """

    axis: np.ndarray
    target_quat: np.ndarray
    steps: int
    quat: np.ndarray | None = None
    error_vec: np.ndarray | None = None
    error: float = 0.0
    tail: np.ndarray | None = None


class TailReorient3DEnv(HopperEnvBase):
    r"""
    ## Description

    The 3D tail robot of ``assets/tail3d`` (the hopping-robot document, sec. 10-11): a box
    body on a free joint with a tail that pitches and yaws about a pivot and extends, with a
    0.35 kg mass at its end. The robot is in one flight (a ballistic arc of
    ``flight_duration``, contacts disabled) that starts with zero angular momentum, which
    the flight conserves: the tail can turn the body only by moving itself (eq. (163)-(164):
    omega_b = -I_c^-1 F theta_dot_tail). The task is to bring the body to a commanded
    attitude, a rotation by ``target_angle`` about ``target_axis`` (body frame at the
    start), by the end of the flight. The tail drives the body axes x_b and y_b directly;
    the axis z_b along the tail at rest it can turn only by a closed loop of the tail
    (geometric phase).

    ## Action Space

    ``Box(-1, 1, (3,), float32)`` scaled to the position servos' ranges; finite values
    outside [-1, 1] are clipped.

    | Num | Action                     | Scaled to        | Actuator     |
    |-----|----------------------------|------------------|--------------|
    | 0   | tail pitch target          | [-2.4, 2.4] rad  | ``tail_pitch`` |
    | 1   | tail yaw target            | [-2.4, 2.4] rad  | ``tail_yaw`` |
    | 2   | tail extension target      | [0, 0.15] m      | ``tail_ext`` |

    With ``motor_actions=True`` actions 0 and 1 are the targets of the tail mechanism's two
    motors (phi1, phi2) of eq. (172)-(174), each in [-2.4, 2.4] rad, mapped to (pitch, yaw)
    through the mechanism's kinematics (the integral of J_mt).

    ## Observation Space

    ``Box(-1e10, 1e10, (23,), float64)``; indices by name in ``observation_index``
    (field sizes in ``observation_structure``).
    No Euler angles: every entry is finite and continuous at every attitude.

    | Num   | Observation                                                   | Unit  |
    |-------|---------------------------------------------------------------|-------|
    | 0-8   | body rotation matrix, world from body, row-major              | -     |
    | 9-11  | body angular velocity, body frame (``body_gyro``)             | rad/s |
    | 12-14 | tail pitch, tail yaw (rad), tail extension (m)                | rad, m|
    | 15-17 | their rates                                                   | rad/s, m/s |
    | 18-20 | attitude error: rotation vector from the body to the target, body frame (its norm, the geodesic error, is continuous everywhere; its direction flips where the error passes pi, on the far side of the target) | rad |
    | 21    | commanded rotation angle ``target_angle``                     | rad   |
    | 22    | flight time left                                              | s     |

    ## Rewards

    Additive and weighted; ``reward == sum(info["reward_<term>"])``:

    - ``reward_attitude``: ``attitude_weight * (1 - e / pi)`` per step, ``e`` the geodesic
      attitude error (the norm of obs 18-20).
    - ``reward_ctrl``: ``-ctrl_cost_weight * sum((tau_i / tau_max_i)^2)``, the servo forces
      relative to their limits.
    - ``reward_joint_limit``: ``-joint_limit_weight * sum(((|q| - 0.9) / 0.1)^2)`` over the
      tail hinges (pitch, yaw) within 10 % of a limit (``q`` normalised to -1..1 over the
      range). The extension is not in it: fully out (its end stop) is a working position.
    - ``reward_terminal``: on the step that ends the flight,
      ``terminal_weight * exp(-(e / terminal_tolerance)^2)``; 0 on every other step. The
      task is graded on the final error, so this term outweighs the dense one near the
      target (at 1 degree it still pays 2/3 of its weight, at 5 degrees almost nothing).

    ## Starting State

    Keyframe ``flight`` (body 1.5 m up, tail straight, at rest) with a random body attitude
    (uniform on SO(3), or the identity with ``random_initial_attitude=False``), uniform noise
    of ``reset_noise_scale`` on the tail joints (clipped to their ranges), the tail at rest
    and the robot moving up at ``g flight_duration / 2`` so that the flight's arc ends at
    the start height (``init_qpos``/``init_qvel`` hold the keyframe with that rise: with
    ``reset_noise_scale=0`` and ``random_initial_attitude=False`` an episode starts there;
    the random attitude is a draw of the task, not reset noise, so ``reset_noise_scale=0``
    alone keeps it). The angular momentum is zero. The command: ``target_angle`` uniform in
    ``[0, max_target_angle]``, ``target_axis`` from ``axis_distribution``; both can be set
    with ``reset(options={"target_angle": a, "target_axis": (x, y, z)})``.

    ## Episode End

    - Termination: a physics fault only (``info["physics_error"]``).
    - Truncation: at the end of the flight through ``max_episode_steps`` (50 steps = 0.5 s
      at 100 Hz in the registration; with another ``flight_duration`` or ``frame_skip`` pass
      ``max_episode_steps=env.flight_steps``).

    ## Info

    ``reward_<term>``; ``attitude_error`` (rad, geodesic), ``attitude_error_vec`` (rad,
    body frame), ``target_angle`` (rad), ``target_axis`` (body frame at the start),
    ``twist_error`` (rad, the error's component about z_b), ``tail_pitch``, ``tail_yaw``
    (rad), ``tail_ext`` (m), ``angular_momentum`` (kg m^2/s, norm), ``flight_over``,
    ``time`` (s), ``physics_error``.

    ## Arguments

    | Parameter                 | Type  | Default     | Description |
    |---------------------------|-------|-------------|-------------|
    | ``xml_file``              | str   | ``"tail3d/scene.xml"`` | model |
    | ``frame_skip``            | int   | 20          | physics steps (0.5 ms) per control step: 100 Hz |
    | ``flight_duration``       | float | 0.5         | flight time, s |
    | ``max_target_angle``      | float | pi/2        | largest commanded rotation, rad (at most pi) |
    | ``axis_distribution``     | str   | ``"sphere"``| ``sphere``, ``driven`` (axes in the x_b-y_b plane) or ``twist`` (z_b) |
    | ``random_initial_attitude`` | bool | True       | uniform initial attitude, else the identity |
    | ``tail_offset``           | float | 0.0         | d5 of eq. (157): body COM to tail pivot along z_b, m |
    | ``motor_actions``         | bool  | False       | actions 0-1 in the mechanism's motor space |
    | ``mechanism_ratio``       | float | 1.0         | w / r of the tail mechanism, eq. (174) (``motor_actions``) |
    | ``attitude_weight``       | float | 1.0         | weight of ``reward_attitude`` |
    | ``ctrl_cost_weight``      | float | 0.05        | weight of the control cost |
    | ``joint_limit_weight``    | float | 1.0         | weight of the joint-limit cost |
    | ``terminal_weight``       | float | 50.0        | weight of ``reward_terminal`` |
    | ``terminal_tolerance``    | float | 0.03        | width of the terminal reward, rad (1.7 deg) |
    | ``reset_noise_scale``     | float | 0.01        | half-width of the tail-joint reset noise |
    | ``render_mode``, ``width``, ``height`` | | | as in ``VerticalHop-v0`` |
    | ``camera_name``           | str   | None: ``"track"`` | ``track`` (follows the robot) or ``fixed`` |
    | ``camera_id``             | int   | None        | as in ``VerticalHop-v0`` |
    | ``realism``   | str, ``Realism`` or dict | ``"ideal"`` | as in ``VerticalHop-v0`` (``"hardware"``: this robot's estimated levels) |

    ## Version History

    - v0: initial version (hopper_envs 0.1.0).
    - v0, hopper_envs 0.2.0: ``realism`` added (default ``"ideal"``: the same episodes as
      before, bit for bit).
    """

    #: the robot, for its realism presets (``hopper_envs.realism.presets``)
    robot = "tail3d"

    start_keyframe = "flight"
    default_camera_name = "track"
    command_name = "target_angle"
    reward_term_names = ("attitude", "ctrl", "joint_limit", "terminal")
    observation_layout = _OBSERVATION
    #: observation field -> sensor class of the measured fields (``realism``); the
    #: others (commands, clocks, counters) are exact
    sensor_classes = {"body_rotation": "imu_attitude", "body_angular_velocity": "imu_rate",
        "tail_state": "encoder", "tail_rates": "encoder_rate",
        "attitude_error": "imu_attitude"}

    def __init__(
        self,
        xml_file: str = _DEFAULT_XML,
        frame_skip: int = 20,
        flight_duration: float = 0.5,
        max_target_angle: float = math.pi / 2,
        axis_distribution: str = "sphere",
        random_initial_attitude: bool = True,
        tail_offset: float = 0.0,
        motor_actions: bool = False,
        mechanism_ratio: float = 1.0,
        attitude_weight: float = 1.0,
        ctrl_cost_weight: float = 0.05,
        joint_limit_weight: float = 1.0,
        terminal_weight: float = 50.0,
        terminal_tolerance: float = 0.03,
        reset_noise_scale: float = 0.01,
        render_mode: str | None = None,
        width: int = DEFAULT_SIZE,
        height: int = DEFAULT_SIZE,
        camera_name: str | None = None,
        default_camera_config: dict[str, float] | None = None,
        camera_id: int | None = None,
        realism: Any = "ideal",
    ):
        self._init_kwargs = {k: v for k, v in locals().items() if k not in ("self", "__class__")}
        check_positive("flight_duration", flight_duration)
        check_positive("max_target_angle", max_target_angle)
        if max_target_angle > math.pi:
            raise ValueError(f"max_target_angle must be at most pi, got {max_target_angle!r}")
        if axis_distribution not in AXIS_DISTRIBUTIONS:
            raise ValueError(f"axis_distribution must be one of {AXIS_DISTRIBUTIONS}, "
                             f"got {axis_distribution!r}")
        for name in ("random_initial_attitude", "motor_actions"):
            if not isinstance(locals()[name], (bool, np.bool_)):
                raise ValueError(f"{name} must be a bool, got {locals()[name]!r}")
        if isinstance(tail_offset, bool) or not isinstance(tail_offset, (int, float)) \
                or not math.isfinite(tail_offset):
            raise ValueError(f"tail_offset must be a finite number, got {tail_offset!r}")
        check_positive("mechanism_ratio", mechanism_ratio)
        if mechanism_ratio >= 2.0:
            raise ValueError(f"mechanism_ratio must be < 2 (w < 2r), got {mechanism_ratio!r}")
        for name in ("attitude_weight", "ctrl_cost_weight", "joint_limit_weight",
                     "terminal_weight"):
            check_nonnegative(name, locals()[name])
        check_positive("terminal_tolerance", terminal_tolerance)
        self._flight_duration = float(flight_duration)
        self._max_target_angle = float(max_target_angle)
        self._axis_distribution = axis_distribution
        self._random_attitude = bool(random_initial_attitude)
        self._tail_offset = float(tail_offset)
        self._motor_actions = bool(motor_actions)
        self._mechanism_ratio = float(mechanism_ratio)
        self._weights = {"attitude": float(attitude_weight), "ctrl": float(ctrl_cost_weight),
                         "joint_limit": float(joint_limit_weight),
                         "terminal": float(terminal_weight)}
        self._terminal_tolerance = float(terminal_tolerance)
        super().__init__(
            xml_file=xml_file, frame_skip=frame_skip, reset_noise_scale=reset_noise_scale,
            render_mode=render_mode, width=width, height=height, camera_name=camera_name,
            default_camera_config=default_camera_config, camera_id=camera_id,
            realism=realism,
        )

    # -- model ---------------------------------------------------------------------------
    def _initialize_simulation(self):
        model, data = super()._initialize_simulation()
        model.body_pos[model.body("tail").id, 2] = self._tail_offset
        return model, data

    @property
    def flight_steps(self) -> int:
        """Control steps in one flight (at the defaults, the registered time limit)."""
        return int(round(self._flight_duration / self.dt))

    @property
    def flight_duration(self) -> float:
        """Flight time, s."""
        return self._flight_duration

    # -- commands ------------------------------------------------------------------------
    @property
    def command_range(self) -> tuple[float, float]:
        """(low, high) of ``target_angle``, rad."""
        return 0.0, self._max_target_angle

    def command_options(self, fraction: float) -> dict[str, float]:
        """``reset`` options that fix ``target_angle`` at ``fraction`` (0..1) of its range
        (the axis is still drawn)."""
        return {"target_angle": float(fraction) * self._max_target_angle}

    def _sample_axis(self) -> np.ndarray:
        rng = self.np_random
        if self._axis_distribution == "twist":
            return np.array([0.0, 0.0, 1.0 if rng.uniform() < 0.5 else -1.0])
        if self._axis_distribution == "driven":
            phi = rng.uniform(0.0, 2.0 * math.pi)
            return np.array([math.cos(phi), math.sin(phi), 0.0])
        axis = rng.normal(size=3)
        return axis / np.linalg.norm(axis)

    def sample_command(self) -> dict[str, Any]:
        angle = float(self.np_random.uniform(0.0, self._max_target_angle))
        return {"target_angle": angle, "target_axis": self._sample_axis()}

    def command_from_options(self, options: dict | None) -> dict[str, Any] | None:
        options = check_reset_options(options, ["target_angle", "target_axis"])
        command = {}
        if "target_angle" in options:
            command["target_angle"] = check_command_value(
                "target_angle", options["target_angle"], 0, self._max_target_angle,
                "rad (max_target_angle)")
        if "target_axis" in options:
            try:
                axis = np.asarray(options["target_axis"], dtype=float)
            except (TypeError, ValueError):
                axis = np.full(1, np.nan)
            norm = float(np.linalg.norm(axis)) if axis.shape == (3,) else math.nan
            if not (math.isfinite(norm) and norm > 1e-9):
                raise ValueError(f"reset options: target_axis={options['target_axis']!r} "
                                 "must be a finite nonzero 3-vector")
            command["target_axis"] = axis / norm
        return command or None

    # -- reset ---------------------------------------------------------------------------
    def start_state(self) -> tuple[np.ndarray, np.ndarray]:
        qpos, qvel = super().start_state()
        # the rise of apply_reset_noise (the drawn attitude, with random_initial_attitude,
        # is a draw, not noise: init_qpos keeps the keyframe's)
        root = self.model.jnt_dofadr[self.model.joint("root").id]
        qvel[root:root + 3] = (0.0, 0.0, 0.5 * self._gravity * self._flight_duration)
        return qpos, qvel

    def apply_reset_noise(self) -> None:
        p = self.physics
        if self._random_attitude:
            quat = self.np_random.normal(size=4)
            p.set_body_quat(quat / np.linalg.norm(quat))
        s = self._reset_noise_scale
        low, high = p.tail_range[:, 0], p.tail_range[:, 1]
        tail = np.clip(p.tail_state() + self.np_random.uniform(-s, s, size=3), low, high)
        p.set_tail_state(tail)
        self.data.ctrl[:] = tail  # the servos hold the tail where it starts
        rise = 0.5 * self._gravity * self._flight_duration  # m/s: the arc ends where it began
        p.set_linear_velocity(np.array([0.0, 0.0, rise]))

    # -- actions -------------------------------------------------------------------------
    def begin_step(self, action):
        if not self._motor_actions:
            return super().begin_step(action)
        clipped = clip_action(action, self._action_shape)
        return super().begin_step(np.array([*self._hinge_actions(clipped), clipped[2]]))

    def _hinge_actions(self, action) -> tuple[float, float]:
        """The hinges' (pitch, yaw) normalised actions of the motor action ``action``."""
        half = self.physics.tail_range[_HINGES, 1]
        pitch, yaw = tail_from_motor(action[0] * half[0], action[1] * half[1],
                                     self._mechanism_ratio)
        return (float(np.clip(pitch, -half[0], half[0])) / half[0],
                float(np.clip(yaw, -half[1], half[1])) / half[1])

    # -- task state ----------------------------------------------------------------------
    def setup_task(self) -> None:
        self.physics = Tail3DPhysics(self.model, self.data)
        self._tail_half = 0.5 * np.ptp(self.physics.tail_range, axis=1)
        self._tail_mid = self.physics.tail_range.mean(axis=1)
        self._force_limit = self.model.actuator_forcerange[:, 1].copy()
        self._gravity = self.physics.gravity()

    def init_task(self, command: dict[str, Any] | None = None) -> None:
        if command is None:  # construction: a placeholder until the first reset
            command = {"target_angle": 0.0, "target_axis": np.array([1.0, 0.0, 0.0])}
        # options may fix the angle or the axis alone: the other one is drawn here
        angle = command.get("target_angle")
        if angle is None:
            angle = float(self.np_random.uniform(0.0, self._max_target_angle))
        axis = command.get("target_axis")
        axis = self._sample_axis() if axis is None else np.array(axis, dtype=float)
        rotation = quat_from_axis_angle(axis, angle)
        target = quat_multiply(self.physics.body_quat(), rotation)
        self.task_state = TailReorientState(command={"target_angle": angle}, axis=axis,
                                            target_quat=target, steps=0)
        self._update_attitude()

    def after_restore(self, extra: dict[str, Any]) -> None:
        self._update_attitude()  # re-read from the restored physics

    # -- batch (hopper_envs.envs.vector) -------------------------------------------------
    def batch_view(self, bound: dict[str, np.ndarray], batch, envs: list):
        bound = {**bound, "actuator_force": batch.bind("actuator_force")}
        return batch_copy(self, BatchTail3DPhysics(batch.model, bound), bound["time"])

    # -- per step (floats for one simulation, arrays for a batch: hopper_envs.ops) --------
    def update_task(self) -> None:
        s = self.task_state
        s.steps = s.steps + 1
        self._update_attitude()

    def _update_attitude(self) -> None:
        ops, p, s = self._ops, self.physics, self.task_state
        s.quat = p.body_quat()
        error = quaternion.rotation_vector(ops.unpack(s.target_quat), ops.unpack(s.quat), ops)
        s.error_vec = ops.pack(error)
        s.error = quaternion.norm3(error, ops)
        s.tail = p.tail_state()

    # -- observation, reward, termination ------------------------------------------------
    @property
    def attitude_error(self) -> float:
        """Geodesic attitude error to the target, rad (as of the latest step)."""
        return self.task_state.error

    @property
    def attitude_error_vector(self) -> np.ndarray:
        """Rotation vector from the body to the target attitude, body frame, rad."""
        return self.task_state.error_vec.copy()

    @property
    def target_quat(self) -> np.ndarray:
        """Target attitude, unit quaternion (w, x, y, z), world from body."""
        return self.task_state.target_quat.copy()

    @property
    def time_left(self) -> float:
        """Flight time left, s (0 after the flight)."""
        left = (self.flight_steps - self.task_state.steps) * self.dt
        return self._ops.where(left > 0.0, left, 0.0)

    def observe(self) -> np.ndarray:
        ops, p, s = self._ops, self.physics, self.task_state
        return _OBSERVATION.build(  # components: the builder unpacks them
            body_rotation=quaternion.to_matrix(ops.unpack(s.quat)),
            body_angular_velocity=ops.unpack(p.body_angular_velocity()),
            tail_state=ops.unpack(s.tail), tail_rates=ops.unpack(p.tail_rates()),
            attitude_error=ops.unpack(s.error_vec),
            target_angle=s.command["target_angle"], time_left=self.time_left)

    def reward_terms(self, action: tuple[float, ...], healthy: bool) -> dict[str, float]:
        ops, w, s = self._ops, self._weights, self.task_state
        forces = ops.unpack(self.physics.actuator_force() / self._force_limit)
        normalised = ops.unpack((s.tail[..., _HINGES] - self._tail_mid[_HINGES])
                                / self._tail_half[_HINGES])
        final = s.steps == self.flight_steps
        attitude = w["attitude"] * rewards.reward_geodesic(s.error, ops)
        terminal = w["terminal"] * rewards.gaussian_tracking(
            s.error, self._terminal_tolerance, ops)
        return {
            "attitude": ops.where(healthy, attitude, 0.0),
            "ctrl": -w["ctrl"] * rewards.cost_ctrl(tuple(forces)),
            "joint_limit": -w["joint_limit"] * rewards.cost_joint_limit(
                normalised, _JOINT_LIMIT_MARGIN, ops),
            "terminal": ops.where(final & healthy, terminal, 0.0),
        }

    def is_terminated(self) -> bool:
        return self.task_state.steps < 0  # False (per sub-env in a batch): faults end a flight

    def task_info(self) -> dict[str, Any]:
        ops, s = self._ops, self.task_state
        return {
            "attitude_error": s.error,
            "attitude_error_vec": s.error_vec.copy(),
            "target_angle": s.command["target_angle"],
            "target_axis": s.axis.copy(),
            "twist_error": ops.unpack(s.error_vec)[_TWIST],
            **dict(zip(TAIL_JOINTS, ops.unpack(s.tail))),
            "angular_momentum": quaternion.norm3(
                ops.unpack(self.physics.angular_momentum()), ops),
            "flight_over": s.steps >= self.flight_steps,
            "time": self.data.time,
        }


#: ``gym.make_vec("hopper_envs/TailReorient3D-v0", num_envs=N)``
TailReorient3DVectorEnv = vector_env_class(TailReorient3DEnv)


# -- episode metrics -----------------------------------------------------------------------
# The info keys these read at each step and the table's columns are in the task's row,
# hopper_envs/tasks.py (metric_info_keys, table_metrics).
ATTITUDE_SUCCESS_DEG = 5.0  # deg, TailReorient3D success: error at the end of the flight


def episode_metrics(steps: list[dict], truncated_or_full: bool) -> dict[str, float]:
    """``attitude_error_deg``: geodesic attitude error at the end of the flight (the last
    step); ``time_to_5deg_s``: the first time the error is at most 5 degrees (NaN if never,
    so that the table's mean covers the episodes that get there); ``twist_error_deg``: the
    final error's component about the tail axis z_b; ``falls``: 1 if the episode ended
    early (a physics fault); ``success``: no early end and the final error <= 5 degrees."""
    final = math.degrees(steps[-1]["attitude_error"])
    reached = [s["time"] for s in steps if math.degrees(s["attitude_error"])
               <= ATTITUDE_SUCCESS_DEG]
    falls = 0.0 if truncated_or_full else 1.0
    return {"attitude_error_deg": final,
            "time_to_5deg_s": reached[0] if reached else math.nan,
            "twist_error_deg": abs(math.degrees(steps[-1]["twist_error"])),
            "target_angle_deg": math.degrees(steps[0]["target_angle"]),
            "falls": falls,
            "success": float(falls == 0.0 and final <= ATTITUDE_SUCCESS_DEG)}
