"""``FrontFlip-v0``: the planar tailed hopper with a retractable tail pumps up its hop,
turns a full forward flip in one flight, lands and hops on; and the task's episode
metrics."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from hopper_envs import rewards
from hopper_envs.envs.base import (DEFAULT_SIZE, ObservationLayout, check_nonnegative,
                                   check_positive)
from hopper_envs.envs.flip_tracker import UPRIGHT, FlipTracker, upright_error
from hopper_envs.envs.tailed_hopper import DEFAULT_XML, TailedHopperEnv, TailedHopperState
from hopper_envs.envs.vector import vector_env_class
from hopper_envs.physics.tailed_hopper import PlanarState

_OBSERVATION = ObservationLayout(
    ("torso_height", "m"), ("forward_velocity", "m/s"), ("torso_z_velocity", "m/s"),
    ("body_pitch", "rad"), ("body_pitch_rate", "rad/s"), ("upright_error", "rad"),
    ("hip_angle", "rad"), ("hip_rate", "rad/s"), ("leg_deflection", "m"),
    ("leg_rate", "m/s"), ("tail_angle", "rad"), ("tail_rate", "rad/s"),
    ("tail_retraction", "m"), ("tail_retraction_rate", "m/s"), ("foot_contact", "0/1"),
    ("flip_angle", "rad"), ("apex_estimate", "m"), ("landed_upright", "0/1"),
    ("hops_after_landing", "1"),
)


@dataclasses.dataclass
class FrontFlipState(TailedHopperState):
    """``TailedHopperState`` with the flip of ``FrontFlip-v0`` (the defaults are
    placeholders that ``init_task`` replaces).

    Flip (every step):
        planar: the step's planar state (``physics.planar_state()``).
        flip: the flip tracker: rotation per flight, landing, hops after the landing.
        gained: the step's increase of the flip progress, rad (the rotation reward).
        upright_error: the body pitch from the nearest upright attitude, rad.
        fallen: ``is_fallen()`` as of the step.
    """

    planar: PlanarState | None = None
    flip: FlipTracker | None = None
    gained: float = 0.0
    upright_error: float = 0.0
    fallen: bool = False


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

    ``Box(-1e10, 1e10, (19,), float64)``; indices by name in ``observation_index``
    (field sizes in ``observation_structure``).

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
    - ``reward_fall``: ``-fall_penalty`` on the step the robot falls (``is_fallen``), else
      0 (and always 0 at the default ``fall_penalty = 0``). The episode goes on after the
      flip's success, where the default rewards pay only the alive bonus, 0.005 per step:
      the penalty makes a fall in the hops after a flip cost what the ``falls`` metric
      counts it.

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
    | ``fall_penalty``     | float | 0.0                           | reward lost on a fall's step |
    | ``fall_pitch``       | float | 0.8                           | upright error beyond which a stance is a fall, rad |
    | ``fall_height``      | float | 0.12                          | torso drop below touchdown height that counts as a fall, m |
    | ``reset_noise_scale``| float | 0.01                          | half-width of the reset noise |
    | ``render_mode``, ``width``, ``height``, ``camera_name``, ``camera_id`` | | | as in ``VerticalHop-v0`` |
    | ``realism``   | str, ``Realism`` or dict | ``"ideal"`` | as in ``VerticalHop-v0`` (``"hardware"``: this robot's estimated levels) |

    ## Version History

    - v0: initial version (hopper_envs 0.1.0). ``fall_penalty`` and ``reward_fall`` added
      later in v0, default 0: the rewards are those of before, bit for bit.
    - v0, hopper_envs 0.2.0: ``realism`` added (default ``"ideal"``: the same episodes as
      before, bit for bit).
    """

    locked_joints = ()
    start_keyframe = "hop"
    command_name = None
    reward_term_names = ("rotation", "landing", "hops", "alive", "ctrl", "fall")
    observation_layout = _OBSERVATION
    #: observation field -> sensor class of the measured fields (``realism``); the
    #: others (commands, clocks, counters) are exact
    sensor_classes = {"torso_height": "position_estimate",
        "forward_velocity": "velocity_estimate", "torso_z_velocity": "velocity_estimate",
        "body_pitch": "imu_attitude", "body_pitch_rate": "imu_rate",
        "upright_error": "imu_attitude", "hip_angle": "encoder", "hip_rate": "encoder_rate",
        "leg_deflection": "encoder", "leg_rate": "encoder_rate", "tail_angle": "encoder",
        "tail_rate": "encoder_rate", "tail_retraction": "encoder",
        "tail_retraction_rate": "encoder_rate", "foot_contact": "contact",
        "flip_angle": "imu_attitude", "apex_estimate": "position_estimate"}
    state_type = FrontFlipState

    def __init__(
        self,
        xml_file: str = DEFAULT_XML,
        frame_skip: int = 8,
        rotation_weight: float = 2.0,
        landing_weight: float = 10.0,
        landing_tolerance: float = 0.35,
        hop_weight: float = 5.0,
        healthy_reward: float = 0.005,
        ctrl_cost_weight: float = 0.002,
        fall_penalty: float = 0.0,
        fall_pitch: float = 0.8,
        fall_height: float = 0.12,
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
        for name in ("rotation_weight", "landing_weight", "hop_weight", "healthy_reward",
                     "ctrl_cost_weight", "fall_penalty", "fall_height"):
            check_nonnegative(name, locals()[name])
        for name in ("landing_tolerance", "fall_pitch"):
            check_positive(name, locals()[name])
        self._weights = {"rotation": float(rotation_weight), "landing": float(landing_weight),
                         "hops": float(hop_weight), "alive": float(healthy_reward),
                         "ctrl": float(ctrl_cost_weight), "fall": float(fall_penalty)}
        self._landing_tolerance = float(landing_tolerance)
        self._fall_pitch, self._fall_height = float(fall_pitch), float(fall_height)
        super().__init__(
            command_range=None, xml_file=xml_file, frame_skip=frame_skip,
            reset_noise_scale=reset_noise_scale, render_mode=render_mode, width=width,
            height=height, camera_name=camera_name,
            default_camera_config=default_camera_config, camera_id=camera_id,
            realism=realism,
        )

    # -- task state ----------------------------------------------------------------------
    def init_task(self, command: dict[str, float] | None = None) -> None:
        super().init_task(command)
        p, s = self.physics, self.task_state
        s.flip = FlipTracker(landing_tolerance=self._landing_tolerance)
        s.flip.start(p.body_pitch(), not p.foot_in_contact())
        s.gained = 0.0
        self._update_flip(start=True)

    @property
    def flip(self) -> FlipTracker:
        """The flip tracker as of the latest step: rotation of the current (or latest)
        flight, the largest so far, landing state and error, hops after the landing
        (``FlipTracker``). Read-only: controllers and tests read it, only the env advances
        it."""
        return self.task_state.flip

    def apply_reset_noise(self) -> None:
        super().apply_reset_noise()
        slide = self.model.jnt_qposadr[self.model.joint("tail_slide").id]
        self.data.qpos[slide] = abs(self.data.qpos[slide])  # within [0, travel]

    def update_task(self) -> None:
        super().update_task()
        self._update_flip()

    def _update_flip(self, start: bool = False) -> None:
        s = self.task_state
        planar = s.planar = self.physics.planar_state()
        if not start:
            s.gained = s.flip.update(planar.body_pitch, planar.body_pitch_rate,
                                     (s.hop.foot_contact ^ True), s.hops.apex_event, self._ops)
        s.upright_error = upright_error(planar.body_pitch, self._ops)
        s.fallen = self._check_fallen()

    # -- observation, reward, termination ------------------------------------------------
    def observe(self) -> np.ndarray:
        state, p, ops = self.task_state, self.physics, self._ops
        s, planar, flip = state.hop, state.planar, state.flip
        return _OBSERVATION.build(
            torso_height=s.torso_height, forward_velocity=planar.torso_x_velocity,
            torso_z_velocity=s.torso_z_velocity, body_pitch=planar.body_pitch,
            body_pitch_rate=planar.body_pitch_rate, upright_error=state.upright_error,
            hip_angle=planar.hip_angle, hip_rate=planar.hip_rate,
            leg_deflection=s.leg_deflection, leg_rate=s.leg_rate, tail_angle=s.tail_angle,
            tail_rate=s.tail_rate, tail_retraction=p.tail_retraction(),
            tail_retraction_rate=p.tail_retraction_rate(),
            foot_contact=s.foot_contact * 1.0, flip_angle=flip.flight_rotation,
            apex_estimate=state.apex,
            landed_upright=(flip.landing_state == UPRIGHT) * 1.0,
            hops_after_landing=ops.minimum(flip.hops_after_landing, flip.hops_needed) * 1.0)

    def is_fallen(self) -> bool:
        """Torso on the floor or too low, or a stance more than ``fall_pitch`` from upright
        (as of the latest step)."""
        return self.task_state.fallen

    def _check_fallen(self) -> bool:
        s = self.task_state
        return ((s.hop.foot_contact & (abs(s.upright_error) > self._fall_pitch))
                | (s.hop.torso_height < -self._fall_height)
                | self.physics.torso_touches_ground())

    def reward_terms(self, action: tuple[float, ...], healthy: bool) -> dict[str, float]:
        s = self.task_state
        ops, w, flip = self._ops, self._weights, s.flip
        healthy = healthy & (s.fallen ^ True)
        landing = ops.where(flip.landing_event, rewards.gaussian_tracking(
            flip.landing_error, self._landing_tolerance, ops), 0.0)
        hop = ops.where(s.hops.apex_event & (flip.landing_state == UPRIGHT)
                        & (flip.hops_after_landing <= flip.hops_needed), 1.0, 0.0)
        return {
            "rotation": w["rotation"] * s.gained,
            "landing": w["landing"] * landing,
            "hops": w["hops"] * hop,
            "alive": w["alive"] * rewards.reward_alive(healthy),
            "ctrl": -w["ctrl"] * rewards.cost_ctrl(action),
            "fall": -w["fall"] * (s.fallen * 1.0),
        }

    def is_terminated(self) -> bool:
        return self.task_state.fallen

    def task_info(self) -> dict[str, Any]:
        s = self.task_state
        hops, flip, planar = s.hops, s.flip, s.planar
        return {
            "phase": hops.phase,
            "hop_count": hops.hop_count,
            "apex_event": hops.apex_event,
            "last_apex_height": self._ops.where(hops.hop_count > 0, hops.last_apex, 0.0),
            "body_pitch": planar.body_pitch,
            "body_pitch_rate": planar.body_pitch_rate,
            "upright_error": s.upright_error,
            "flip_angle": flip.flight_rotation,
            "max_flip_angle": flip.max_rotation,
            "peak_pitch_rate": flip.peak_pitch_rate,
            "tail_retraction": self.physics.tail_retraction(),
            "landing_state": flip.landing_state,
            "landing_event": flip.landing_event,
            "landing_error": flip.landing_error,
            "hops_after_landing": flip.hops_after_landing,
            "success": flip.success,
            "fallen": s.fallen,
            "x_position": self.physics.torso_x(),
            "time": self.data.time,
        }


#: ``gym.make_vec("hopper_envs/FrontFlip-v0", num_envs=N)``
FrontFlipVectorEnv = vector_env_class(FrontFlipEnv)


# -- episode metrics -----------------------------------------------------------------------
# The info keys these read at each step and the table's columns are in the task's row,
# hopper_envs/tasks.py (metric_info_keys, table_metrics).


def episode_metrics(steps: list[dict], truncated_or_full: bool) -> dict[str, float]:
    """``success`` (the env's predicate: a single flight turning >= 2 pi - 0.35 rad, an
    upright landing, three hops with no fall, all before the episode ends);
    ``flip_angle_rad``: the largest rotation within one flight; ``landed_rate``: 1 if a flip
    flight ended in an upright landing; ``peak_pitch_rate``: largest |pitch rate|, rad/s;
    ``falls``: 1 if the robot fell (at any time, also after a success)."""
    last = steps[-1]
    return {"flip_angle_rad": float(last["max_flip_angle"]),
            "landed_rate": float(last["landing_state"] == "upright"),
            "peak_pitch_rate": float(last["peak_pitch_rate"]),
            "hops_after_landing": float(last["hops_after_landing"]),
            "falls": float(last["fallen"]),
            "success": float(any(s["success"] for s in steps))}
