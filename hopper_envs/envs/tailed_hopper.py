"""Tasks of the planar tailed hopper (``assets/tailed_hopper``).

``TailedHopperEnv`` holds what the hopping tasks share (physics accessors, hop tracking,
task commands); each task is a thin subclass that names its locked joints, observation,
reward terms and termination.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from hopper_envs import rewards
from hopper_envs.envs.base import (DEFAULT_SIZE, HopperEnvBase, ScalarCommandMixin,
                                   check_nonnegative, check_positive, check_range)
from hopper_envs.envs.flip_tracker import UPRIGHT, FlipTracker, upright_error
from hopper_envs.envs.hop_tracker import HopTracker
from hopper_envs.envs.randomization import DynamicsRandomizer, DynamicsRanges
from hopper_envs.physics.tailed_hopper import TailedHopperPhysics

_DEFAULT_XML = "tailed_hopper/scene.xml"


class TailedHopperEnv(ScalarCommandMixin, HopperEnvBase):
    """Shared base of the tailed-hopper tasks; not registered by itself."""

    def __init__(self, command_range: tuple[float, float] | None, **kwargs):
        self._command_range = command_range
        super().__init__(**kwargs)

    # -- task state ----------------------------------------------------------------------
    def _init_task(self, command: dict[str, float] | None = None) -> None:
        if not hasattr(self, "physics"):
            self.physics = TailedHopperPhysics(self.model, self.data)
        if command is None:
            command = ({self.command_name: float(np.mean(self._command_range))}
                       if self.command_name else {})
        self.command = dict(command)
        self.hops = HopTracker(standing_height=self.physics.standing_height())
        self.hops.start(self.physics)
        self._snapshot = self.physics.hop_state() + (
            self.physics.energy_apex_estimate() - self.hops.standing_height,)
        self._refresh_nominal_stance()

    def _refresh_nominal_stance(self) -> None:
        """The stance time pi / omega of the sprung mass on the leg spring, s (re-read
        after the model's mass or stiffness changed)."""
        p = self.physics
        self._nominal_stance = math.pi * math.sqrt(p.sprung_mass() / p.leg_stiffness())

    @property
    def stance_estimate(self) -> float:
        """Duration of the latest stance, s (pi / omega before the first one)."""
        stance = self.hops.stance_duration
        return self._nominal_stance if math.isnan(stance) else stance

    def _task_state(self) -> dict[str, Any]:
        return {"command": self.command, "hops": self.hops, "obs": self._obs,
                "last_action": self._last_action, "snapshot": self._snapshot}

    def _restore_task_state(self, state: dict[str, Any]) -> None:
        self.command = dict(state["command"])
        self.hops = dataclasses.replace(state["hops"])
        self._obs = state["obs"].copy()
        self._last_action = tuple(state["last_action"])
        self._snapshot = tuple(state["snapshot"])

    def _update_task(self) -> None:
        p = self.physics
        z, z_dot, deflection, rate, tail, tail_rate, contact = p.hop_state()
        self.hops.update(z, z_dot, deflection, rate, contact, self.data.time)
        self._snapshot = (z, z_dot, deflection, rate, tail, tail_rate, contact,
                          p.energy_apex(z, z_dot, deflection, contact)
                          - self.hops.standing_height)

class VerticalHopEnv(TailedHopperEnv):
    r"""
    ## Description

    The tailed hopper of ``assets/tailed_hopper`` (a planar, Penn-Jerboa-style robot: body,
    prismatic spring leg, tail with an end mass) on a vertical guide: body x and pitch and
    the hip are locked, as in sections 5 and 7 of the hopping-robot document. The only
    actuator is the tail. A tail torque pushes on the body through the reaction force at the
    tail pivot, so swinging the tail in phase with the spring pumps energy into the hop
    (tail energy pumping, eq. (56)-(57)). The task is to hop at a commanded apex height.

    ## Action Space

    ``Box(-1, 1, (1,), float32)``; finite values outside [-1, 1] are clipped.

    | Num | Action      | Scaled to          | Actuator |
    |-----|-------------|--------------------|----------|
    | 0   | tail torque | [-10, 10] N m      | ``tail`` |

    ## Observation Space

    ``Box(-1e10, 1e10, (9,), float64)`` (1e10 is MuJoCo's divergence bound, ``mjMAXVAL``);
    indices by name in ``observation_structure``.

    | Num | Observation                                           | Unit |
    |-----|-------------------------------------------------------|------|
    | 0   | torso height above the touchdown height (``rootz``)    | m    |
    | 1   | torso vertical velocity                               | m/s  |
    | 2   | leg spring deflection (``leg``), negative compressed  | m    |
    | 3   | leg spring rate                                       | m/s  |
    | 4   | tail angle (``tail``), 0 straight back, positive up   | rad  |
    | 5   | tail rate                                             | rad/s|
    | 6   | foot contact flag                                     | 0/1  |
    | 7   | energy apex estimate above the standing height        | m    |
    | 8   | commanded apex height above the standing height       | m    |

    ## Rewards

    Additive and weighted; ``reward == sum(info["reward_<term>"])``:

    - ``reward_apex``: ``apex_weight * exp(-(e / apex_tolerance)^2)`` where ``e`` is the
      energy apex estimate (obs 7: ``z + z_dot^2/(2g) + k d^2/(2 m g)``, exact in flight)
      minus the command. Dense, so the learner sees every control step's effect.
    - ``reward_alive``: ``healthy_reward`` per step, 0 on a step that ends in a fault.
    - ``reward_ctrl``: ``-ctrl_cost_weight * sum(action^2)`` on the clipped action.

    ## Starting State

    Keyframe ``drop`` (torso 0.08 m above touchdown height, at rest) plus uniform noise in
    ``[-reset_noise_scale, reset_noise_scale]`` on every qpos and qvel entry. The command is
    drawn uniformly from ``target_height_range`` with the env's ``np_random``, or set with
    ``reset(options={"target_height": h})``.

    ## Episode End

    - Termination: a physics fault (``info["physics_error"]`` is a message). The guide
      holds the body, so nothing else can fail.
    - Truncation: 10 s (5000 steps) through ``max_episode_steps`` in the registration.

    ## Info

    ``reward_<term>`` for each term; ``phase`` (``flight``/``compression``/``thrust``),
    ``hop_count``, ``apex_event`` (an apex in this step), ``last_apex_height`` and
    ``apex_error`` (last apex minus command, m; both 0 until ``hop_count >= 1``), ``leg_compression`` (m),
    ``max_compression`` (latest stance, m), ``apex_estimate``, ``target_height``,
    ``time`` (s), ``physics_error`` (None or a message).

    ## Arguments

    | Parameter               | Type  | Default                      | Description |
    |-------------------------|-------|------------------------------|-------------|
    | ``xml_file``            | str   | ``"tailed_hopper/scene.xml"``| model, absolute or relative to the assets folder |
    | ``frame_skip``          | int   | 8                            | physics steps (0.25 ms) per control step: 500 Hz |
    | ``target_height_range`` | pair  | (0.04, 0.10)                 | commanded apex height above standing, m |
    | ``apex_weight``         | float | 1.0                          | weight of ``reward_apex`` |
    | ``apex_tolerance``      | float | 0.02                         | width of the apex reward, m |
    | ``healthy_reward``      | float | 0.1                          | per-step alive reward |
    | ``ctrl_cost_weight``    | float | 0.05                         | weight of the control cost |
    | ``reset_noise_scale``   | float | 0.01                         | half-width of the reset noise |
    | ``render_mode``         | str   | None                         | ``human``, ``rgb_array`` or ``depth_array`` |
    | ``width``, ``height``   | int   | 480                          | render size, pixels |
    | ``camera_name``         | str   | ``"side"``                   | ``side`` (tracking) or ``fixed`` |

    ## Version History

    - v0: initial version (hopper_envs 0.1.0).
    """

    locked_joints = ("rootx", "rooty", "hip", "tail_slide")
    start_keyframe = "drop"
    command_name = "target_height"
    reward_term_names = ("apex", "alive", "ctrl")
    observation_structure = {
        "torso_height": 0, "torso_z_velocity": 1, "leg_deflection": 2, "leg_rate": 3,
        "tail_angle": 4, "tail_rate": 5, "foot_contact": 6, "apex_estimate": 7,
        "target_height": 8,
    }

    def __init__(
        self,
        xml_file: str = _DEFAULT_XML,
        frame_skip: int = 8,
        target_height_range: tuple[float, float] = (0.04, 0.10),
        apex_weight: float = 1.0,
        apex_tolerance: float = 0.02,
        healthy_reward: float = 0.1,
        ctrl_cost_weight: float = 0.05,
        reset_noise_scale: float = 0.01,
        render_mode: str | None = None,
        width: int = DEFAULT_SIZE,
        height: int = DEFAULT_SIZE,
        camera_name: str = "side",
        default_camera_config: dict[str, float] | None = None,
    ):
        self._init_kwargs = {k: v for k, v in locals().items() if k not in ("self", "__class__")}
        target_height_range = check_range("target_height_range", target_height_range, 0.0)
        for name in ("apex_weight", "healthy_reward", "ctrl_cost_weight"):
            check_nonnegative(name, locals()[name])
        check_positive("apex_tolerance", apex_tolerance)
        self._apex_weight = float(apex_weight)
        self._apex_tolerance = float(apex_tolerance)
        self._healthy_reward = float(healthy_reward)
        self._ctrl_cost_weight = float(ctrl_cost_weight)
        super().__init__(
            command_range=target_height_range, xml_file=xml_file, frame_skip=frame_skip,
            reset_noise_scale=reset_noise_scale, render_mode=render_mode, width=width,
            height=height, camera_name=camera_name,
            default_camera_config=default_camera_config,
        )

    @property
    def target_height(self) -> float:
        """Commanded apex height above the standing height, m."""
        return self.command["target_height"]

    def apex_estimate(self) -> float:
        """Energy apex estimate above the standing height, m (as of the latest step)."""
        return self._snapshot[7]

    def _get_obs(self) -> np.ndarray:
        z, z_dot, deflection, rate, tail, tail_rate, contact, apex = self._snapshot
        return np.array([z, z_dot, deflection, rate, tail, tail_rate,
                         1.0 if contact else 0.0, apex, self.command["target_height"]])

    def _reward_terms(self, action: tuple[float, ...], healthy: bool) -> dict[str, float]:
        error = self._snapshot[7] - self.command["target_height"]
        return {
            "apex": self._apex_weight * rewards.gaussian_tracking(error, self._apex_tolerance)
            if healthy else 0.0,
            "alive": self._healthy_reward * rewards.reward_alive(healthy),
            "ctrl": -self._ctrl_cost_weight * rewards.cost_ctrl(action),
        }

    def _is_terminated(self) -> bool:
        return False

    def _task_info(self) -> dict[str, Any]:
        hops, target = self.hops, self.command["target_height"]
        return {
            "phase": hops.phase,
            "hop_count": hops.hop_count,
            "apex_event": hops.apex_event,
            "last_apex_height": hops.last_apex if hops.hop_count else 0.0,
            "apex_error": hops.last_apex - target if hops.hop_count else 0.0,
            "leg_compression": -self._snapshot[2],
            "max_compression": hops.max_compression,
            "apex_estimate": self._snapshot[7],
            "target_height": target,
            "time": self.data.time,
        }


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

    ``Box(-1e10, 1e10, (14,), float64)``; indices by name in ``observation_structure``.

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
    | ``fall_pitch``              | float | 0.8           | pitch beyond which the robot has fallen, rad |
    | ``fall_height``             | float | 0.12          | torso drop below touchdown height that counts as a fall, m |
    | ``hip_torque_limit``        | float | 10.0          | task limit on the hip torque, N m (at most the motor's 20) |
    | ``leg_stiffness_scale_range`` | pair | (1, 1)      | factor on k drawn per episode |
    | ``body_mass_scale_range``   | pair  | (1, 1)        | factor on the torso mass and inertia |
    | ``tail_mass_scale_range``   | pair  | (1, 1)        | factor on the tail mass |
    | ``friction_range``          | pair or None | None   | foot-floor friction coefficient drawn per episode |
    | ``reset_noise_scale``       | float | 0.01          | half-width of the reset noise |
    | ``render_mode``, ``width``, ``height``, ``camera_name`` | | | as in ``VerticalHop-v0`` |

    ## Version History

    - v0: initial version (hopper_envs 0.1.0).
    """

    locked_joints = ("tail_slide",)
    start_keyframe = "drop"
    command_name = "target_speed"
    reward_term_names = ("speed", "upright", "alive", "ctrl")
    observation_structure = {
        "torso_height": 0, "forward_velocity_filtered": 1, "torso_z_velocity": 2,
        "body_pitch": 3,
        "body_pitch_rate": 4, "hip_angle": 5, "hip_rate": 6, "leg_deflection": 7,
        "leg_rate": 8, "tail_angle": 9, "tail_rate": 10, "foot_contact": 11,
        "stance_duration": 12, "target_speed": 13,
    }

    def __init__(
        self,
        xml_file: str = _DEFAULT_XML,
        frame_skip: int = 8,
        target_speed_range: tuple[float, float] = (0.0, 1.0),
        speed_weight: float = 1.0,
        speed_tolerance: float = 0.1,
        speed_filter_time: float = 0.3,
        upright_weight: float = 0.25,
        pitch_tolerance: float = 0.25,
        healthy_reward: float = 0.5,
        ctrl_cost_weight: float = 0.05,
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
        camera_name: str = "side",
        default_camera_config: dict[str, float] | None = None,
    ):
        self._init_kwargs = {k: v for k, v in locals().items() if k not in ("self", "__class__")}
        target_speed_range = check_range("target_speed_range", target_speed_range)
        for name in ("speed_weight", "upright_weight", "healthy_reward", "ctrl_cost_weight",
                     "fall_height"):
            check_nonnegative(name, locals()[name])
        for name in ("speed_tolerance", "speed_filter_time", "pitch_tolerance", "fall_pitch",
                     "hip_torque_limit"):
            check_positive(name, locals()[name])
        self._weights = {"speed": float(speed_weight), "upright": float(upright_weight),
                         "alive": float(healthy_reward), "ctrl": float(ctrl_cost_weight)}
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
                default_camera_config=default_camera_config,
                actuator_limits={"hip": hip_torque_limit},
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
    def _init_task(self, command: dict[str, float] | None = None) -> None:
        if not hasattr(self, "_randomizer"):
            self._randomizer = DynamicsRandomizer(self.model, self._dr_ranges)
            self._dr_draw = self._randomizer.draw_nominal()
            self._dr_info = self._randomizer.info(self._dr_draw)
        super()._init_task(command)
        self._refresh_constants()
        self._speed_average = self.physics.torso_x_velocity()
        self._update_planar()

    def _randomize_dynamics(self) -> None:
        if self._dr_ranges.enabled:
            self._dr_draw = self._randomizer.draw(self.np_random)
            self._randomizer.apply(self.data, self._dr_draw)
            self._dr_info = self._randomizer.info(self._dr_draw)
            self.physics.refresh_constants()

    def _task_state(self) -> dict[str, Any]:
        return {**super()._task_state(), "planar": self._planar, "dr_draw": self._dr_draw,
                "speed_average": self._speed_average, "fallen": self._fallen}

    def _restore_task_state(self, state: dict[str, Any]) -> None:
        super()._restore_task_state(state)
        self._planar = tuple(state["planar"])
        self._speed_average = state["speed_average"]
        self._fallen = state["fallen"]
        self._dr_draw = dict(state["dr_draw"])
        if self._dr_ranges.enabled:
            self._randomizer.apply(self.data, self._dr_draw)
            self.physics.refresh_constants()
            self._refresh_nominal_stance()
        self._dr_info = self._randomizer.info(self._dr_draw)

    def _update_task(self) -> None:
        super()._update_task()
        self._update_planar()

    def _update_planar(self) -> None:
        self._planar = self.physics.planar_state()
        self._speed_average += self._speed_blend * (self._planar[0] - self._speed_average)
        self._fallen = self._check_fallen()

    def _refresh_constants(self) -> None:
        """Constant of the hot path: the speed filter's blend."""
        self._speed_blend = min(1.0, self.dt / self._speed_filter_time)

    # -- observation, reward, termination ------------------------------------------------
    def _get_obs(self) -> np.ndarray:
        z, z_dot, deflection, rate, tail, tail_rate, contact, _ = self._snapshot
        _, pitch, pitch_rate, hip, hip_rate = self._planar
        return np.array([z, self._speed_average, z_dot, pitch, pitch_rate, hip, hip_rate,
                         deflection, rate,
                         tail, tail_rate, 1.0 if contact else 0.0, self.stance_estimate,
                         self.command["target_speed"]])

    def is_fallen(self) -> bool:
        """Body pitch beyond ``fall_pitch``, torso on the floor, or torso too low (as of the
        latest step)."""
        return self._fallen

    def _check_fallen(self) -> bool:
        return (abs(self._planar[1]) > self._fall_pitch
                or self._snapshot[0] < -self._fall_height
                or self.physics.torso_touches_ground())

    def _reward_terms(self, action: tuple[float, ...], healthy: bool) -> dict[str, float]:
        healthy = healthy and not self.is_fallen()
        w = self._weights
        speed_error = self._speed_average - self.command["target_speed"]
        return {
            "speed": w["speed"] * rewards.gaussian_tracking(speed_error, self._speed_tolerance),
            "upright": w["upright"] * rewards.gaussian_tracking(self._planar[1],
                                                                self._pitch_tolerance),
            "alive": w["alive"] * rewards.reward_alive(healthy),
            "ctrl": -w["ctrl"] * rewards.cost_ctrl(action),
        }

    def _is_terminated(self) -> bool:
        return self.is_fallen()

    def _task_info(self) -> dict[str, Any]:
        hops = self.hops
        return {
            "phase": hops.phase,
            "hop_count": hops.hop_count,
            "stance_duration": self.stance_estimate,
            "x_position": self.physics.torso_x(),
            "forward_speed": self._planar[0],
            "forward_speed_filtered": self._speed_average,
            "body_pitch": self._planar[1],
            "target_speed": self.command["target_speed"],
            "fallen": self.is_fallen(),
            "last_apex_height": hops.last_apex if hops.hop_count else 0.0,
            "time": self.data.time,
            **self._dr_info,
        }


class FrontFlipEnv(TailedHopperEnv):
    r"""
    ## Description

    The tailed hopper of ``assets/tailed_hopper`` free in the sagittal plane with every
    joint: body x, z and pitch, an actuated hip, an actuated tail and an actuated tail
    slide that retracts the tail mass towards the pivot. The robot starts hopping in place;
    it must pump up its hop, turn a full forward flip (2 pi, nose down) within a single
    flight, land upright and hop on at least three more times without falling (the
    hopping-robot document's sec. 8-9). Retracting the tail in flight lowers the pitch
    inertia to 46 % of the extended value (``assets/tailed_hopper/README.md``, "Flip
    sizing"), so the body spins 2.2 times faster for the angular momentum it left the
    ground with (eq. (106)).

    The body pitch is tracked as a cumulative angle, never wrapped (the ``rooty`` hinge):
    after one flip it reads about 2 pi; ``upright_error`` is its distance from the nearest
    multiple of 2 pi. The hopping tasks' attitude limit does not apply in the air.

    ## Action Space

    ``Box(-1, 1, (3,), float32)``; finite values outside [-1, 1] are clipped.

    | Num | Action                 | Scaled to     | Actuator     |
    |-----|------------------------|---------------|--------------|
    | 0   | hip torque             | [-20, 20] N m | ``hip``      |
    | 1   | tail torque            | [-10, 10] N m | ``tail``     |
    | 2   | tail slide force (+ retracts) | [-60, 60] N | ``tail_slide`` |

    ## Observation Space

    ``Box(-1e10, 1e10, (19,), float64)``; indices by name in ``observation_structure``.

    | Num | Observation                                                  | Unit  |
    |-----|--------------------------------------------------------------|-------|
    | 0   | torso height above the touchdown height (``rootz``)           | m     |
    | 1   | torso forward velocity                                       | m/s   |
    | 2   | torso vertical velocity                                      | m/s   |
    | 3   | body pitch, cumulative (positive nose down)                  | rad   |
    | 4   | body pitch rate                                              | rad/s |
    | 5   | upright error: pitch from the nearest multiple of 2 pi       | rad   |
    | 6   | hip angle, leg relative to body                              | rad   |
    | 7   | hip rate                                                     | rad/s |
    | 8   | leg spring deflection, negative compressed                   | m     |
    | 9   | leg spring rate                                              | m/s   |
    | 10  | tail angle relative to the body, positive up                 | rad   |
    | 11  | tail rate                                                    | rad/s |
    | 12  | tail retraction (0 extended, 0.2 fully retracted)            | m     |
    | 13  | tail retraction rate                                         | m/s   |
    | 14  | foot contact flag                                            | 0/1   |
    | 15  | rotation of the current (or latest) flight                   | rad   |
    | 16  | energy apex estimate above the standing height               | m     |
    | 17  | landed-upright flag (the flip is done)                       | 0/1   |
    | 18  | hops since the upright landing, capped at 3                  | 1     |

    ## Rewards

    Additive and weighted; ``reward == sum(info["reward_<term>"])``:

    - ``reward_rotation``: ``rotation_weight`` per radian of forward rotation within one
      flight, paid on a ratchet (the episode's largest single-flight rotation, capped at
      2 pi), so rocking back and forth earns nothing and the whole flip pays
      ``2 pi rotation_weight``.
    - ``reward_landing``: once, at the touchdown that ends a flip flight:
      ``landing_weight * exp(-(e / landing_tolerance)^2)``, ``e`` the upright error.
    - ``reward_hops``: ``hop_weight`` at each of the first three apexes after an upright
      landing.
    - ``reward_alive``: ``healthy_reward`` per step, 0 on the step that ends the episode.
    - ``reward_ctrl``: ``-ctrl_cost_weight * sum(action^2)`` on the clipped action.

    ## Starting State

    Keyframe ``hop``: hopping in place, the torso 0.03 m above its touchdown height and
    falling at the speed of a 0.08 m hop, level, the tail extended; plus uniform noise of
    ``reset_noise_scale`` on every qpos and qvel entry (the tail slide stays within its
    range). The task has no command: ``reset(options=...)`` accepts no keys.

    ## Success

    ``info["success"]`` becomes True once a single flight has turned the body forward by at
    least ``2 pi - 0.35`` rad, ended in a landing within ``landing_tolerance`` (0.35 rad) of
    upright, and at least three hops (apexes) have followed with no fall. The episode goes
    on after success (hopping in place) until it is truncated or the robot falls.

    ## Episode End

    - Termination (``is_fallen``): the torso touches the floor, or drops ``fall_height``
      below its touchdown height, or the foot is on the ground with the body more than
      ``fall_pitch`` from upright; or a physics fault (``info["physics_error"]``). No
      attitude limit in the air.
    - Truncation: 5 s (2500 steps) through ``max_episode_steps`` in the registration.

    ## Info

    ``reward_<term>``; ``phase``, ``hop_count``, ``apex_event``, ``last_apex_height`` (m, 0
    until the first apex), ``body_pitch`` (cumulative, rad), ``body_pitch_rate`` (rad/s),
    ``upright_error`` (rad), ``flip_angle`` (rotation of the current or latest flight,
    rad), ``max_flip_angle`` (largest so far), ``peak_pitch_rate`` (rad/s),
    ``tail_retraction`` (m), ``landing_state`` (``pending``/``upright``/``off``),
    ``landing_event``, ``landing_error`` (rad), ``hops_after_landing``, ``success``,
    ``fallen``, ``x_position`` (m), ``time`` (s), ``physics_error``.

    ## Arguments

    | Parameter            | Type  | Default                       | Description |
    |----------------------|-------|-------------------------------|-------------|
    | ``xml_file``         | str   | ``"tailed_hopper/scene.xml"`` | model |
    | ``frame_skip``       | int   | 8                             | physics steps (0.25 ms) per control step: 500 Hz |
    | ``rotation_weight``  | float | 2.0                           | reward per radian of single-flight rotation |
    | ``landing_weight``   | float | 10.0                          | weight of the landing reward |
    | ``landing_tolerance``| float | 0.35                          | upright tolerance of a landing, rad (also the reward width) |
    | ``hop_weight``       | float | 5.0                           | reward per hop after the landing (three paid) |
    | ``healthy_reward``   | float | 0.005                         | per-step alive reward |
    | ``ctrl_cost_weight`` | float | 0.002                         | weight of the control cost |
    | ``fall_pitch``       | float | 0.8                           | upright error beyond which a stance is a fall, rad |
    | ``fall_height``      | float | 0.12                          | torso drop below touchdown height that counts as a fall, m |
    | ``reset_noise_scale``| float | 0.01                          | half-width of the reset noise |
    | ``render_mode``, ``width``, ``height``, ``camera_name`` | | | as in ``VerticalHop-v0`` |

    ## Version History

    - v0: initial version (hopper_envs 0.1.0).
    """

    locked_joints = ()
    start_keyframe = "hop"
    command_name = None
    reward_term_names = ("rotation", "landing", "hops", "alive", "ctrl")
    observation_structure = {
        "torso_height": 0, "forward_velocity": 1, "torso_z_velocity": 2, "body_pitch": 3,
        "body_pitch_rate": 4, "upright_error": 5, "hip_angle": 6, "hip_rate": 7,
        "leg_deflection": 8, "leg_rate": 9, "tail_angle": 10, "tail_rate": 11,
        "tail_retraction": 12, "tail_retraction_rate": 13, "foot_contact": 14,
        "flip_angle": 15, "apex_estimate": 16, "landed_upright": 17,
        "hops_after_landing": 18,
    }
    #: the hop in place: the speed command of the shared hopping controllers
    target_speed = 0.0

    def __init__(
        self,
        xml_file: str = _DEFAULT_XML,
        frame_skip: int = 8,
        rotation_weight: float = 2.0,
        landing_weight: float = 10.0,
        landing_tolerance: float = 0.35,
        hop_weight: float = 5.0,
        healthy_reward: float = 0.005,
        ctrl_cost_weight: float = 0.002,
        fall_pitch: float = 0.8,
        fall_height: float = 0.12,
        reset_noise_scale: float = 0.01,
        render_mode: str | None = None,
        width: int = DEFAULT_SIZE,
        height: int = DEFAULT_SIZE,
        camera_name: str = "side",
        default_camera_config: dict[str, float] | None = None,
    ):
        self._init_kwargs = {k: v for k, v in locals().items() if k not in ("self", "__class__")}
        for name in ("rotation_weight", "landing_weight", "hop_weight", "healthy_reward",
                     "ctrl_cost_weight", "fall_height"):
            check_nonnegative(name, locals()[name])
        for name in ("landing_tolerance", "fall_pitch"):
            check_positive(name, locals()[name])
        self._weights = {"rotation": float(rotation_weight), "landing": float(landing_weight),
                         "hops": float(hop_weight), "alive": float(healthy_reward),
                         "ctrl": float(ctrl_cost_weight)}
        self._landing_tolerance = float(landing_tolerance)
        self._fall_pitch, self._fall_height = float(fall_pitch), float(fall_height)
        super().__init__(
            command_range=None, xml_file=xml_file, frame_skip=frame_skip,
            reset_noise_scale=reset_noise_scale, render_mode=render_mode, width=width,
            height=height, camera_name=camera_name,
            default_camera_config=default_camera_config,
        )

    # -- task state ----------------------------------------------------------------------
    def _init_task(self, command: dict[str, float] | None = None) -> None:
        super()._init_task(command)
        p = self.physics
        self.flip = FlipTracker(landing_tolerance=self._landing_tolerance)
        self.flip.start(p.body_pitch(), not p.foot_in_contact())
        self._gained = 0.0
        self._update_flip(start=True)

    def _apply_reset_noise(self) -> None:
        super()._apply_reset_noise()
        slide = self.model.jnt_qposadr[self.model.joint("tail_slide").id]
        self.data.qpos[slide] = abs(self.data.qpos[slide])  # within [0, travel]

    def _task_state(self) -> dict[str, Any]:
        return {**super()._task_state(), "planar": self._planar, "flip": self.flip,
                "gained": self._gained, "fallen": self._fallen}

    def _restore_task_state(self, state: dict[str, Any]) -> None:
        super()._restore_task_state(state)
        self._planar = tuple(state["planar"])
        self.flip = dataclasses.replace(state["flip"])
        self._gained, self._fallen = state["gained"], state["fallen"]

    def _update_task(self) -> None:
        super()._update_task()
        self._update_flip()

    def _update_flip(self, start: bool = False) -> None:
        self._planar = self.physics.planar_state()
        _, pitch, pitch_rate, _, _ = self._planar
        in_flight = not self._snapshot[6]
        if not start:
            self._gained = self.flip.update(pitch, pitch_rate, in_flight,
                                            self.hops.apex_event)
        self._upright_error = upright_error(pitch)
        self._fallen = self._check_fallen()

    # -- observation, reward, termination ------------------------------------------------
    def _get_obs(self) -> np.ndarray:
        z, z_dot, deflection, rate, tail, tail_rate, contact, apex = self._snapshot
        x_dot, pitch, pitch_rate, hip, hip_rate = self._planar
        p, flip = self.physics, self.flip
        return np.array([
            z, x_dot, z_dot, pitch, pitch_rate, self._upright_error, hip, hip_rate,
            deflection, rate, tail, tail_rate, p.tail_retraction(), p.tail_retraction_rate(),
            1.0 if contact else 0.0, flip.flight_rotation, apex,
            1.0 if flip.landing_state == UPRIGHT else 0.0,
            float(min(flip.hops_after_landing, flip.hops_needed)),
        ])

    def is_fallen(self) -> bool:
        """Torso on the floor or too low, or a stance more than ``fall_pitch`` from upright
        (as of the latest step)."""
        return self._fallen

    def _check_fallen(self) -> bool:
        return ((self._snapshot[6] and abs(self._upright_error) > self._fall_pitch)
                or self._snapshot[0] < -self._fall_height
                or self.physics.torso_touches_ground())

    def _reward_terms(self, action: tuple[float, ...], healthy: bool) -> dict[str, float]:
        healthy = healthy and not self._fallen
        w, flip = self._weights, self.flip
        landing = (rewards.gaussian_tracking(flip.landing_error, self._landing_tolerance)
                   if flip.landing_event else 0.0)
        hop = (1.0 if self.hops.apex_event and flip.landing_state == UPRIGHT
               and flip.hops_after_landing <= flip.hops_needed else 0.0)
        return {
            "rotation": w["rotation"] * self._gained,
            "landing": w["landing"] * landing,
            "hops": w["hops"] * hop,
            "alive": w["alive"] * rewards.reward_alive(healthy),
            "ctrl": -w["ctrl"] * rewards.cost_ctrl(action),
        }

    def _is_terminated(self) -> bool:
        return self._fallen

    def _task_info(self) -> dict[str, Any]:
        hops, flip = self.hops, self.flip
        return {
            "phase": hops.phase,
            "hop_count": hops.hop_count,
            "apex_event": hops.apex_event,
            "last_apex_height": hops.last_apex if hops.hop_count else 0.0,
            "body_pitch": self._planar[1],
            "body_pitch_rate": self._planar[2],
            "upright_error": self._upright_error,
            "flip_angle": flip.flight_rotation,
            "max_flip_angle": flip.max_rotation,
            "peak_pitch_rate": flip.peak_pitch_rate,
            "tail_retraction": self.physics.tail_retraction(),
            "landing_state": flip.landing_state,
            "landing_event": flip.landing_event,
            "landing_error": flip.landing_error,
            "hops_after_landing": flip.hops_after_landing,
            "success": flip.success,
            "fallen": self._fallen,
            "x_position": self.physics.torso_x(),
            "time": self.data.time,
        }
