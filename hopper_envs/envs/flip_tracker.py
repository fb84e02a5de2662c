"""Flip bookkeeping for ``FrontFlip-v0``: rotation per flight, landing, hops after landing.

The body pitch is the ``rooty`` hinge angle: cumulative, never wrapped, so a full forward
turn reads 2 pi (and a turn across the +-pi wrap of an orientation-derived angle is still
one turn). Rotation is measured per flight, from the pitch at lift-off.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

TWO_PI = 2.0 * math.pi

#: landing states
PENDING, UPRIGHT, OFF = "pending", "upright", "off"


def upright_error(pitch: float) -> float:
    """Pitch from the nearest upright attitude (a multiple of 2 pi), rad, in [-pi, pi]."""
    return pitch - TWO_PI * round(pitch / TWO_PI)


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
        return self.landing_state == UPRIGHT and self.hops_after_landing >= self.hops_needed

    def update(self, pitch: float, pitch_rate: float, in_flight: bool,
               apex_event: bool) -> float:
        """Advance one control step; return the increase of ``progress`` (rad)."""
        self.landing_event = False
        if abs(pitch_rate) > self.peak_pitch_rate:
            self.peak_pitch_rate = abs(pitch_rate)
        if in_flight and not self.in_flight:  # lift-off
            self.takeoff_pitch = pitch
        gained = 0.0
        if in_flight:
            self.flight_rotation = pitch - self.takeoff_pitch
            if self.flight_rotation > self.max_rotation:
                before = self.progress
                self.max_rotation = self.flight_rotation
                gained = self.progress - before
        elif self.in_flight and self.landing_state == PENDING \
                and self.flight_rotation >= self.min_rotation:  # touchdown after a flip
            self.landing_event = True
            self.landing_error = upright_error(pitch)
            self.landing_state = (UPRIGHT if abs(self.landing_error) <= self.landing_tolerance
                                  else OFF)
        if apex_event and self.landing_state == UPRIGHT:
            self.hops_after_landing += 1
        self.in_flight = in_flight
        return gained
