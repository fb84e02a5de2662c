"""Front-flip sizing: the hopping-robot document's sec. 8-9, with eq. (107)/(109) corrected.

A flip is a sizing problem first. The hop height fixes the flight time (78), the flight time
the rotation rate a full turn needs (79), the rate and the stance/flight pitch inertias the
angular momentum at take-off (106), and the thrust time the hip torque (80)-(82), (108)-(109).
The leg's stored energy bounds the hop height (75).

Correction: (106) ``I_stance phi_dot** = I_flight phi_dot*`` gives the pre-take-off rate
``phi_dot** = (I_flight / I_stance) phi_dot*``, *smaller* than ``phi_dot*`` because
retracting the tail makes ``I_flight < I_stance``; the document's (107) and (109) invert the
ratio. The thrust torque follows as ``tau = I_stance phi_dot** / T_thrust =
I_flight phi_dot* / T_thrust``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from hopper_envs.analytic import GRAVITY
from hopper_envs.ops import SCALAR


def flight_time(hop_height: float, ops=SCALAR) -> float:
    """Eq. (78): flight duration of a ballistic hop of ``hop_height`` (m) above the
    take-off height, s: ``2 ydot* / g`` with ``ydot* = sqrt(2 g h)`` (a float, or a batch's
    array with ``ops=hopper_envs.ops.ARRAY``)."""
    return 2.0 * ops.sqrt(2.0 * GRAVITY * hop_height) / GRAVITY


def flip_rate(flight: float, pitch_before: float = 0.0) -> float:
    """Eq. (79): the constant flight pitch rate that completes the turn, rad/s:
    ``(2 pi - phi*) / T_flight``, ``phi*`` (rad) the pitch already turned at take-off."""
    return (2.0 * math.pi - pitch_before) / flight


def takeoff_rate(flight_rate: float, inertia_stance: float, inertia_flight: float) -> float:
    """Eq. (106), corrected: the pitch rate just before take-off, rad/s, that becomes
    ``flight_rate`` once the tail is retracted: ``(I_flight / I_stance) phi_dot*``."""
    return inertia_flight / inertia_stance * flight_rate


def thrust_torque(flight_rate: float, inertia_flight: float, thrust_time: float) -> float:
    """Eq. (108)-(109), corrected: the constant hip torque that builds the take-off angular
    momentum ``I_flight phi_dot*`` during the thrust phase ``T_thrust`` (s), N m. With no
    retraction (``I_flight = I_stance``) this is eq. (80)-(81)."""
    return inertia_flight * flight_rate / thrust_time


def max_hop_height(mass: float, stiffness: float, compression: float) -> float:
    """Eq. (75) solved for the hop: the highest apex (m above touchdown) whose landing the
    spring absorbs within ``compression`` (m): ``k dw^2 / (2 m g) - dw``."""
    return stiffness * compression ** 2 / (2.0 * mass * GRAVITY) - compression


def pitch_inertia(model: mujoco.MjModel, data: mujoco.MjData, pitch_dof: int,
                  x_dof: int, z_dof: int) -> float:
    """Pitch inertia of the whole robot about its centre of mass, with the internal joints
    held, kg m^2, in the configuration of ``data``: the Schur complement of the planar root
    block of MuJoCo's mass matrix, ``M_pp - (M_xp^2 + M_zp^2) / m``."""
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    mass = full[x_dof, x_dof]
    return float(full[pitch_dof, pitch_dof]
                 - (full[x_dof, pitch_dof] ** 2 + full[z_dof, pitch_dof] ** 2) / mass)


@dataclass(frozen=True)
class FlipSizing:
    """The chain of sec. 8-9 for one robot and one flip hop (units in the comments)."""

    hop_height: float  # m, flip hop above the take-off height
    thrust_time: float  # s, duration of the thrust phase
    inertia_stance: float  # kg m^2, tail extended
    inertia_flight: float  # kg m^2, tail retracted
    pitch_before: float = 0.0  # rad, pitch turned before take-off

    @property
    def flight_time(self) -> float:
        """s, eq. (78)."""
        return flight_time(self.hop_height)

    @property
    def flight_rate(self) -> float:
        """rad/s, eq. (79), with the tail retracted."""
        return flip_rate(self.flight_time, self.pitch_before)

    @property
    def takeoff_rate(self) -> float:
        """rad/s, eq. (106) corrected."""
        return takeoff_rate(self.flight_rate, self.inertia_stance, self.inertia_flight)

    @property
    def angular_momentum(self) -> float:
        """N m s, about the centre of mass at take-off."""
        return self.inertia_flight * self.flight_rate

    @property
    def torque(self) -> float:
        """N m, eq. (109) corrected: thrust-phase hip torque with retraction."""
        return thrust_torque(self.flight_rate, self.inertia_flight, self.thrust_time)

    @property
    def torque_without_retraction(self) -> float:
        """N m, eq. (81): the same flip with the tail kept extended."""
        return thrust_torque(self.flight_rate, self.inertia_stance, self.thrust_time)
