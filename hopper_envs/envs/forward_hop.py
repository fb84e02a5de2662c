"""``ForwardHop-v0``: the planar tailed hopper hops forward at a commanded speed, body
upright; and the task's episode metrics."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from hopper_envs import rewards
from hopper_envs.envs.base import (DEFAULT_SIZE, ObservationLayout, check_nonnegative,
                                   check_positive, check_range)
from hopper_envs.envs.randomization import DynamicsRandomizer, DynamicsRanges
from hopper_envs.envs.tailed_hopper import DEFAULT_XML, TailedHopperEnv, TailedHopperState
from hopper_envs.envs.vector import vector_env_class
from hopper_envs.physics.tailed_hopper import PlanarState

_OBSERVATION = ObservationLayout(
    ("torso_height", "m"), ("forward_velocity_filtered", "m/s"), ("torso_z_velocity", "m/s"),
    ("body_pitch", "rad"), ("body_pitch_rate", "rad/s"), ("hip_angle", "rad"),
    ("hip_rate", "rad/s"), ("leg_deflection", "m"), ("leg_rate", "m/s"),
    ("tail_angle", "rad"), ("tail_rate", "rad/s"), ("foot_contact", "0/1"),
    ("stance_duration", "s"), ("target_speed", "m/s"),
)


@dataclasses.dataclass
class ForwardHopState(TailedHopperState):
    """``TailedHopperState`` with the planar motion and the dynamics draw of
    ``ForwardHop-v0`` (the defaults are placeholders that ``init_task`` replaces).

    Planar motion (every step):
        planar: the step's planar state (``physics.planar_state()``).
        speed_average: the forward velocity filtered over ``speed_filter_time``, m/s.
        fallen: ``is_fallen()`` as of the step.

    Domain randomisation (the episode's draw, re-applied to the model by a restore):
        dr_draw: the drawn factors and friction (``DynamicsRandomizer.draw``).
        dr_info: their physical values, the ``info["dr_*"]`` entries.
    """

    planar: PlanarState | None = None
    speed_average: float = 0.0
    fallen: bool = False
    dr_draw: dict[str, float] = dataclasses.field(default_factory=dict)
    dr_info: dict[str, float] = dataclasses.field(default_factory=dict)


class ForwardHopEnv(TailedHopperEnv):
    r"""
    ## Description

    The tailed hopper of ``assets/tailed_hopper`` free in the sagittal plane: body x, z and
    pitch, an actuated hip and an actuated tail (the tail slide is locked). The task is to
    hop forward at a commanded speed with the body upright. The robot has no leg thrust
    actuator: the hop is kept up by swinging the tail in phase with the spring (energy
    pumping), speed comes from where the foot is placed, and attitude from the hip in
    stance and the tail in flight (Raibert-style hopping, the hopping-robot document's
    sec. 3.2).

    ## Action Space

    ``Box(-1, 1, (2,), float32)``; finite values outside [-1, 1] are clipped.

    | Num | Action      | Scaled to     | Actuator |
    |-----|-------------|---------------|----------|
    | 0   | hip torque  | [-10, 10] N m (``hip_torque_limit``) | ``hip``  |
    | 1   | tail torque | [-10, 10] N m | ``tail`` |

    The hip motor's peak is 20 N m (sized for ``FrontFlip-v0``); hopping uses a task limit
    of 10 N m of it.

    ## Observation Space

    ``Box(-1e10, 1e10, (14,), float64)``; indices by name in ``observation_index``
    (field sizes in ``observation_structure``).

    | Num | Observation                                               | Unit  |
    |-----|-----------------------------------------------------------|-------|
    | 0   | torso height above the touchdown height (``rootz``)        | m     |
    | 1   | torso forward velocity, filtered over ``speed_filter_time`` | m/s |
    | 2   | torso vertical velocity                                   | m/s   |
    | 3   | body pitch (``rooty``), cumulative, positive nose down    | rad   |
    | 4   | body pitch rate                                           | rad/s |
    | 5   | hip angle (``hip``), leg relative to body                 | rad   |
    | 6   | hip rate                                                  | rad/s |
    | 7   | leg spring deflection, negative compressed                | m     |
    | 8   | leg spring rate                                           | m/s   |
    | 9   | tail angle relative to the body, positive up              | rad   |
    | 10  | tail rate                                                 | rad/s |
    | 11  | foot contact flag                                         | 0/1   |
    | 12  | duration of the latest stance (pi/omega before the first) | s     |
    | 13  | commanded forward speed                                   | m/s   |

    ## Rewards

    Additive and weighted; ``reward == sum(info["reward_<term>"])``:

    - ``reward_speed``: ``speed_weight * exp(-((v - v*) / speed_tolerance)^2)``, ``v`` the
      torso's forward velocity averaged over ``speed_filter_time`` (a first-order filter:
      within a hop the velocity swings by about +-0.3 m/s), ``v*`` the command.
    - ``reward_upright``: ``upright_weight * exp(-(pitch / pitch_tolerance)^2)``.
    - ``reward_alive``: ``healthy_reward`` per step, 0 on the step that ends the episode.
    - ``reward_ctrl``: ``-ctrl_cost_weight * sum(action^2)`` on the clipped action.
    - ``reward_fall``: ``-fall_penalty`` on the step the robot falls (``is_fallen``), else
      0 (and always 0 at the default ``fall_penalty = 0``). The alive reward alone values a
      fall at the alive steps it loses within the discount horizon; the penalty makes a
      fall cost what a training metric of falls counts it.

    ## Starting State

    Keyframe ``drop`` (torso 0.08 m above touchdown height, level, at rest) plus uniform
    noise of ``reset_noise_scale`` on every qpos and qvel entry. The command is drawn
    uniformly from ``target_speed_range`` or set with
    ``reset(options={"target_speed": v})``. With domain randomisation enabled, the leg
    stiffness, torso mass, tail mass and friction are drawn from their ranges around the
    nominal model at every reset (never compounding), and reported in ``info["dr_*"]``.

    ## Episode End

    - Termination (``is_fallen``): the body pitch leaves ``[-fall_pitch, fall_pitch]``, the
      torso touches the floor, or the torso drops ``fall_height`` below its touchdown
      height; or a physics fault (``info["physics_error"]``).
    - Truncation: 10 s (5000 steps) through ``max_episode_steps`` in the registration.

    ## Info

    ``reward_<term>``; ``phase``, ``hop_count``, ``stance_duration`` (s), ``x_position``
    (m), ``forward_speed`` and ``forward_speed_filtered`` (m/s), ``body_pitch`` (rad), ``target_speed``, ``fallen``,
    ``last_apex_height`` (m, 0 until the first apex), ``time`` (s), ``dr_leg_stiffness``
    (N/m), ``dr_body_mass``, ``dr_tail_mass`` (kg), ``dr_friction``, ``physics_error``.

    ## Arguments

    | Parameter                   | Type  | Default       | Description |
    |-----------------------------|-------|---------------|-------------|
    | ``xml_file``                | str   | ``"tailed_hopper/scene.xml"`` | model |
    | ``frame_skip``              | int   | 8             | physics steps (0.25 ms) per control step: 500 Hz |
    | ``target_speed_range``      | pair  | (0.0, 1.0)    | commanded forward speed, m/s |
    | ``speed_weight``            | float | 1.0           | weight of ``reward_speed`` |
    | ``speed_tolerance``         | float | 0.1           | width of the speed reward, m/s |
    | ``speed_filter_time``       | float | 0.3           | time constant of the forward-speed filter, s |
    | ``upright_weight``          | float | 0.25          | weight of ``reward_upright`` |
    | ``pitch_tolerance``         | float | 0.25          | width of the upright reward, rad |
    | ``healthy_reward``          | float | 0.5           | per-step alive reward |
    | ``ctrl_cost_weight``        | float | 0.05          | weight of the control cost |
    | ``fall_penalty``            | float | 0.0           | reward lost on the step of a fall |
    | ``fall_pitch``              | float | 0.8           | pitch beyond which the robot has fallen, rad |
    | ``fall_height``             | float | 0.12          | torso drop below touchdown height that counts as a fall, m |
    | ``hip_torque_limit``        | float | 10.0          | task limit on the hip torque, N m (at most the motor's 20) |
    | ``leg_stiffness_scale_range`` | pair | (1, 1)      | factor on k drawn per episode |
    | ``body_mass_scale_range``   | pair  | (1, 1)        | factor on the torso mass and inertia |
    | ``tail_mass_scale_range``   | pair  | (1, 1)        | factor on the tail mass |
    | ``friction_range``          | pair or None | None   | foot-floor friction coefficient drawn per episode |
    | ``reset_noise_scale``       | float | 0.01          | half-width of the reset noise |
    | ``render_mode``, ``width``, ``height``, ``camera_name``, ``camera_id`` | | | as in ``VerticalHop-v0`` |
    | ``realism``   | str, ``Realism`` or dict | ``"ideal"`` | as in ``VerticalHop-v0`` (``"hardware"``: this robot's estimated levels) |

    ## Version History

    - v0: initial version (hopper_envs 0.1.0). ``fall_penalty`` and ``reward_fall`` added
      later in v0, default 0: the rewards are those of before, bit for bit.
    - v0, hopper_envs 0.2.0: ``realism`` added (default ``"ideal"``: the same episodes as
      before, bit for bit).
    """

    locked_joints = ("tail_slide",)
    start_keyframe = "drop"
    command_name = "target_speed"
    reward_term_names = ("speed", "upright", "alive", "ctrl", "fall")
    observation_layout = _OBSERVATION
    #: observation field -> sensor class of the measured fields (``realism``); the
    #: others (commands, clocks, counters) are exact
    sensor_classes = {"torso_height": "position_estimate",
        "forward_velocity_filtered": "velocity_estimate",
        "torso_z_velocity": "velocity_estimate", "body_pitch": "imu_attitude",
        "body_pitch_rate": "imu_rate", "hip_angle": "encoder", "hip_rate": "encoder_rate",
        "leg_deflection": "encoder", "leg_rate": "encoder_rate", "tail_angle": "encoder",
        "tail_rate": "encoder_rate", "foot_contact": "contact"}
    state_type = ForwardHopState

    def __init__(
        self,
        xml_file: str = DEFAULT_XML,
        frame_skip: int = 8,
        target_speed_range: tuple[float, float] = (0.0, 1.0),
        speed_weight: float = 1.0,
        speed_tolerance: float = 0.1,
        speed_filter_time: float = 0.3,
        upright_weight: float = 0.25,
        pitch_tolerance: float = 0.25,
        healthy_reward: float = 0.5,
        ctrl_cost_weight: float = 0.05,
        fall_penalty: float = 0.0,
        fall_pitch: float = 0.8,
        fall_height: float = 0.12,
        hip_torque_limit: float = 10.0,
        leg_stiffness_scale_range: tuple[float, float] = (1.0, 1.0),
        body_mass_scale_range: tuple[float, float] = (1.0, 1.0),
        tail_mass_scale_range: tuple[float, float] = (1.0, 1.0),
        friction_range: tuple[float, float] | None = None,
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
        target_speed_range = check_range("target_speed_range", target_speed_range)
        for name in ("speed_weight", "upright_weight", "healthy_reward", "ctrl_cost_weight",
                     "fall_penalty", "fall_height"):
            check_nonnegative(name, locals()[name])
        for name in ("speed_tolerance", "speed_filter_time", "pitch_tolerance", "fall_pitch",
                     "hip_torque_limit"):
            check_positive(name, locals()[name])
        self._weights = {"speed": float(speed_weight), "upright": float(upright_weight),
                         "alive": float(healthy_reward), "ctrl": float(ctrl_cost_weight),
                         "fall": float(fall_penalty)}
        self._speed_tolerance = float(speed_tolerance)
        self._speed_filter_time = float(speed_filter_time)
        self._pitch_tolerance = float(pitch_tolerance)
        self._fall_pitch, self._fall_height = float(fall_pitch), float(fall_height)
        self._dr_ranges = DynamicsRanges.checked(
            leg_stiffness_scale_range=leg_stiffness_scale_range,
            body_mass_scale_range=body_mass_scale_range,
            tail_mass_scale_range=tail_mass_scale_range, friction_range=friction_range)
        try:
            super().__init__(
                command_range=target_speed_range, xml_file=xml_file, frame_skip=frame_skip,
                reset_noise_scale=reset_noise_scale, render_mode=render_mode, width=width,
                height=height, camera_name=camera_name,
                default_camera_config=default_camera_config, camera_id=camera_id,
                realism=realism, actuator_limits={"hip": hip_torque_limit},
            )
        except ValueError as exc:
            if "actuator_limits" not in str(exc):
                raise
            raise ValueError(f"hip_torque_limit={hip_torque_limit!r}: {exc}") from exc

    @property
    def target_speed(self) -> float:
        """Commanded forward speed, m/s."""
        return self.command["target_speed"]

    # -- task state ----------------------------------------------------------------------
    def setup_task(self) -> None:
        super().setup_task()
        self._randomizer = DynamicsRandomizer(self.model, self._dr_ranges)
        #: the draw the model has now (nominal until a reset draws one)
        self._dr_draw = self._randomizer.draw_nominal()
        # the speed filter's blend per control step
        self._speed_blend = min(1.0, self.dt / self._speed_filter_time)

    def init_task(self, command: dict[str, float] | None = None) -> None:
        super().init_task(command)
        s = self.task_state
        s.dr_draw, s.dr_info = self._dr_draw, self._randomizer.info(self._dr_draw)
        s.speed_average = self.physics.torso_x_velocity()
        self._update_planar()

    def randomize_dynamics(self) -> None:
        if self._randomizer.enabled:
            self._dr_draw = self._randomizer.draw(self.np_random)
            self._randomizer.apply(self.data, self._dr_draw)
            self.physics.refresh_constants()

    def after_restore(self, extra: dict[str, Any]) -> None:
        self._dr_draw = self.task_state.dr_draw
        if self._randomizer.enabled:
            self._randomizer.apply(self.data, self._dr_draw)
            self.physics.refresh_constants()

    def update_task(self) -> None:
        super().update_task()
        self._update_planar()

    def _update_planar(self) -> None:
        s = self.task_state
        planar = s.planar = self.physics.planar_state()
        s.speed_average += self._speed_blend * (planar.torso_x_velocity - s.speed_average)
        s.fallen = self._check_fallen()

    # -- observation, reward, termination ------------------------------------------------
    def observe(self) -> np.ndarray:
        state = self.task_state
        s, planar = state.hop, state.planar
        return _OBSERVATION.build(
            torso_height=s.torso_height, forward_velocity_filtered=state.speed_average,
            torso_z_velocity=s.torso_z_velocity, body_pitch=planar.body_pitch,
            body_pitch_rate=planar.body_pitch_rate, hip_angle=planar.hip_angle,
            hip_rate=planar.hip_rate, leg_deflection=s.leg_deflection, leg_rate=s.leg_rate,
            tail_angle=s.tail_angle, tail_rate=s.tail_rate,
            foot_contact=s.foot_contact * 1.0,
            stance_duration=self.stance_estimate, target_speed=state.command["target_speed"])

    def is_fallen(self) -> bool:
        """Body pitch beyond ``fall_pitch``, torso on the floor, or torso too low (as of the
        latest step)."""
        return self.task_state.fallen

    def _check_fallen(self) -> bool:
        s = self.task_state
        return ((abs(s.planar.body_pitch) > self._fall_pitch)
                | (s.hop.torso_height < -self._fall_height)
                | self.physics.torso_touches_ground())

    def reward_terms(self, action: tuple[float, ...], healthy: bool) -> dict[str, float]:
        ops, w, s = self._ops, self._weights, self.task_state
        healthy = healthy & (self.is_fallen() ^ True)
        speed_error = s.speed_average - s.command["target_speed"]
        return {
            "speed": w["speed"] * rewards.gaussian_tracking(speed_error, self._speed_tolerance,
                                                            ops),
            "upright": w["upright"] * rewards.gaussian_tracking(s.planar.body_pitch,
                                                                self._pitch_tolerance, ops),
            "alive": w["alive"] * rewards.reward_alive(healthy),
            "ctrl": -w["ctrl"] * rewards.cost_ctrl(action),
            "fall": -w["fall"] * (self.is_fallen() * 1.0),
        }

    def is_terminated(self) -> bool:
        return self.is_fallen()

    def task_info(self) -> dict[str, Any]:
        s = self.task_state
        hops, planar = s.hops, s.planar
        return {
            "phase": hops.phase,
            "hop_count": hops.hop_count,
            "stance_duration": self.stance_estimate,
            "x_position": self.physics.torso_x(),
            "forward_speed": planar.torso_x_velocity,
            "forward_speed_filtered": s.speed_average,
            "body_pitch": planar.body_pitch,
            "target_speed": s.command["target_speed"],
            "fallen": self.is_fallen(),
            "last_apex_height": self._ops.where(hops.hop_count > 0, hops.last_apex, 0.0),
            "time": self.data.time,
            **s.dr_info,
        }


#: ``gym.make_vec("hopper_envs/ForwardHop-v0", num_envs=N)``
ForwardHopVectorEnv = vector_env_class(ForwardHopEnv)


# -- episode metrics -----------------------------------------------------------------------
# The info keys these read at each step and the table's columns are in the task's row,
# hopper_envs/tasks.py (metric_info_keys, table_metrics).
SPEED_SUCCESS = 0.1  # m/s, ForwardHop success: speed error at most this, and no fall


def episode_metrics(steps: list[dict], truncated_or_full: bool) -> dict[str, float]:
    """``speed_error_mps``: |mean forward speed over the second half of the episode -
    command| (the torso's displacement over that half divided by its duration);
    ``pitch_rms_rad``: RMS body pitch over the episode; ``falls``: 1 if it ended early;
    ``success``: no fall and ``speed_error_mps <= 0.1``."""
    command = steps[0]["target_speed"]
    half = len(steps) // 2
    first, last = steps[half], steps[-1]
    duration = last["time"] - first["time"]
    speed = (last["x_position"] - first["x_position"]) / duration if duration > 0 else 0.0
    error = abs(speed - command)
    pitch = float(np.sqrt(np.mean(np.square([s["body_pitch"] for s in steps]))))
    falls = 0.0 if truncated_or_full else 1.0
    return {"speed_error_mps": float(error), "mean_speed_mps": float(speed),
            "pitch_rms_rad": pitch, "falls": falls,
            "hops": float(steps[-1]["hop_count"]),
            "success": float(falls == 0.0 and error <= SPEED_SUCCESS)}
