"""Hop bookkeeping shared by the tailed-hopper tasks: phase, touchdown, lift-off, apex."""

from __future__ import annotations

from dataclasses import dataclass

from hopper_envs.physics.tailed_hopper import GRAVITY, TailedHopperPhysics

FLIGHT, COMPRESSION, THRUST = "flight", "compression", "thrust"


@dataclass
class HopTracker:
    """Phase and per-hop events, updated once per control step.

    Attributes:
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
        self.phase = self._phase_of(physics)
        self._stance_start = physics.data.time

    def update(self, physics: TailedHopperPhysics) -> None:
        """Advance by one control step."""
        z, z_dot, t = physics.torso_height(), physics.torso_z_velocity(), physics.data.time
        phase = self._phase_of(physics)
        was_flight = self.phase == FLIGHT
        self.touchdown_event = was_flight and phase != FLIGHT
        self.liftoff_event = not was_flight and phase == FLIGHT
        self.apex_event = was_flight and phase == FLIGHT and self._z_dot > 0.0 >= z_dot
        if self.apex_event:
            # ballistic interpolation from the previous sample (control steps are 2 ms)
            apex = self._z + self._z_dot * self._z_dot / (2.0 * GRAVITY)
            self.last_apex = apex - self.standing_height
            self.hop_count += 1
        if self.touchdown_event:
            self._stance_start = t
            self.max_compression = 0.0
        if phase != FLIGHT:
            self.max_compression = max(self.max_compression, -physics.leg_deflection())
        if self.liftoff_event:
            self.stance_duration = t - self._stance_start
        self.phase, self._z, self._z_dot = phase, z, z_dot

    @staticmethod
    def _phase_of(physics: TailedHopperPhysics) -> str:
        if not physics.foot_in_contact():
            return FLIGHT
        return COMPRESSION if physics.leg_rate() < 0.0 else THRUST
