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
    integral correction of it.
    """

    def __init__(self, physics, gains: EnergyPumpingGains):
        self.gains = gains
        self.mass = physics.sprung_mass()  # kg
        self.stiffness = physics.leg_stiffness()  # N/m
        self.omega = math.sqrt(self.stiffness / self.mass)  # rad/s
        self.beta = physics.leg_damping() / (2.0 * self.mass * self.omega)  # 1
        self.gravity = physics.gravity()  # m/s^2
        self.static_compression = self.mass * self.gravity / self.stiffness  # m
        self.tail_length = physics.tail_length()  # m
        self.reset()

    def reset(self) -> None:
        """Forget the per-hop correction (call at every env reset)."""
        self.correction = 0.0  # m, added to the feed-forward ||x||*
        self._hops_seen = 0

    def feedforward_cycle(self, target_height: float, standing_height: float) -> float:
        """||x||* (m) that the sec. 7 model predicts for the commanded apex height."""
        apex_over_touchdown = target_height + standing_height
        dw = slip.drop_compression(self.mass, self.stiffness, apex_over_touchdown,
                                   self.gravity)
        return dw - self.static_compression

    def observe(self, hops, target_height: float) -> None:
        """Per-hop correction: call every control step; acts once per new apex."""
        if hops.hop_count == self._hops_seen:
            return
        g = self.gains
        self._hops_seen = hops.hop_count
        error = target_height - hops.last_apex  # m of apex height
        # d(apex)/d(||x||) from eq. (75): k dw / (m g) - 1
        dw = self.feedforward_cycle(target_height, hops.standing_height) \
            + self.static_compression
        slope = self.stiffness * dw / (self.mass * self.gravity) - 1.0
        self.correction = float(np.clip(self.correction + g.k_i * error / slope,
                                        -g.correction_limit, g.correction_limit))

    def compression_torque(self, physics, target_height: float,
                           standing_height: float) -> float:
        """Tail torque of eq. (57), N m."""
        g = self.gains
        cycle = max(0.0, self.feedforward_cycle(target_height, standing_height)
                    + self.correction)
        k_t = slip.pumping_gain(cycle, self.beta, self.omega, g.epsilon)
        x1 = physics.leg_deflection() + self.static_compression
        x2 = physics.leg_rate() / self.omega
        return -self.mass * self.tail_length * k_t * x2 / (math.hypot(x1, x2) + g.epsilon)


class EnergyPumpingController:
    """Baseline for ``VerticalHop-v0``; see the module docstring.

    ``act(env)`` (the ``baselines.Controller`` protocol) reads the unwrapped env's physics
    accessors (``env.physics``), its hop tracker (``env.hops``) and command
    (``env.target_height``) and returns a normalised action; it never writes simulation
    state.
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

    def feedforward_cycle(self, target_height: float, standing_height: float) -> float:
        """||x||* (m) that the sec. 7 model predicts for the commanded apex height."""
        return self.pump.feedforward_cycle(target_height, standing_height)

    def act(self, env) -> np.ndarray:
        p, hops, g = env.physics, env.hops, self.gains
        self.pump.observe(hops, env.target_height)
        if hops.phase == FLIGHT:
            tau = -g.k_tp * (p.tail_angle() - g.tail_rest) - g.k_td * p.tail_rate()
        elif hops.phase == COMPRESSION:
            tau = self.pump.compression_torque(p, env.target_height, hops.standing_height)
        else:
            tau = -g.k_tm * p.tail_rate()
        action = np.zeros(self._nu, dtype=np.float32)
        action[self._tail_index] = np.clip(tau / self.tail_limit, -1.0, 1.0)
        return action
