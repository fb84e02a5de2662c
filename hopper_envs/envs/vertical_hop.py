"""``VerticalHop-v0``: the tailed hopper on a vertical guide hops at a commanded apex
height; and the task's episode metrics."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hopper_envs import rewards
from hopper_envs.envs.base import (DEFAULT_SIZE, ObservationLayout, check_nonnegative,
                                   check_positive, check_range)
from hopper_envs.envs.tailed_hopper import DEFAULT_XML, TailedHopperEnv
from hopper_envs.envs.vector import vector_env_class

_OBSERVATION = ObservationLayout(
    ("torso_height", "m"), ("torso_z_velocity", "m/s"), ("leg_deflection", "m"),
    ("leg_rate", "m/s"), ("tail_angle", "rad"), ("tail_rate", "rad/s"),
    ("foot_contact", "0/1"), ("apex_estimate", "m"), ("target_height", "m"),
)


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
    indices by name in ``observation_index`` (field sizes in ``observation_structure``).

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
    | ``render_mode``         | str   | None                         | ``human``, ``rgb_array``, ``depth_array`` or ``rgbd_tuple`` |
    | ``width``, ``height``   | int   | 480                          | render size, pixels |
    | ``camera_name``         | str   | None: ``"side"``             | ``side`` (tracking) or ``fixed`` |
    | ``camera_id``           | int   | None                         | the camera by index (-1: the free camera), instead of ``camera_name`` |
    | ``realism``             | str, ``Realism`` or dict | ``"ideal"``   | sim-to-real: actuator models, latency, sensor noise and bias (``"ideal"``: none; ``"hardware"``; ``hopper_envs.realism``, docs/guides/realism.md) |

    ## Version History

    - v0: initial version (hopper_envs 0.1.0).
    - v0, hopper_envs 0.2.0: ``realism`` added (default ``"ideal"``: the same episodes as
      before, bit for bit).
    """

    locked_joints = ("rootx", "rooty", "hip", "tail_slide")
    start_keyframe = "drop"
    command_name = "target_height"
    reward_term_names = ("apex", "alive", "ctrl")
    observation_layout = _OBSERVATION
    #: observation field -> sensor class of the measured fields (``realism``); the
    #: others (commands, clocks, counters) are exact
    sensor_classes = {"torso_height": "position_estimate",
        "torso_z_velocity": "velocity_estimate", "leg_deflection": "encoder",
        "leg_rate": "encoder_rate", "tail_angle": "encoder", "tail_rate": "encoder_rate",
        "foot_contact": "contact", "apex_estimate": "position_estimate"}

    def __init__(
        self,
        xml_file: str = DEFAULT_XML,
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
        camera_name: str | None = None,
        default_camera_config: dict[str, float] | None = None,
        camera_id: int | None = None,
        realism: Any = "ideal",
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
            default_camera_config=default_camera_config, camera_id=camera_id,
            realism=realism,
        )

    @property
    def target_height(self) -> float:
        """Commanded apex height above the standing height, m."""
        return self.command["target_height"]

    def observe(self) -> np.ndarray:
        state = self.task_state
        s = state.hop
        return _OBSERVATION.build(
            torso_height=s.torso_height, torso_z_velocity=s.torso_z_velocity,
            leg_deflection=s.leg_deflection, leg_rate=s.leg_rate, tail_angle=s.tail_angle,
            tail_rate=s.tail_rate, foot_contact=s.foot_contact * 1.0,
            apex_estimate=state.apex, target_height=state.command["target_height"])

    def reward_terms(self, action: tuple[float, ...], healthy: bool) -> dict[str, float]:
        s = self.task_state
        ops, error = self._ops, s.apex - s.command["target_height"]
        return {
            "apex": ops.where(healthy, self._apex_weight * rewards.gaussian_tracking(
                error, self._apex_tolerance, ops), 0.0),
            "alive": self._healthy_reward * rewards.reward_alive(healthy),
            "ctrl": -self._ctrl_cost_weight * rewards.cost_ctrl(action),
        }

    def is_terminated(self) -> bool:
        return False

    def task_info(self) -> dict[str, Any]:
        s = self.task_state
        ops, hops, target = self._ops, s.hops, s.command["target_height"]
        hopped = hops.hop_count > 0
        return {
            "phase": hops.phase,
            "hop_count": hops.hop_count,
            "apex_event": hops.apex_event,
            "last_apex_height": ops.where(hopped, hops.last_apex, 0.0),
            "apex_error": ops.where(hopped, hops.last_apex - target, 0.0),
            "leg_compression": -s.hop.leg_deflection,
            "max_compression": hops.max_compression,
            "apex_estimate": s.apex,
            "target_height": target,
            "time": self.data.time,
        }


#: ``gym.make_vec("hopper_envs/VerticalHop-v0", num_envs=N)``
VerticalHopVectorEnv = vector_env_class(VerticalHopEnv)


# -- episode metrics -----------------------------------------------------------------------
# The info keys these read at each step and the table's columns are in the task's row,
# hopper_envs/tasks.py (metric_info_keys, table_metrics).
SETTLE_TIME = 2.0  # s, VerticalHop: apexes before this are the pump-up transient
APEX_SUCCESS_FRACTION = 0.10  # VerticalHop success: mean |apex - command| <= 10 % of command


def episode_metrics(steps: list[dict], truncated_or_full: bool) -> dict[str, float]:
    """``apex_error_m``: mean |apex - command| over the apexes after ``SETTLE_TIME``; an
    episode with no apex after it (the robot stopped hopping) scores an apex of 0, i.e. an
    error equal to the command. ``apex_error_rel``: the same divided by the command;
    ``falls``: 1 if the episode ended early (terminated); ``success``: no early end and
    ``apex_error_rel <= 10 %``."""
    command = steps[0]["target_height"] if steps else math.nan
    apexes = [s["last_apex_height"] for s in steps
              if s["apex_event"] and s["time"] > SETTLE_TIME] or [0.0]
    error = float(np.mean(np.abs(np.asarray(apexes) - command)))
    falls = 0.0 if truncated_or_full else 1.0
    relative = error / command
    success = float(falls == 0.0 and relative <= APEX_SUCCESS_FRACTION)
    return {"apex_error_m": error, "apex_error_rel": relative, "falls": falls,
            "hops": float(steps[-1]["hop_count"]) if steps else 0.0, "success": success}
