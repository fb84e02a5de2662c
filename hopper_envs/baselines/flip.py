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

The controller is written over ``env.ops`` (``hopper_envs.ops``), so one controller also
acts on a vector env's whole batch (``baselines.batch.BatchController``): its states are
integers (``STATE_NAMES``), held as one array over the batch, and each step computes the
action of every state that some row is in and selects it per row.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from hopper_envs.baselines.raibert import RaibertController, RaibertGains
from hopper_envs.analytic import flip as flip_math
from hopper_envs.envs.flip_tracker import TWO_PI
from hopper_envs.envs.hop_tracker import FLIGHT, THRUST

#: the state machine's states, as integers so that a batch holds them in an array
PUMP, ARMED, FLIP_STANCE, FLIGHT_FLIP, LANDING, HOP_ON = range(6)
#: their names, by state (``FlipController.state_name``)
STATE_NAMES = ("pump", "armed", "flip_stance", "flight", "landing", "hop_on")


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
        self.flip_apex = math.nan  # m, the apex the coming flip was sized on
        self._hops_seen = 0
        self._torque_time = self._thrust_time = 0.0  # s, of the flip stance
        self._landing_stance = False
        #: one record per flip, predicted and measured figures (kept on a single env; a
        #: controller over a batch keeps none)
        self.log: list[dict] = []

    @property
    def state_name(self) -> str:
        """The state machine's state, by name (a single env's controller)."""
        return STATE_NAMES[self.state]

    @property
    def sizing(self) -> flip_math.FlipSizing | None:
        """The coming (or latest) flip's sizing, None before one is armed (a single env's
        controller)."""
        return None if self.flip_apex != self.flip_apex else self.plan(self.flip_apex)

    def batch_state(self) -> dict:
        """The episode state, as ``baselines.batch`` stacks it."""
        return {"hopper": self.hopper.batch_state(), "hop_on": self.hop_on.batch_state(),
                "state": self.state,
                "takeoff_momentum": self.takeoff_momentum, "flip_apex": self.flip_apex,
                "_hops_seen": self._hops_seen, "_torque_time": self._torque_time,
                "_thrust_time": self._thrust_time, "_landing_stance": self._landing_stance}

    def set_batch_state(self, state: dict) -> None:
        state = dict(state)
        self.hopper.set_batch_state(state.pop("hopper"))
        self.hop_on.set_batch_state(state.pop("hop_on"))
        self.__dict__.update(state)

    def plan(self, apex_height: float) -> flip_math.FlipSizing:
        """Eq. (78)-(79), (106), (109) for a flip hop of ``apex_height`` (m)."""
        return flip_math.FlipSizing(apex_height, self.thrust_time, self.inertia_stance,
                                    self.inertia_flight)

    def act(self, env) -> np.ndarray:
        """The normalised action for the env's current state: written over ``env.ops``, so
        that it runs on a single env's floats and on a vector env's batch view alike (one
        row per sub-env, each the action that sub-env's single env would get)."""
        p, hops, g, ops = env.physics, env.hops, self.gains, env.ops
        flight = hops.phase == FLIGHT
        new_apex = hops.hop_count != self._hops_seen
        self._hops_seen = hops.hop_count
        state = self.state
        arm = (state == PUMP) & new_apex & ((hops.last_apex >= g.flip_height)
                                            | (hops.hop_count >= g.max_pump_hops))
        if ops.any(arm):
            apex = hops.last_apex
            rate = flip_math.flip_rate(flip_math.flight_time(apex, ops))
            momentum = g.rate_margin * (self.inertia_flight * rate)  # sizing.angular_momentum
            self.takeoff_momentum = ops.where(arm, momentum, self.takeoff_momentum)
            self.flip_apex = ops.where(arm, apex, self.flip_apex)
            state = ops.where(arm, ARMED, state)
        to_stance = (state == ARMED) & (flight ^ True)
        self._torque_time = ops.where(to_stance, 0.0, self._torque_time)
        self._thrust_time = ops.where(to_stance, 0.0, self._thrust_time)
        state = ops.where(to_stance, FLIP_STANCE, state)
        takeoff = (state == FLIP_STANCE) & flight
        if ops.name == "scalar" and takeoff:
            sizing = self.sizing
            self.log.append({"predicted_torque": sizing.torque,
                             "predicted_takeoff_rate": sizing.takeoff_rate,
                             "applied_torque": g.torque, "torque_time": self._torque_time,
                             "thrust_time": self._thrust_time,
                             "takeoff_rate": p.body_pitch_rate(),
                             "takeoff_momentum": p.pitch_angular_momentum()})
        state = ops.where(takeoff, FLIGHT_FLIP, state)
        state = ops.where((state == FLIGHT_FLIP)
                          & (env.flip.flight_rotation >= TWO_PI - g.landing_gauge),
                          LANDING, state)
        touchdown = (state == LANDING) & (flight ^ True)
        if ops.any(touchdown):
            level = TWO_PI * ops.round(p.body_pitch() / TWO_PI)
            self.hop_on.upright_pitch = ops.where(touchdown, level, self.hop_on.upright_pitch)
            self._landing_stance = ops.where(touchdown, True, self._landing_stance)
        state = ops.where(touchdown, HOP_ON, state)
        self._landing_stance = self._landing_stance & (((state == HOP_ON) & flight) ^ True)
        self.state = state

        # the action of every state, each computed where some row is in it
        armed_flight = (state == ARMED) & flight & g.armed_flight
        hopping = ((state == PUMP) | (state == ARMED) | (state == FLIP_STANCE)) \
            & (armed_flight ^ True)
        hop_on = state == HOP_ON
        slide_hold = self._slide_force(p, 0.0)  # N, towards the extended tail
        slide_rest = slide_hold / self.limits[self._slide]
        tail = -g.k_tail_p * (p.tail_angle() - g.tail_hold) - g.k_tail_d * p.tail_rate()
        action = np.zeros(np.shape(state) + (3,), dtype=np.float32)
        choices = []  # (rows, action) in the order of the single env's branches
        if ops.any(armed_flight):
            torques = np.zeros(np.shape(state) + (3,))
            leg = p.body_pitch() + p.hip_angle()
            leg_rate = p.body_pitch_rate() + p.hip_rate()
            torques[..., self._hip] = (-g.raibert.k_rp * (leg - g.flip_touchdown_angle)
                                       - g.raibert.k_rd * leg_rate)
            torques[..., self._tail] = tail
            torques[..., self._slide] = slide_hold
            choices.append((armed_flight,
                            np.clip(torques / self.limits, -1.0, 1.0).astype(np.float32)))
        if ops.any(hopping):
            hop = _masked_act(self.hopper, env, hopping, ops).astype(np.float64)
            hop[..., self._slide] = slide_rest
            stance_thrust = (state == FLIP_STANCE) & ((hops.phase == THRUST)
                                                      | (g.thrust_only ^ True))
            if ops.any(stance_thrust):
                # eq. (83); the hip torque acts on the leg, its reaction -tau on the body
                below = p.pitch_angular_momentum() < self.takeoff_momentum
                self._torque_time = ops.where(stance_thrust & below,
                                              self._torque_time + env.dt, self._torque_time)
                self._thrust_time = ops.where(stance_thrust, self._thrust_time + env.dt,
                                              self._thrust_time)
                hip = ops.where(below, -g.torque, 0.0) / self.limits[self._hip]
                tail_thrust = (tail + self.hopper.tail_load(p, ops)) / self.limits[self._tail]
                hop[..., self._hip] = ops.where(stance_thrust, hip, hop[..., self._hip])
                hop[..., self._tail] = ops.where(stance_thrust, tail_thrust,
                                                 hop[..., self._tail])
            # the pump's action goes out as it is, the flip stance's clipped
            choices.append((hopping, _rows_where(
                state == FLIP_STANCE, np.clip(hop, -1.0, 1.0).astype(np.float32),
                hop.astype(np.float32))))
        if ops.any(hop_on):
            a = _masked_act(self.hop_on, env, hop_on, ops).astype(np.float64)
            # stance: remove the flip's angular momentum
            error = p.body_pitch() - self.hop_on.upright_pitch
            k_p = ops.where(self._landing_stance, g.landing_k_hp, g.hop_on_k_hp)
            k_l = ops.where(self._landing_stance, g.landing_k_l, g.hop_on_k_l)
            hip = (k_p * error + k_l * p.pitch_angular_momentum()) / self.limits[self._hip]
            a[..., self._hip] = ops.where(flight, a[..., self._hip], hip)
            a[..., self._slide] = slide_rest
            choices.append((hop_on, np.clip(a, -1.0, 1.0).astype(np.float32)))
        spin = (state == FLIGHT_FLIP) | (state == LANDING)
        if ops.any(spin):
            torques = np.zeros(np.shape(state) + (3,))
            # FLIGHT_FLIP: hold the hip, retract the tail
            hip_hold = -g.k_hip_p * p.hip_angle() - g.k_hip_d * p.hip_rate()
            # LANDING: extend the tail, swing the leg to the touchdown angle
            upright = TWO_PI * ops.round(p.body_pitch() / TWO_PI)
            leg = p.body_pitch() - upright + p.hip_angle()
            leg_rate = p.body_pitch_rate() + p.hip_rate()
            hip_landing = (-g.raibert.k_rp * (leg - g.landing_angle)
                           - g.raibert.k_rd * leg_rate)
            retracting = state == FLIGHT_FLIP
            torques[..., self._hip] = ops.where(retracting, hip_hold, hip_landing)
            torques[..., self._slide] = ops.where(retracting,
                                                  self._slide_force(p, self.travel),
                                                  slide_hold)
            torques[..., self._tail] = tail
            choices.append((spin, np.clip(torques / self.limits, -1.0, 1.0)
                            .astype(np.float32)))
        for rows, chosen in choices:
            action = _rows_where(rows, chosen, action)
        return action

    def _slide_force(self, p, target: float) -> float:
        """Tail slide PD towards ``target`` retraction (m), N (a float, or a batch's array
        on a batch view)."""
        g = self.gains
        return -g.k_slide_p * (p.tail_retraction() - target) - g.k_slide_d * \
            p.tail_retraction_rate()


def _masked_act(controller, env, rows, ops) -> np.ndarray:
    """``controller.act(env)``, keeping the controller's episode state only for ``rows``
    (a batch's bools, or True on a single env): the other rows did not call it."""
    if ops.name == "scalar" or rows.all():
        return controller.act(env)
    before = controller.batch_state()
    action = controller.act(env)
    after = controller.batch_state()
    controller.set_batch_state(_select(rows, after, before))
    return action


def _rows_where(rows, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The action rows of ``a`` where ``rows`` (a batch's bools, or one bool) else ``b``."""
    return np.where(np.asarray(rows)[..., None], a, b)


def _select(rows: np.ndarray, a, b):
    """``a`` where ``rows`` else ``b``, over equal nested dicts of ``(n,)`` arrays."""
    if isinstance(a, dict):
        return {k: _select(rows, a[k], b[k]) for k in a}
    return np.where(rows, a, b)
