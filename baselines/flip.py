"""Front flip with tail retraction, for ``FrontFlip-v0`` (hopping-robot document, sec. 8-9
and 13, with eq. (107)/(109) corrected: from (106) the pre-take-off rate is
``phi_dot** = (I_flight / I_stance) phi_dot*``; (107) and (109) invert the ratio).

The controller is a small state machine around the forward-hopping baseline
(``baselines.raibert``, run at zero speed):

1. ``pump``: hop in place with the tail pumping towards ``pump_height``; once an apex
   reaches ``flip_height`` (or after ``max_pump_hops`` hops, so that the flip cannot be
   postponed for ever) the next stance is the flip stance.
2. ``flip stance``: compression as in hopping; in the thrust phase the hip applies the
   constant torque ``tau*`` of eq. (82)-(83) while the pitch rate is below the take-off
   rate ``phi_dot**`` of eq. (106), corrected: ``phi_dot** = (I_flight / I_stance)
   phi_dot*``, with ``phi_dot* = (2 pi - phi*) / T_flight`` (79) and ``T_flight`` from the
   apex of the hop before (78). The tail is held rigid to the body (relative PD plus the
   stance load cancellation), so the whole stance inertia takes the momentum.
3. ``flight``: retract the tail (slide PD to full travel) and hold the hip; the pitch
   inertia falls to ``I_flight`` and the body spins up by ``I_stance / I_flight``.
4. ``landing`` (sec. 13's landing gauge): once the flight's rotation reaches
   ``2 pi - landing_gauge``, extend the tail (which slows the spin) and swing the leg to
   the touchdown angle of the stepping rule, measured from upright (2 pi).
5. ``hop on``: after touchdown, the hopping baseline with its level attitude at 2 pi and a
   stiffer stance attitude servo for the landing stance, which removes the residual
   angular momentum through the ground.

Privileged state (the env's physics accessors ``env.physics``, hop and flip trackers
``env.hops``, ``env.flip``, the stance time ``env.stance_estimate`` and the control step
``env.dt``) is read, never written.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from baselines.raibert import RaibertController, RaibertGains
from hopper_envs.analytic import flip as flip_math
from hopper_envs.envs.flip_tracker import TWO_PI
from hopper_envs.envs.hop_tracker import FLIGHT, THRUST

PUMP, ARMED, FLIP_STANCE, FLIGHT_FLIP, LANDING, HOP_ON = (
    "pump", "armed", "flip_stance", "flight", "landing", "hop_on")


@dataclass(frozen=True)
class FlipGains:
    """Frozen controller gains (units in the comments)."""

    pump_height: float = 0.13  # m, apex the tail pump aims at while building up
    flip_height: float = 0.10  # m, apex above standing that launches the flip
    max_pump_hops: int = 8  # hops after which the flip is launched from whatever apex
    torque: float = 20.0  # N m, tau* of eq. (82): the hip's limit, above eq. (109)'s need
    thrust_only: bool = True  # torque in the thrust phase only (eq. 80), else all stance
    rate_margin: float = 1.1  # 1, factor on the take-off momentum I_stance phi_dot** (106)
    armed_flight: bool = True  # the flight before the flip stance sets up the touchdown
    flip_touchdown_angle: float = 0.45  # rad, world leg angle at the flip touchdown, + behind
    tail_hold: float = 0.5  # rad, tail angle held relative to the body for the flip stance
    k_tail_p: float = 40.0  # N m/rad, tail hold PD
    k_tail_d: float = 1.0  # N m s/rad
    k_slide_p: float = 3000.0  # N/m, tail slide PD (retract / extend)
    k_slide_d: float = 40.0  # N s/m
    k_hip_p: float = 15.0  # N m/rad, flight hip PD
    k_hip_d: float = 0.3  # N m s/rad
    landing_gauge: float = 1.6  # rad before the full turn at which landing starts (sec. 13)
    landing_angle: float = 0.0  # rad, world leg angle at touchdown from upright
    landing_k_hp: float = 10.0  # N m/rad, attitude P of the landing stance
    landing_k_l: float = 50.0  # 1/s, angular-momentum gain of the landing stance (N m per N m s)
    hop_on_k_hp: float = 18.0  # N m/rad, attitude P of the later stances
    hop_on_k_l: float = 20.0  # 1/s, angular-momentum gain of the later stances
    hop_on_height: float = 0.07  # m, apex of the hops after the landing
    raibert: RaibertGains = RaibertGains()


class FlipController:
    """Baseline for ``FrontFlip-v0``; see the module docstring.

    ``act(env)`` (the ``baselines.Controller`` protocol) returns a normalised (hip, tail,
    tail slide) action.
    """

    def __init__(self, env, gains: FlipGains = FlipGains()):
        self.gains = gains
        p = env.physics
        # both hop in place: the speed set-point is 0
        self.hopper = RaibertController(
            env, dataclasses.replace(gains.raibert, hop_height=gains.pump_height), 0.0)
        self.hop_on = RaibertController(
            env, dataclasses.replace(gains.raibert, hop_height=gains.hop_on_height), 0.0)
        self.limits = np.array([p.actuator_limit(n) for n in env.actuator_names])
        names = env.actuator_names
        self._hip, self._tail, self._slide = (names.index(n)
                                              for n in ("hip", "tail", "tail_slide"))
        self.travel = p.tail_travel()  # m
        self.inertia_stance = p.pitch_inertia_at(0.0)  # kg m^2, tail extended
        self.inertia_flight = p.pitch_inertia_at(self.travel)  # kg m^2, retracted
        self.thrust_time = 0.5 * env.stance_estimate  # s, T_thrust
        self.reset()

    def reset(self) -> None:
        """Back to pumping (call at every env reset)."""
        self.hopper.reset()
        self.hop_on.reset()
        self.state = PUMP
        self.takeoff_momentum = math.inf  # N m s, I_stance phi_dot** of the coming flip
        self.sizing = None
        self._hops_seen = 0
        self.log: list[dict] = []  # one record per flip: predicted and measured figures

    def plan(self, apex_height: float) -> flip_math.FlipSizing:
        """Eq. (78)-(79), (106), (109) for a flip hop of ``apex_height`` (m)."""
        return flip_math.FlipSizing(apex_height, self.thrust_time, self.inertia_stance,
                                    self.inertia_flight)

    def act(self, env) -> np.ndarray:
        p, hops, g = env.physics, env.hops, self.gains
        new_apex = hops.hop_count != self._hops_seen
        self._hops_seen = hops.hop_count
        if self.state == PUMP and new_apex and (hops.last_apex >= g.flip_height
                                                or hops.hop_count >= g.max_pump_hops):
            self.state = ARMED
            self.sizing = self.plan(hops.last_apex)
            self.takeoff_momentum = g.rate_margin * self.sizing.angular_momentum
        if self.state == ARMED and hops.phase != FLIGHT:
            self.state = FLIP_STANCE
            self._torque_time = self._thrust_time = 0.0
        if self.state == FLIP_STANCE and hops.phase == FLIGHT:
            self.state = FLIGHT_FLIP
            self.log.append({"predicted_torque": self.sizing.torque,
                             "predicted_takeoff_rate": self.sizing.takeoff_rate,
                             "applied_torque": g.torque, "torque_time": self._torque_time,
                             "thrust_time": self._thrust_time,
                             "takeoff_rate": p.body_pitch_rate(),
                             "takeoff_momentum": p.pitch_angular_momentum()})
        if self.state == FLIGHT_FLIP and env.flip.flight_rotation >= TWO_PI - g.landing_gauge:
            self.state = LANDING
        if self.state == LANDING and hops.phase != FLIGHT:
            self.state = HOP_ON
            self.hop_on.upright_pitch = TWO_PI * round(p.body_pitch() / TWO_PI)
            self._landing_stance = True
        if self.state == HOP_ON and hops.phase == FLIGHT:
            self._landing_stance = False

        if self.state == ARMED and hops.phase == FLIGHT and g.armed_flight:
            torques = np.zeros(3)
            leg = p.body_pitch() + p.hip_angle()
            leg_rate = p.body_pitch_rate() + p.hip_rate()
            torques[self._hip] = (-g.raibert.k_rp * (leg - g.flip_touchdown_angle)
                                  - g.raibert.k_rd * leg_rate)
            torques[self._tail] = (-g.k_tail_p * (p.tail_angle() - g.tail_hold)
                                   - g.k_tail_d * p.tail_rate())
            torques[self._slide] = self._slide_force(p, 0.0)
            return np.clip(torques / self.limits, -1.0, 1.0).astype(np.float32)
        if self.state in (PUMP, ARMED):
            action = self.hopper.act(env)
            action[self._slide] = self._slide_force(p, 0.0) / self.limits[self._slide]
            return action
        if self.state == HOP_ON:
            action = self.hop_on.act(env)
            if hops.phase != FLIGHT:  # stance: remove the flip's angular momentum
                error = p.body_pitch() - self.hop_on.upright_pitch
                k_p, k_l = ((g.landing_k_hp, g.landing_k_l) if self._landing_stance
                            else (g.hop_on_k_hp, g.hop_on_k_l))
                hip = k_p * error + k_l * p.pitch_angular_momentum()
                action[self._hip] = hip / self.limits[self._hip]
            action[self._slide] = self._slide_force(p, 0.0) / self.limits[self._slide]
            return np.clip(action, -1.0, 1.0).astype(np.float32)

        torques = np.zeros(3)
        tail = (-g.k_tail_p * (p.tail_angle() - g.tail_hold) - g.k_tail_d * p.tail_rate())
        if self.state == FLIP_STANCE:
            action = self.hopper.act(env)  # compression: pumping and attitude as usual
            if hops.phase == THRUST or not g.thrust_only:
                below = p.pitch_angular_momentum() < self.takeoff_momentum
                # eq. (83); the hip torque acts on the leg, its reaction -tau on the body
                hip = -g.torque if below else 0.0
                self._torque_time += env.dt if below else 0.0
                self._thrust_time += env.dt
                action[self._hip] = hip / self.limits[self._hip]
                action[self._tail] = (tail + self.hopper.tail_load(p)) / self.limits[self._tail]
            action[self._slide] = self._slide_force(p, 0.0) / self.limits[self._slide]
            return np.clip(action, -1.0, 1.0).astype(np.float32)
        if self.state == FLIGHT_FLIP:
            torques[self._hip] = -g.k_hip_p * p.hip_angle() - g.k_hip_d * p.hip_rate()
            torques[self._slide] = self._slide_force(p, self.travel)
        else:  # LANDING: extend the tail, swing the leg to the touchdown angle
            upright = TWO_PI * round(p.body_pitch() / TWO_PI)
            leg = p.body_pitch() - upright + p.hip_angle()
            leg_rate = p.body_pitch_rate() + p.hip_rate()
            torques[self._hip] = (-g.raibert.k_rp * (leg - g.landing_angle)
                                  - g.raibert.k_rd * leg_rate)
            torques[self._slide] = self._slide_force(p, 0.0)
        torques[self._tail] = tail
        return np.clip(torques / self.limits, -1.0, 1.0).astype(np.float32)

    def _slide_force(self, p, target: float) -> float:
        """Tail slide PD towards ``target`` retraction (m), N."""
        g = self.gains
        return -g.k_slide_p * (p.tail_retraction() - target) - g.k_slide_d * \
            p.tail_retraction_rate()

