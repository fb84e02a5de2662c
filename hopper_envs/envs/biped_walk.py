"""Walking tasks of the RABBIT 5-link biped (``assets/rabbit``): ``BipedWalkHZD-v0`` and
``BipedWalkHZDPerturbed-v0`` (pushes and dynamics randomisation); and their episode
metrics."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from hopper_envs import rewards
from hopper_envs.envs.base import (DEFAULT_SIZE, HopperEnvBase, ObservationLayout, ObsField,
                                   ScalarCommandMixin, check_nonnegative, check_positive,
                                   check_range)
from hopper_envs.envs.pushes import BatchPushes, PushSchedule
from hopper_envs.envs.randomization import LinkMassFrictionRandomizer
from hopper_envs.envs.task import TaskState
from hopper_envs.envs.batch_state import batch_copy
from hopper_envs.envs.vector import vector_env_class
from hopper_envs.physics.rabbit import ACTUATED, BatchRabbitPhysics, RabbitPhysics

_DEFAULT_XML = "rabbit/scene.xml"
_LINKS = ("torso", "femur1", "tibia1", "femur2", "tibia2")
#: theta+ and theta- (rad) of the 0.8 m/s designed gait (baselines/hzd/gaits/walk_0.80.json):
#: the stance leg's absolute angle just after and just before an impact
NOMINAL_PHASE_RANGE = (-0.288370, 0.360120)
_KNEE_FALL_HEIGHT = 0.05  # m, a knee this close to the floor is a fall
_STANCE_SWITCH_PHASE = 0.5  # 1, the swing foot's touchdown switches legs past this phase

_OBSERVATION = ObservationLayout(
    ObsField("joint_angles", "rad", ACTUATED),
    ObsField("joint_rates", "rad/s", tuple(f"{name}_rate" for name in ACTUATED)),
    ("torso_pitch", "rad"), ("torso_pitch_rate", "rad/s"), ("hip_height", "m"),
    ("hip_x_velocity", "m/s"), ("hip_z_velocity", "m/s"), ("stance_leg", "0/1"),
    ("phase", "1"), ("forward_velocity_filtered", "m/s"), ("target_speed", "m/s"),
)


@dataclasses.dataclass
class BipedWalkState(TaskState):
    """The episode state of ``BipedWalkHZD-v0`` (``BipedWalkHZDEnv.task_state``). The push
    schedule is not in it: it stays with each single env, on its generator (a snapshot
    keeps it through ``snapshot_extra``).

    Gait (advanced every step):
        stance: the stance leg, 0 (leg 1) or 1 (leg 2).
        step_count: stance switches since the reset.
        last_step_time: the time of the latest switch (the reset's before the first), s.
        speed_average: the hip's forward velocity filtered over ``speed_filter_time``, m/s.

    Episode constants (from the episode's model; the draw is re-applied by a restore):
        total_mass: the robot's mass, kg.
        dr_draw: the dynamics draw (``LinkMassFrictionRandomizer.draw``).
        dr_info: its physical values, the ``info["dr_*"]`` entries.

    Per-step quantities (from the physics after each step, shared by the observation,
    reward, termination and info; the defaults are placeholders until ``init_task``
    computes them):
        phase: the stance leg's normalised phase.
        pitch: the torso pitch, rad.
        hip_height: the hip height above the floor, m.
        fallen: ``is_fallen()``.
        stalled: ``is_stalled()``.
    """

    stance: int
    step_count: int
    last_step_time: float
    speed_average: float
    total_mass: float
    dr_draw: dict[str, float]
    dr_info: dict[str, float]
    phase: float = 0.0
    pitch: float = 0.0
    hip_height: float = 0.0
    fallen: bool = False
    stalled: bool = False


class BipedWalkHZDEnv(ScalarCommandMixin, HopperEnvBase):
    r"""
    ## Description

    RABBIT (``assets/rabbit``): a planar 5-link biped with point feet, a torso, two femurs
    and two tibias, free in the sagittal plane (hip x, z and torso pitch), with actuated
    hips and knees (150 N m, gear-reflected armature 0.83 kg m^2). The task is to walk
    forward at a commanded speed with the torso upright. The baseline
    (``baselines.hzd.HZDController``) enforces virtual constraints designed offline by a
    periodic-orbit optimisation (hybrid zero dynamics).

    ## Action Space

    ``Box(-1, 1, (4,), float32)``: torques of ``hip1``, ``knee1``, ``hip2``, ``knee2``, each
    scaled to [-150, 150] N m; finite values outside [-1, 1] are clipped.

    ## Observation Space

    ``Box(-1e10, 1e10, (17,), float64)``; indices by name in ``observation_index``
    (field sizes in ``observation_structure``).

    | Num | Observation                                                   | Unit  |
    |-----|---------------------------------------------------------------|-------|
    | 0-3 | joint angles hip1, knee1, hip2, knee2 (hips to the torso, knees to the femur) | rad |
    | 4-7 | joint rates                                                   | rad/s |
    | 8   | torso pitch (0 upright, positive leaning forward)             | rad   |
    | 9   | torso pitch rate                                              | rad/s |
    | 10  | hip height above the floor                                    | m     |
    | 11  | hip forward velocity                                          | m/s   |
    | 12  | hip vertical velocity                                         | m/s   |
    | 13  | stance-leg flag: 0 leg 1, 1 leg 2                             | 0/1   |
    | 14  | normalised phase ``s = (theta - theta+) / (theta- - theta+)``, ``theta = pitch + hip_s + knee_s / 2`` the stance leg's absolute angle, ``(theta+, theta-) = phase_range`` | 1 |
    | 15  | hip forward velocity, filtered over ``speed_filter_time``     | m/s   |
    | 16  | commanded forward speed                                       | m/s   |

    ## Rewards

    Additive and weighted; ``reward == sum(info["reward_<term>"])``:

    - ``reward_speed``: ``speed_weight * exp(-((v - v*) / speed_tolerance)^2)``, ``v`` the
      filtered hip velocity (obs 15), ``v*`` the command.
    - ``reward_upright``: ``upright_weight * exp(-(pitch / pitch_tolerance)^2)``.
    - ``reward_torque``: ``-torque_cost_weight * sum(action^2)`` on the clipped action.
    - ``reward_alive``: ``healthy_reward`` per step, 0 on the step that ends the episode.
    - ``reward_fall``: ``-fall_penalty`` on the step that ends the episode early (a fall, a
      stall or a physics fault), else 0 (and always 0 at the default ``fall_penalty = 0``).
      The alive reward alone values an early end at the alive steps it loses within the
      discount horizon; the penalty makes it cost more.

    ## Starting State

    Keyframe ``gait_start``: the post-impact state of the designed 0.8 m/s gait's Poincaré fixed
    point (leg 1 in stance), plus uniform noise of ``reset_noise_scale`` on every qpos and
    qvel entry. The command is drawn uniformly from ``target_speed_range`` or set with
    ``reset(options={"target_speed": v})``. With domain randomisation on, each link's mass
    (and inertia) and the foot-floor friction are drawn around the nominal model at every
    reset, never compounding (``info["dr_*"]``).

    ## Stance leg

    The stance leg switches when the swing foot touches the floor (its touch sensor) with
    the phase past 0.5; ``info["step_count"]`` counts the switches.

    ## Episode End

    - Termination: a fall (``is_fallen``: hip height below ``fall_height``, ``|pitch| >
      fall_pitch``, or a knee within 0.05 m of the floor), a stall (``is_stalled``: no
      step, i.e. no stance switch, for ``stall_time`` s: the robot stopped walking, e.g.
      standing in double support after a push), or a physics fault
      (``info["physics_error"]``).
    - Truncation: 20 s (5000 steps) through ``max_episode_steps`` in the registration.

    ## Info

    ``reward_<term>``; ``stance_leg``, ``step_count``, ``phase``, ``x_position`` (hip, m),
    ``forward_speed`` and ``forward_speed_filtered`` (m/s), ``torso_pitch`` (rad),
    ``hip_height`` (m), ``joint_power`` (sum of |torque x rate|, W), ``total_mass`` (kg),
    ``gravity`` (the model's, m/s^2),
    ``target_speed``, ``fallen``, ``stalled``, ``time`` (s), ``push_force`` (N, the
    horizontal force on the torso during the coming step), ``push_count``,
    ``dr_<link>_mass`` (kg), ``dr_friction``, ``physics_error``.

    ## Arguments

    | Parameter              | Type  | Default        | Description |
    |------------------------|-------|----------------|-------------|
    | ``xml_file``           | str   | ``"rabbit/scene.xml"`` | model |
    | ``frame_skip``         | int   | 4              | physics steps (1 ms) per control step: 250 Hz |
    | ``target_speed_range`` | pair  | (0.6, 1.0)     | commanded speed, m/s (the designed gaits span 0.6-1.0) |
    | ``speed_weight``       | float | 1.0            | weight of ``reward_speed`` |
    | ``speed_tolerance``    | float | 0.1            | width of the speed reward, m/s |
    | ``speed_filter_time``  | float | 0.5            | time constant of the speed filter, s |
    | ``upright_weight``     | float | 0.25           | weight of ``reward_upright`` |
    | ``pitch_tolerance``    | float | 0.5            | width of the upright reward, rad |
    | ``torque_cost_weight`` | float | 0.01           | weight of the torque cost |
    | ``healthy_reward``     | float | 1.0            | per-step alive reward |
    | ``fall_penalty``       | float | 0.0            | reward lost on the step that ends the episode early |
    | ``fall_height``        | float | 0.55           | hip height below which the robot has fallen, m |
    | ``fall_pitch``         | float | 1.0            | torso pitch beyond which it has fallen, rad |
    | ``stall_time``         | float | 1.5            | time without a step that ends the episode, s (the gaits step every 0.56-0.71 s) |
    | ``phase_range``        | pair  | (-0.288, 0.360)| (theta+, theta-) of the phase observation, rad |
    | ``push_force_range``   | pair  | (0, 0)         | magnitude of the random horizontal pushes on the torso, N |
    | ``push_duration``      | float | 0.1            | duration of a push, s |
    | ``push_interval_range``| pair  | (2, 4)         | time between push starts, s |
    | ``link_mass_scale_range`` | pair | (1, 1)       | factor on each link's mass, drawn per link and episode |
    | ``friction_range``     | pair or None | None    | foot-floor friction coefficient drawn per episode |
    | ``reset_noise_scale``  | float | 0.005          | half-width of the reset noise |
    | ``render_mode``, ``width``, ``height``, ``camera_name``, ``camera_id`` | | | as in the other envs (``side`` tracks the robot) |
    | ``realism``   | str, ``Realism`` or dict | ``"ideal"`` | as in ``VerticalHop-v0`` (``"hardware"``: this robot's estimated levels) |

    ## Version History

    - v0: initial version (hopper_envs 0.1.0). ``fall_penalty`` and ``reward_fall`` added
      later (0 by default: the same rewards as before).
    - v0, hopper_envs 0.2.0: ``realism`` added (default ``"ideal"``: the same episodes as
      before, bit for bit).
    """

    #: the robot, for its realism presets (``hopper_envs.realism.presets``)
    robot = "rabbit"

    start_keyframe = "gait_start"
    command_name = "target_speed"
    reward_term_names = ("speed", "upright", "torque", "alive", "fall")
    observation_layout = _OBSERVATION
    #: observation field -> sensor class of the measured fields (``realism``); the
    #: others (commands, clocks, counters) are exact
    sensor_classes = {"joint_angles": "encoder", "joint_rates": "encoder_rate",
        "torso_pitch": "imu_attitude", "torso_pitch_rate": "imu_rate",
        "hip_height": "position_estimate", "hip_x_velocity": "velocity_estimate",
        "hip_z_velocity": "velocity_estimate", "stance_leg": "contact",
        "forward_velocity_filtered": "velocity_estimate"}

    def __init__(
        self,
        xml_file: str = _DEFAULT_XML,
        frame_skip: int = 4,
        target_speed_range: tuple[float, float] = (0.6, 1.0),
        speed_weight: float = 1.0,
        speed_tolerance: float = 0.1,
        speed_filter_time: float = 0.5,
        upright_weight: float = 0.25,
        pitch_tolerance: float = 0.5,
        torque_cost_weight: float = 0.01,
        healthy_reward: float = 1.0,
        fall_penalty: float = 0.0,
        fall_height: float = 0.55,
        fall_pitch: float = 1.0,
        stall_time: float = 1.5,
        phase_range: tuple[float, float] = NOMINAL_PHASE_RANGE,
        push_force_range: tuple[float, float] = (0.0, 0.0),
        push_duration: float = 0.1,
        push_interval_range: tuple[float, float] = (2.0, 4.0),
        link_mass_scale_range: tuple[float, float] = (1.0, 1.0),
        friction_range: tuple[float, float] | None = None,
        reset_noise_scale: float = 0.005,
        render_mode: str | None = None,
        width: int = DEFAULT_SIZE,
        height: int = DEFAULT_SIZE,
        camera_name: str | None = None,
        default_camera_config: dict[str, float] | None = None,
        camera_id: int | None = None,
        realism: Any = "ideal",
    ):
        self._init_kwargs = {k: v for k, v in locals().items() if k not in ("self", "__class__")}
        self._command_range = check_range("target_speed_range", target_speed_range, 0.0)
        for name in ("speed_weight", "upright_weight", "torque_cost_weight", "healthy_reward",
                     "fall_penalty", "fall_height"):
            check_nonnegative(name, locals()[name])
        for name in ("speed_tolerance", "speed_filter_time", "pitch_tolerance", "fall_pitch",
                     "push_duration", "stall_time"):
            check_positive(name, locals()[name])
        self._weights = {"speed": float(speed_weight), "upright": float(upright_weight),
                         "torque": float(torque_cost_weight), "alive": float(healthy_reward),
                         "fall": float(fall_penalty)}
        self._speed_tolerance = float(speed_tolerance)
        self._speed_filter_time = float(speed_filter_time)
        self._pitch_tolerance = float(pitch_tolerance)
        self._fall_height, self._fall_pitch = float(fall_height), float(fall_pitch)
        self._stall_time = float(stall_time)
        theta_plus, theta_minus = check_range("phase_range", phase_range)
        if theta_minus <= theta_plus:
            raise ValueError(f"phase_range must have theta+ < theta-, got {phase_range!r}")
        self._phase_range = (theta_plus, theta_minus)
        self._pushes = PushSchedule(
            check_range("push_force_range", push_force_range, 0.0), float(push_duration),
            check_range("push_interval_range", push_interval_range, 1e-3))
        self._mass_scale = check_range("link_mass_scale_range", link_mass_scale_range, 1e-6)
        self._friction = None if friction_range is None else check_range(
            "friction_range", friction_range, 1e-6)
        super().__init__(
            xml_file=xml_file, frame_skip=frame_skip, reset_noise_scale=reset_noise_scale,
            render_mode=render_mode, width=width, height=height, camera_name=camera_name,
            default_camera_config=default_camera_config, camera_id=camera_id,
            realism=realism,
        )

    @property
    def target_speed(self) -> float:
        """Commanded forward speed, m/s."""
        return self.command["target_speed"]

    @property
    def stance_leg(self) -> int:
        """The stance leg: 0 (leg 1) or 1 (leg 2)."""
        return self.task_state.stance

    # -- task state ----------------------------------------------------------------------
    def setup_task(self) -> None:
        self.physics = RabbitPhysics(self.model, self.data)
        self._randomizer = LinkMassFrictionRandomizer(
            self.model, _LINKS, ("foot1", "foot2", "floor"), self._mass_scale, self._friction)
        #: the draw the model has now (nominal until a reset draws one)
        self._dr_draw = self._randomizer.draw_nominal()
        # the speed filter's blend per control step
        self._speed_blend = min(1.0, self.dt / self._speed_filter_time)
        self._gravity = self.physics.gravity()

    def init_task(self, command: dict[str, float] | None = None) -> None:
        if command is None:
            command = {self.command_name: float(np.mean(self._command_range))}
        time = self.data.time
        speed = self.physics.hip_velocity()[0]
        self.data.xfrc_applied[:] = 0.0
        self._pushes.reset(self.np_random, time)
        self.task_state = BipedWalkState(
            command=dict(command), stance=0, step_count=0, last_step_time=time,
            speed_average=speed, total_mass=self.physics.total_mass(),
            dr_draw=self._dr_draw, dr_info=self._randomizer.info(self._dr_draw))
        self._refresh()

    def randomize_dynamics(self) -> None:
        if self._randomizer.enabled:
            self._dr_draw = self._randomizer.draw(self.np_random)
            self._randomizer.apply(self.data, self._dr_draw)

    def snapshot_extra(self) -> dict[str, Any]:
        return {"pushes": self._pushes}

    def after_restore(self, extra: dict[str, Any]) -> None:
        self._pushes = extra["pushes"]
        self._dr_draw = self.task_state.dr_draw
        if self._randomizer.enabled:
            self._randomizer.apply(self.data, self._dr_draw)
        self._refresh()

    def update_task(self) -> None:
        p, ops, s = self.physics, self._ops, self.task_state
        swing = 1 - s.stance
        phase = self._phase_of(s.stance)
        switch = p.foot_touch(swing) & (phase > _STANCE_SWITCH_PHASE)
        s.stance = ops.where(switch, swing, s.stance)
        s.step_count = s.step_count + switch
        s.last_step_time = ops.where(switch, self.data.time, s.last_step_time)
        s.speed_average += self._speed_blend * (p.hip_velocity()[0] - s.speed_average)
        self._update_pushes()
        # the phase is the new stance leg's after a switch (in any sub-env: then all anew)
        self._refresh(None if ops.any(switch) else phase)

    def _update_pushes(self) -> None:
        """Advance the push schedule and set the next step's push (a batch view runs each
        sub-env's own schedule, on its own generator)."""
        self._pushes.update(self.np_random, self.data.time, self.data, self.physics.torso_body)

    # -- batch (hopper_envs.envs.vector) -------------------------------------------------
    def batch_view(self, bound: dict[str, np.ndarray], batch, envs: list):
        bound = {**bound, "xpos": batch.bind("xpos"),
                 "actuator_force": batch.bind("actuator_force")}
        view = batch_copy(self, BatchRabbitPhysics(batch.model, bound), bound["time"])
        view._pushes = BatchPushes(envs, bound["time"], bound["xfrc_applied"],
                                     self.physics.torso_body)
        view._update_pushes = view._pushes.update
        return view

    def after_batch_rows(self, ids: list[int] | None) -> None:
        self._pushes.refresh(ids)  # the push schedules of the sub-envs that reset

    def _phase_of(self, stance: int) -> float:
        """The normalised phase with leg ``stance`` in stance (see the observation)."""
        hip, knee = self.physics.leg_joint_angles(stance)
        theta = self.physics.torso_pitch() + hip + 0.5 * knee
        low, high = self._phase_range
        return (theta - low) / (high - low)

    def _refresh(self, phase=None) -> None:
        """Per-step quantities shared by the observation, reward, termination and info
        (``phase``: the stance leg's phase when the caller has it, else computed)."""
        p, s = self.physics, self.task_state
        s.phase = self._phase_of(s.stance) if phase is None else phase
        s.pitch = p.torso_pitch()
        s.hip_height = p.hip_height()
        knees_low = p.lowest_knee_height() < _KNEE_FALL_HEIGHT
        s.fallen = ((s.hip_height < self._fall_height)
                    | (abs(s.pitch) > self._fall_pitch) | knees_low)
        s.stalled = self.data.time - s.last_step_time > self._stall_time

    # -- observation, reward, termination ------------------------------------------------
    def observe(self) -> np.ndarray:
        p, s = self.physics, self.task_state
        vx, vz = p.hip_velocity()
        return _OBSERVATION.build(
            joint_angles=p.joint_angles(), joint_rates=p.joint_rates(),
            torso_pitch=s.pitch, torso_pitch_rate=p.torso_pitch_rate(),
            hip_height=s.hip_height,
            hip_x_velocity=vx, hip_z_velocity=vz, stance_leg=s.stance * 1.0,
            phase=s.phase, forward_velocity_filtered=s.speed_average,
            target_speed=s.command["target_speed"])

    def is_fallen(self) -> bool:
        """Hip below ``fall_height``, torso pitch beyond ``fall_pitch`` or a knee at the
        floor (as of the latest step)."""
        return self.task_state.fallen

    def is_stalled(self) -> bool:
        """No step for ``stall_time`` s (as of the latest step)."""
        return self.task_state.stalled

    def reward_terms(self, action: tuple[float, ...], healthy: bool) -> dict[str, float]:
        ops, w, s = self._ops, self._weights, self.task_state
        healthy = healthy & ((s.fallen | s.stalled) ^ True)
        error = s.speed_average - s.command["target_speed"]
        return {
            "speed": w["speed"] * rewards.gaussian_tracking(error, self._speed_tolerance, ops),
            "upright": w["upright"] * rewards.gaussian_tracking(s.pitch,
                                                                self._pitch_tolerance, ops),
            "torque": -w["torque"] * rewards.cost_ctrl(action),
            "alive": w["alive"] * rewards.reward_alive(healthy),
            "fall": -w["fall"] * ((healthy ^ True) * 1.0),
        }

    def is_terminated(self) -> bool:
        s = self.task_state
        return s.fallen | s.stalled

    def task_info(self) -> dict[str, Any]:
        p, s = self.physics, self.task_state
        return {
            "stance_leg": s.stance,
            "step_count": s.step_count,
            "phase": s.phase,
            "x_position": p.hip_x(),
            "forward_speed": p.hip_velocity()[0],
            "forward_speed_filtered": s.speed_average,
            "torso_pitch": s.pitch,
            "hip_height": s.hip_height,
            "joint_power": p.joint_power(),
            "total_mass": s.total_mass,
            "gravity": self._gravity,
            "target_speed": s.command["target_speed"],
            "fallen": s.fallen,
            "stalled": s.stalled,
            "time": self.data.time,
            "push_force": self._pushes.force,
            "push_count": self._pushes.count,
            **s.dr_info,
        }


class BipedWalkHZDPerturbedEnv(BipedWalkHZDEnv):
    """``BipedWalkHZD-v0`` with random pushes and dynamics randomisation on by default:
    pushes of 40-100 N (either way) for 0.1 s every 1.5-3 s on the torso, each link's
    mass x0.85-1.15, friction 0.5-1.0. Same arguments (any can be overridden)."""

    def __init__(self, push_force_range: tuple[float, float] = (40.0, 100.0),
                 push_interval_range: tuple[float, float] = (1.5, 3.0),
                 link_mass_scale_range: tuple[float, float] = (0.85, 1.15),
                 friction_range: tuple[float, float] | None = (0.5, 1.0), **kwargs):
        super().__init__(push_force_range=push_force_range,
                         push_interval_range=push_interval_range,
                         link_mass_scale_range=link_mass_scale_range,
                         friction_range=friction_range, **kwargs)


#: ``gym.make_vec("hopper_envs/BipedWalkHZD-v0", num_envs=N)``
BipedWalkHZDVectorEnv = vector_env_class(BipedWalkHZDEnv)


#: ``gym.make_vec("hopper_envs/BipedWalkHZDPerturbed-v0", num_envs=N)``
BipedWalkHZDPerturbedVectorEnv = vector_env_class(BipedWalkHZDPerturbedEnv)


# -- episode metrics -----------------------------------------------------------------------
# The info keys these read at each step and the table's columns are in the task's row,
# hopper_envs/tasks.py (metric_info_keys, table_metrics).


def episode_metrics(steps: list[dict], truncated_or_full: bool) -> dict[str, float]:
    """``distance_m``: hip displacement over the episode; ``speed_mps``: that divided by
    the episode's duration; ``speed_error_rel``: |speed - command| / command;
    ``cost_of_transport``: the joints' absolute mechanical work, sum |tau q_dot| dt, over
    m g distance, g the model's gravity ``info["gravity"]`` (nan when the robot did not
    advance); ``falls``: 1 if the episode ended early (a fall, a stall, i.e. no step for
    the env's ``stall_time``, or a physics fault); ``stalled``: 1 if it ended in a stall
    (so its mean over episodes is the fraction of them that stopped walking, where
    ``falls`` counts the stalls too); ``success``: no early end, i.e. walking through the
    whole episode."""
    command = steps[0]["target_speed"]
    times = np.array([s["time"] for s in steps])
    dts = np.diff(np.concatenate([[times[0] - (times[1] - times[0]) if len(times) > 1
                                   else 0.0], times]))
    distance = steps[-1]["x_position"] - steps[0]["x_position"]
    duration = times[-1] - times[0]
    speed = distance / duration if duration > 0 else 0.0
    work = float(np.sum(np.array([s["joint_power"] for s in steps]) * dts))
    weight = steps[0]["total_mass"] * steps[0]["gravity"]
    cot = work / (weight * distance) if distance > 0.05 else math.nan
    falls = 0.0 if truncated_or_full else 1.0
    return {"distance_m": float(distance), "speed_mps": float(speed),
            "speed_error_rel": float(abs(speed - command) / command),
            "cost_of_transport": float(cot), "falls": falls,
            "stalled": float(bool(steps[-1]["stalled"]) and not truncated_or_full),
            "steps": float(steps[-1]["step_count"]), "success": float(falls == 0.0)}
