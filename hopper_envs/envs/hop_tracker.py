"""Hop bookkeeping shared by the tailed-hopper tasks: phase, touchdown, lift-off, apex."""

from __future__ import annotations

from dataclasses import dataclass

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
               in_contact: bool, time: float) -> None:
        """Advance by one control step, from the torso height and vertical velocity (m,
        m/s), the spring deflection and rate (m, m/s), foot contact and the time (s)."""
        phase = self.phase_of(in_contact, leg_rate)
        was_flight = self.phase == FLIGHT
        self.touchdown_event = was_flight and phase != FLIGHT
        self.liftoff_event = not was_flight and phase == FLIGHT
        self.apex_event = was_flight and phase == FLIGHT and self._z_dot > 0.0 >= z_dot
        if self.apex_event:
            # ballistic interpolation from the previous sample (control steps are 2 ms)
            apex = self._z + self._z_dot * self._z_dot / (2.0 * self.gravity)
            self.last_apex = apex - self.standing_height
            self.hop_count += 1
        if self.touchdown_event:
            self._stance_start = time
            self.max_compression = 0.0
        if phase != FLIGHT and -leg_deflection > self.max_compression:
            self.max_compression = -leg_deflection
        if self.liftoff_event:
            self.stance_duration = time - self._stance_start
        self.phase, self._z, self._z_dot = phase, z, z_dot

    @staticmethod
    def phase_of(in_contact: bool, leg_rate: float) -> str:
        """The hop phase from foot contact and the spring rate (m/s)."""
        if not in_contact:
            return FLIGHT
        return COMPRESSION if leg_rate < 0.0 else THRUST
