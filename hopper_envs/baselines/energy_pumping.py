"""Tail energy pumping with apex-height control for ``VerticalHop-v0``.

Derivation (hopping-robot document, sec. 3.2, 4 and 7, with eq. (59)/(61) corrected: with J
as printed the first row has the wrong sign; the pumped oscillator is x1_dot = omega x2,
x2_dot = -omega x1 - 2 beta omega x2 + tau / omega, tau a force per unit mass, and its limit
cycle ||x||* = k_t / (2 beta omega^2) - epsilon):

* Compression (foot down, spring shortening), eq. (57): the tail torque
  ``tau = -m l2 k_t x2 / (||x|| + eps)`` pushes the body along its velocity through the
  reaction at the tail pivot (a torque tau on the tail is a force of about tau / l2 on the
  body), which is the pumping force per unit mass ``k_t x2 / (||x|| + eps)`` of eq. (60).
  Here ``x1 = l1 - l01 + m g / k`` (deflection from the loaded equilibrium, sec. 7) and
  ``x2 = l1_dot / omega``.
* Thrust (spring lengthening), eq. (58): angular-momentum control. With the body pitch held
  by the guide, ``tau = k_tm (phi1_dot + phi2_dot)`` reduces to damping the tail rate,
  ``tau = -k_tm tail_rate``; braking the tail pushes the rising body up.
* Flight, eq. (52): tail PD back to its rest angle for the next stroke.
* Apex height (sec. 7): the target bottom compression ``dw`` for the commanded apex follows
  from eq. (75); the limit cycle of sec. 4 puts the bottom of the stance at
  ``||x||* = dw - m g / k``, so eq. (66) gives the feed-forward gain
  ``k_t = 2 beta omega^2 (||x||* + eps)``. The document notes (fig. 13) that the sampled,
  compression-only pumping settles on a smaller cycle than predicted; a per-hop integral
  correction on ``||x||*`` removes that bias.

Assumptions: vertical motion only (the guide), massless foot and leg, rigid tail rod.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hopper_envs.analytic import slip
from hopper_envs.envs.hop_tracker import COMPRESSION, FLIGHT
from hopper_envs.ops import SCALAR


@dataclass(frozen=True)
class EnergyPumpingGains:
    """Frozen controller gains (units in the comments)."""

    epsilon: float = 0.002  # m, saturation parameter of eq. (57)
    k_tm: float = 0.3  # N m s/rad, thrust-phase tail-rate damping, eq. (58)
    k_tp: float = 8.0  # N m/rad, flight tail PD, eq. (52)
    k_td: float = 0.4  # N m s/rad, flight tail PD, eq. (52)
    tail_rest: float = 0.0  # rad, tail angle phi2* held in flight
    k_i: float = 1.5  # 1, per-hop correction: d||x||* = k_i * apex error / (d apex / d||x||)
    correction_limit: float = 0.08  # m, bound on the accumulated correction of ||x||*


class ApexPump:
    """Tail energy pumping towards a commanded apex height (eq. (57), (66), (75)).

    The compression-phase piece of ``EnergyPumpingController``, shared with the forward
    hopping baseline: a feed-forward limit-cycle radius from the apex command and a per-hop
    integral correction of it. Written over ``ops`` (``hopper_envs.ops``): its state and
    arguments are one simulation's floats, or a batch's ``(num_envs,)`` arrays
    (``baselines.batch``).
    """

    def __init__(self, physics, gains: EnergyPumpingGains):
        self.gains = gains
        self.mass = physics.sprung_mass()  # kg
        self.stiffness = physics.leg_stiffness()  # N/m
        self.omega = math.sqrt(self.stiffness / self.mass)  # rad/s
        self.beta = physics.leg_damping() / (2.0 * self.mass * self.omega)  # 1
        self.gravity = physics.gravity()  # m/s^2
        self.static_compression = self.mass * self.gravity / self.stiffness  # m
        # m, the extended tail (a retracting tail's length at construction would be the
        # state the env was left in: a reset's noise)
        self.tail_length = physics.tail_length_extended()
        self.reset()

    def reset(self) -> None:
        """Forget the per-hop correction (call at every env reset)."""
        self.correction = 0.0  # m, added to the feed-forward ||x||*
        self._hops_seen = 0

    def batch_state(self) -> dict:
        """The episode state, as ``baselines.batch`` stacks it."""
        return {"correction": self.correction, "_hops_seen": self._hops_seen}

    def set_batch_state(self, state: dict) -> None:
        self.correction, self._hops_seen = state["correction"], state["_hops_seen"]

    def feedforward_cycle(self, target_height: float, standing_height: float,
                          ops=SCALAR) -> float:
        """||x||* (m) that the sec. 7 model predicts for the commanded apex height."""
        apex_over_touchdown = target_height + standing_height
        dw = slip.drop_compression(self.mass, self.stiffness, apex_over_touchdown,
                                   self.gravity, ops)
        return dw - self.static_compression

    def observe(self, hops, target_height: float, ops=SCALAR) -> None:
        """Per-hop correction: call every control step; acts once per new apex."""
        new = hops.hop_count != self._hops_seen
        if not ops.any(new):
            return
        g = self.gains
        self._hops_seen = hops.hop_count
        error = target_height - hops.last_apex  # m of apex height
        # d(apex)/d(||x||) from eq. (75): k dw / (m g) - 1
        dw = self.feedforward_cycle(target_height, hops.standing_height, ops) \
            + self.static_compression
        slope = self.stiffness * dw / (self.mass * self.gravity) - 1.0
        corrected = ops.minimum(ops.maximum(self.correction + g.k_i * error / slope,
                                            -g.correction_limit), g.correction_limit)
        self.correction = ops.where(new, corrected, self.correction)

    def compression_torque(self, physics, target_height: float,
                           standing_height: float, ops=SCALAR) -> float:
        """Tail torque of eq. (57), N m."""
        g = self.gains
        cycle = ops.maximum(0.0, self.feedforward_cycle(target_height, standing_height, ops)
                            + self.correction)
        k_t = slip.pumping_gain(cycle, self.beta, self.omega, g.epsilon)
        x1 = physics.leg_deflection() + self.static_compression
        x2 = physics.leg_rate() / self.omega
        return -self.mass * self.tail_length * k_t * x2 / (ops.hypot(x1, x2) + g.epsilon)


class EnergyPumpingController:
    """Baseline for ``VerticalHop-v0``; see the module docstring.

    ``act(env)`` (the ``baselines.Controller`` protocol) reads the unwrapped env's physics
    accessors (``env.physics``), its hop tracker (``env.hops``) and command
    (``env.target_height``) and returns a normalised action; it never writes simulation
    state. It is written over ``env.ops``, so it also acts on a vector env's whole batch
    at once (``baselines.batch.BatchController``).
    """

    def __init__(self, env, gains: EnergyPumpingGains = EnergyPumpingGains()):
        self.gains = gains
        self.pump = ApexPump(env.physics, gains)
        self.tail_limit = env.physics.actuator_limit("tail")  # N m
        self._tail_index = env.actuator_names.index("tail")
        self._nu = len(env.actuator_names)

    # the pump's constants, for plots and tests
    omega = property(lambda self: self.pump.omega)
    static_compression = property(lambda self: self.pump.static_compression)

    def reset(self) -> None:
        """Forget the per-hop correction (call at every env reset)."""
        self.pump.reset()

    def batch_state(self) -> dict:
        """The episode state (the pump's correction), as ``baselines.batch`` stacks it."""
        return self.pump.batch_state()

    def set_batch_state(self, state: dict) -> None:
        self.pump.set_batch_state(state)

    def feedforward_cycle(self, target_height: float, standing_height: float) -> float:
        """||x||* (m) that the sec. 7 model predicts for the commanded apex height."""
        return self.pump.feedforward_cycle(target_height, standing_height)

    def act(self, env) -> np.ndarray:
        p, hops, g, ops = env.physics, env.hops, self.gains, env.ops
        self.pump.observe(hops, env.target_height, ops)
        tail_angle, tail_rate = p.tail_angle(), p.tail_rate()
        flight = -g.k_tp * (tail_angle - g.tail_rest) - g.k_td * tail_rate
        compression = self.pump.compression_torque(p, env.target_height,
                                                   hops.standing_height, ops)
        thrust = -g.k_tm * tail_rate
        tau = ops.where(hops.phase == FLIGHT, flight,
                        ops.where(hops.phase == COMPRESSION, compression, thrust))
        action = np.zeros(np.shape(tau) + (self._nu,), dtype=np.float32)
        action[..., self._tail_index] = np.clip(tau / self.tail_limit, -1.0, 1.0)
        return action
