"""Flip bookkeeping for ``FrontFlip-v0``: rotation per flight, landing, hops after landing.

The body pitch is the ``rooty`` hinge angle: cumulative, never wrapped, so a full forward
turn reads 2 pi (and a turn across the +-pi wrap of an orientation-derived angle is still
one turn). Rotation is measured per flight, from the pitch at lift-off.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from hopper_envs.ops import SCALAR

TWO_PI = 2.0 * math.pi

#: landing states
PENDING, UPRIGHT, OFF = "pending", "upright", "off"


def upright_error(pitch: float, ops=SCALAR) -> float:
    """Pitch from the nearest upright attitude (a multiple of 2 pi), rad, in [-pi, pi]."""
    return pitch - TWO_PI * ops.round(pitch / TWO_PI)


@dataclass
class FlipTracker:
    """Per-flight rotation and the flip success predicate, updated once per control step.

    Success (documented in ``FrontFlip-v0``): a single flight turns the body forward by at
    least ``min_rotation``; it ends in a landing with the body within ``landing_tolerance``
    of upright; then at least ``hops_needed`` hops (apexes) follow with no fall.

    Attributes:
        in_flight: the foot is off the ground.
        flight_rotation: pitch change since the latest lift-off, rad (the flight in
            progress, or the latest one once landed).
        max_rotation: the largest rotation of any one flight so far, rad.
        progress: ``min(max_rotation, 2 pi)``, the ratchet the rotation reward pays on.
        landing_state: ``"pending"`` until a flip flight lands, then ``"upright"`` or
            ``"off"`` (not within ``landing_tolerance``).
        landing_error: upright error at that touchdown, rad (0 while pending).
        hops_after_landing: apexes since the upright landing.
        peak_pitch_rate: largest |pitch rate| so far, rad/s.
    """

    min_rotation: float = TWO_PI - 0.35
    landing_tolerance: float = 0.35
    hops_needed: int = 3
    in_flight: bool = True
    takeoff_pitch: float = 0.0
    flight_rotation: float = 0.0
    max_rotation: float = 0.0
    landing_state: str = PENDING
    landing_error: float = 0.0
    landing_event: bool = False
    hops_after_landing: int = 0
    peak_pitch_rate: float = 0.0

    def start(self, pitch: float, in_flight: bool) -> None:
        """Initialise from the state at reset."""
        self.in_flight, self.takeoff_pitch = in_flight, pitch

    @property
    def progress(self) -> float:
        """``min(max_rotation, 2 pi)``: the ratchet the rotation reward pays on, rad."""
        return min(self.max_rotation, TWO_PI)

    @property
    def success(self) -> bool:
        """The success predicate (see the class docstring)."""
        return (self.landing_state == UPRIGHT) & (self.hops_after_landing >= self.hops_needed)

    def update(self, pitch: float, pitch_rate: float, in_flight: bool,
               apex_event: bool, ops=SCALAR) -> float:
        """Advance one control step; return the increase of ``progress`` (rad). (A vector
        env's tracker holds arrays and advances them with ``ops=hopper_envs.ops.ARRAY``.)"""
        where, rate = ops.where, abs(pitch_rate)
        self.peak_pitch_rate = where(rate > self.peak_pitch_rate, rate, self.peak_pitch_rate)
        self.takeoff_pitch = where(in_flight & (self.in_flight ^ True), pitch,
                                   self.takeoff_pitch)  # lift-off
        self.flight_rotation = where(in_flight, pitch - self.takeoff_pitch,
                                     self.flight_rotation)
        improved = in_flight & (self.flight_rotation > self.max_rotation)
        before = ops.minimum(self.max_rotation, TWO_PI)
        self.max_rotation = where(improved, self.flight_rotation, self.max_rotation)
        gained = where(improved, ops.minimum(self.max_rotation, TWO_PI) - before, 0.0)
        # touchdown after a flip
        landing = ((in_flight ^ True) & self.in_flight & (self.landing_state == PENDING)
                   & (self.flight_rotation >= self.min_rotation))
        error = upright_error(pitch, ops)
        self.landing_event = landing
        self.landing_error = where(landing, error, self.landing_error)
        self.landing_state = where(
            landing, where(abs(error) <= self.landing_tolerance, UPRIGHT, OFF),
            self.landing_state)
        self.hops_after_landing = self.hops_after_landing + (
            apex_event & (self.landing_state == UPRIGHT))
        self.in_flight = in_flight
        return gained
