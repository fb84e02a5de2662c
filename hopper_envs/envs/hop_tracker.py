"""Hop bookkeeping shared by the tailed-hopper tasks: phase, touchdown, lift-off, apex."""

from __future__ import annotations

from dataclasses import dataclass

from hopper_envs.ops import SCALAR
from hopper_envs.physics.tailed_hopper import TailedHopperPhysics

FLIGHT, COMPRESSION, THRUST = "flight", "compression", "thrust"


@dataclass
class HopTracker:
    """Phase and per-hop events, updated once per control step.

    Attributes:
        standing_height: torso height at rest on the ground, m.
        gravity: magnitude of the model's gravity, m/s^2 (the apex interpolation).
        phase: ``"flight"``, ``"compression"`` (foot down, spring shortening) or
            ``"thrust"`` (foot down, spring lengthening).
        hop_count: apexes seen since reset (one per flight that rises).
        last_apex: torso height of the latest apex above the standing height, m; nan
            before the first apex.
        apex_event: an apex occurred during the latest control step.
        stance_duration: duration of the latest complete stance, s (nan before one).
        max_compression: largest spring compression of the latest stance, m.
    """

    standing_height: float
    gravity: float
    phase: str = FLIGHT
    hop_count: int = 0
    last_apex: float = float("nan")
    apex_event: bool = False
    touchdown_event: bool = False
    liftoff_event: bool = False
    stance_duration: float = float("nan")
    max_compression: float = 0.0
    _stance_start: float = 0.0
    _z: float = 0.0
    _z_dot: float = 0.0

    def start(self, physics: TailedHopperPhysics) -> None:
        """Initialise from the state at reset."""
        self._z, self._z_dot = physics.torso_height(), physics.torso_z_velocity()
        self.phase = self.phase_of(physics.foot_in_contact(), physics.leg_rate())
        self._stance_start = physics.data.time

    def update(self, z: float, z_dot: float, leg_deflection: float, leg_rate: float,
               in_contact: bool, time: float, ops=SCALAR) -> None:
        """Advance by one control step, from the torso height and vertical velocity (m,
        m/s), the spring deflection and rate (m, m/s), foot contact and the time (s).

        A vector env's tracker holds ``(num_envs,)`` arrays in every field and advances
        them all with ``ops=hopper_envs.ops.ARRAY``."""
        if ops is SCALAR:
            in_contact = bool(in_contact)
        (self.hop_count, self.last_apex, self.apex_event, self.touchdown_event,
         self.liftoff_event, self.stance_duration, self.max_compression,
         self._stance_start) = advance_hops(
            self.phase == FLIGHT, self._z, self._z_dot, self.hop_count, self.last_apex,
            self.stance_duration, self.max_compression, self._stance_start,
            z, z_dot, leg_deflection, in_contact, time, self.standing_height, self.gravity,
            ops)
        self.phase, self._z, self._z_dot = self.phase_of(in_contact, leg_rate, ops), z, z_dot

    @staticmethod
    def phase_of(in_contact: bool, leg_rate: float, ops=SCALAR) -> str:
        """The hop phase from foot contact and the spring rate (m/s)."""
        return ops.where(in_contact, ops.where(leg_rate < 0.0, COMPRESSION, THRUST), FLIGHT)


def advance_hops(was_flight, z_prev, z_dot_prev, hop_count, last_apex, stance_duration,
                 max_compression, stance_start, z, z_dot, leg_deflection, in_contact, time,
                 standing_height, gravity, ops=SCALAR):
    """One control step of the hop bookkeeping, on one simulation's floats or a batch's
    arrays (``ops``, see ``hopper_envs.ops``): ``HopTracker.update`` and the vector envs
    both run it.

    Returns ``(hop_count, last_apex, apex_event, touchdown_event, liftoff_event,
    stance_duration, max_compression, stance_start)`` after the step.
    """
    where = ops.where
    flight = in_contact ^ True
    touchdown = was_flight & in_contact
    liftoff = (was_flight ^ True) & flight
    apex = was_flight & flight & (z_dot_prev > 0.0) & (0.0 >= z_dot)
    # ballistic interpolation from the previous sample (control steps are 2 ms)
    last_apex = where(apex, z_prev + z_dot_prev * z_dot_prev / (2.0 * gravity)
                      - standing_height, last_apex)
    hop_count = hop_count + apex
    stance_start = where(touchdown, time, stance_start)
    max_compression = where(touchdown, 0.0, max_compression)
    max_compression = where(in_contact & (-leg_deflection > max_compression),
                            -leg_deflection, max_compression)
    stance_duration = where(liftoff, time - stance_start, stance_duration)
    return (hop_count, last_apex, apex, touchdown, liftoff, stance_duration, max_compression,
            stance_start)
