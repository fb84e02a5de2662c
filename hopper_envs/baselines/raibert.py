"""Raibert-style forward hopping with a tail, for ``ForwardHop-v0``.

Derivation (hopping-robot document, sec. 3.2 and 12, with eq. (54) corrected: its first
gain, printed k_hd, is the proportional gain k_hp; and eq. (59)/(61) as in
``baselines.energy_pumping``):

* Flight, eq. (52)-(53): the hip places the leg at the touchdown angle of Raibert's
  stepping rule, the foot ahead of the hip by ``x_f = x_dot T_s / 2 + k_r (x_dot -
  x_dot*)`` (``T_s`` the stance time measured online); the leg's world angle is servoed
  with a PD. The tail is servoed to its rest angle relative to the body (52), shifted by
  ``k_tb`` times the body pitch so that the tail, not the stance hip alone, removes the
  pitch error (with zero angular momentum, moving the tail up pitches the body nose up).
  The speed reference slews towards the command by at most ``max_speed_step`` per hop
  (gentle acceleration from rest), and a per-hop integral of the speed error (``k_ri``)
  adds to the placement and removes the steady bias that the tail's motion leaves on the
  stance.
* Stance, eq. (54): the hip servoes the body attitude with the proportional gain
  ``k_hp`` (the document writes ``k_hd`` twice) and the derivative gain ``k_hd``.
* Stance, tail load: the tail row of the stance dynamics, eq. (42), carries the tail's
  gravity term ``m2 g l2 cos(.)`` and the leg-acceleration coupling ``-m2 l2 sin(.) l1_ddot``;
  with the leg pushing at up to 8 g, the two together would swing the tail down through the
  stance and launch the robot with a spin. The controller cancels them with the measured
  spring and damper force, ``tau = m2 l2 cos(phi_abs) F_leg / m``.
* Compression, eq. (57): tail energy pumping towards the apex height ``hop_height``
  (``baselines.energy_pumping.ApexPump``, feed-forward plus per-hop correction).
* Thrust, eq. (58): angular-momentum control, ``tau_t = -k_tm (phi1_dot + phi2_dot)`` on the
  tail's absolute rate, so the robot leaves the ground without spin; sec. 12: raise
  ``k_tm`` if the body pitch accumulates from hop to hop.

Assumptions: planar, massless leg, the foot pinned in stance, the hip at the body's
centre of mass.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hopper_envs.baselines.energy_pumping import ApexPump, EnergyPumpingGains
from hopper_envs.envs.hop_tracker import COMPRESSION, FLIGHT
from hopper_envs.ops import SCALAR


@dataclass(frozen=True)
class RaibertGains:
    """Frozen controller gains (units in the comments).

    Structure from the document; values found by random search
    (``python -m baselines.tune_raibert``: 400 samples then 300 local perturbations, seed 2,
    on seeds 20000+ that evaluation never uses), then rounded.
    """

    hop_height: float = 0.07  # m, apex height above standing that the pump keeps
    k_r: float = 0.036  # s, speed-error gain of the foot placement, eq. (53)
    k_ri: float = 0.001  # s, per-hop integral of the speed error added to the placement
    integral_limit: float = 0.05  # m, bound on that integral's placement offset
    max_speed_step: float = 0.075  # m/s per hop, slew limit of the speed reference
    k_rp: float = 17.0  # N m/rad, flight leg-angle PD, eq. (52)
    k_rd: float = 0.28  # N m s/rad
    k_hp: float = 18.0  # N m/rad, stance attitude PD, eq. (54)
    k_hd: float = 0.1  # N m s/rad
    k_fp: float = 11.0  # N m/rad, flight body-attitude P through the tail
    k_fd: float = 0.59  # N m s/rad, flight body-attitude D through the tail
    k_tp: float = 8.7  # N m/rad, flight tail centring PD, eq. (52)
    k_td: float = 0.01  # N m s/rad
    tail_rest: float = 0.2  # rad
    k_tm: float = 0.54  # N m s/rad, thrust-phase momentum control, eq. (58)
    k_load: float = 0.47  # 1, fraction of the stance tail load that is cancelled
    k_ts: float = 8.6  # N m/rad, stance tail centring towards tail_rest
    max_step_angle: float = 0.5  # rad, bound on the touchdown leg angle
    pump: EnergyPumpingGains = EnergyPumpingGains()


class RaibertController:
    """Baseline for ``ForwardHop-v0``; see the module docstring.

    ``act(env)`` (the ``baselines.Controller`` protocol) reads the unwrapped env's physics
    accessors (``env.physics``), hop tracker (``env.hops``), stance time
    (``env.stance_estimate``) and, without a fixed ``target_speed``, its command
    (``env.target_speed``), and returns a normalised (hip, tail) action; it never writes
    simulation state.

    Args:
        env: the unwrapped env (its model's constants are read here).
        gains: the frozen gains.
        target_speed: a fixed forward-speed set-point, m/s (``FlipController`` hops in place
            at 0); None follows the env's command.
    """

    def __init__(self, env, gains: RaibertGains = RaibertGains(),
                 target_speed: float | None = None):
        self.gains = gains
        self.target_speed = target_speed
        p = env.physics
        self.pump = ApexPump(p, gains.pump)
        self.leg_length = p.leg_length_rest()  # m, l01
        self.hip_limit = p.actuator_limit("hip")  # N m
        self.tail_limit = p.actuator_limit("tail")  # N m
        self.tail_moment = p.tail_mass() * p.tail_length_extended()  # kg m, m2 l2 (extended)
        self.stiffness, self.damping = p.leg_stiffness(), p.leg_damping()  # N/m, N s/m
        self.mass = p.sprung_mass()  # kg
        names = env.actuator_names
        self._hip, self._tail, self._nu = names.index("hip"), names.index("tail"), len(names)
        self.reset()

    def reset(self) -> None:
        """Forget the per-hop state (call at every env reset)."""
        self.pump.reset()
        self.speed_integral = 0.0  # m, placement offset from the per-hop speed integral
        self.speed_reference = 0.0  # m/s, slews towards the command (robots start at rest)
        self.upright_pitch = 0.0  # rad, the body pitch taken as level (2 pi after a flip)
        self._hops_seen = 0

    def batch_state(self) -> dict:
        """The episode state, as ``baselines.batch`` stacks it."""
        return {"pump": self.pump.batch_state(), "speed_integral": self.speed_integral,
                "speed_reference": self.speed_reference, "upright_pitch": self.upright_pitch,
                "_hops_seen": self._hops_seen}

    def set_batch_state(self, state: dict) -> None:
        state = dict(state)
        self.pump.set_batch_state(state.pop("pump"))
        self.__dict__.update(state)

    def foot_placement(self, x_dot: float, target_speed: float, stance_time: float) -> float:
        """Forward foot offset from the hip at touchdown, m (Raibert, eq. (53))."""
        return (x_dot * stance_time / 2.0 + self.gains.k_r * (x_dot - target_speed)
                + self.speed_integral)

    def touchdown_angle(self, x_dot: float, target_speed: float, stance_time: float,
                        com_offset: float = 0.0, ops=SCALAR) -> float:
        """World leg angle at touchdown, rad (positive puts the foot behind the hip).

        The foot is placed ``foot_placement`` ahead of the centre of mass, which lies
        ``com_offset`` ahead of the hip (negative: behind, the tail's weight)."""
        offset = com_offset + self.foot_placement(x_dot, target_speed, stance_time)
        ratio = offset / self.leg_length
        angle = -ops.asin(ops.maximum(-1.0, ops.minimum(1.0, ratio)))
        g = self.gains.max_step_angle
        return ops.maximum(-g, ops.minimum(g, angle))

    def tail_load(self, p, ops=SCALAR) -> float:
        """Tail torque cancelling gravity and the leg's acceleration in stance, N m."""
        leg_force = -self.stiffness * p.leg_deflection() - self.damping * p.leg_rate()  # N
        tail_abs = p.body_pitch() + p.tail_angle()  # rad, from the horizontal, positive up
        return self.gains.k_load * self.tail_moment * ops.cos(tail_abs) \
            * ops.maximum(0.0, leg_force) / self.mass

    def act(self, env) -> np.ndarray:
        p, hops, g, ops = env.physics, env.hops, self.gains, env.ops
        self.pump.observe(hops, g.hop_height, ops)
        pitch, pitch_rate = p.body_pitch() - self.upright_pitch, p.body_pitch_rate()
        new = hops.hop_count != self._hops_seen
        if ops.any(new):  # once per hop, at the apex
            self._hops_seen = hops.hop_count
            command = env.target_speed if self.target_speed is None else self.target_speed
            step = command - self.speed_reference
            reference = self.speed_reference + ops.maximum(
                -g.max_speed_step, ops.minimum(g.max_speed_step, step))
            error = p.com_velocity()[0] - reference
            integral = ops.minimum(ops.maximum(self.speed_integral + g.k_ri * error,
                                               -g.integral_limit), g.integral_limit)
            self.speed_reference = ops.where(new, reference, self.speed_reference)
            self.speed_integral = ops.where(new, integral, self.speed_integral)
        tail_angle, tail_rate = p.tail_angle(), p.tail_rate()
        # flight
        target = self.touchdown_angle(p.com_velocity()[0], self.speed_reference,
                                      env.stance_estimate, p.com_offset(), ops)
        leg = pitch + p.hip_angle()  # world leg angle (``leg_world_angle``), upright-relative
        leg_rate = pitch_rate + p.hip_rate()
        hip_flight = -g.k_rp * (leg - target) - g.k_rd * leg_rate
        tail_flight = (g.k_fp * pitch + g.k_fd * pitch_rate
                       - g.k_tp * (tail_angle - g.tail_rest) - g.k_td * tail_rate)
        # stance: compression pumps, thrust damps the tail's absolute rate
        hip_stance = g.k_hp * pitch + g.k_hd * pitch_rate
        tail_stance = self.tail_load(p, ops) - g.k_ts * (tail_angle - g.tail_rest)
        tail_stance = tail_stance + ops.where(
            hops.phase == COMPRESSION,
            self.pump.compression_torque(p, g.hop_height, hops.standing_height, ops),
            -g.k_tm * (pitch_rate + tail_rate))
        flight = hops.phase == FLIGHT
        hip = ops.where(flight, hip_flight, hip_stance)
        tail = ops.where(flight, tail_flight, tail_stance)
        action = np.zeros(np.shape(hip) + (self._nu,), dtype=np.float32)
        action[..., self._hip] = np.clip(hip / self.hip_limit, -1.0, 1.0)
        action[..., self._tail] = np.clip(tail / self.tail_limit, -1.0, 1.0)
        return action
