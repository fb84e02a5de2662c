"""Zero-angular-momentum kinematics of the 3D tail robot, the document's eq. (153)-(170).

The robot (``assets/tail3d``) is a rigid body b with a tail: a point-like mass m2 (a small
sphere of inertia ``tail_inertia``) at ``r_b = d5 z_b + L u(theta4, theta6)`` from the body's
centre of mass, ``L = l2 + d7``, with the tail direction of eq. (157)

    u = (-sin th4 cos th6,  sin th6,  cos th4 cos th6)       (th4 pitch, th6 yaw).

In flight the angular momentum about the system's centre of mass is conserved. For two bodies
it is, in the body frame (derived here; eq. (154) with the tail's own spin added),

    H_b = I_c omega_b + F theta_dot_tail,
    I_c = I_b + I_t 1 + m_r (|r|^2 1 - r r^T)            (eq. (169): -m_r [r]x[r]x)
    F   = m_r [r x dr/dth4, r x dr/dth6] + I_t [dw/dth4_dot, dw/dth6_dot]      (eq. (162))

with the reduced mass ``m_r = m1 m2 / (m1 + m2)`` (eq. (155)) and ``w`` the tail's angular
velocity relative to the body, ``w = -th4_dot y_b - th6_dot (cos th4, 0, sin th4)``. The
extension rate d7_dot moves the mass along ``u`` and adds no momentum (r x u = d5 z_b x u,
zero for d5 = 0, kept exactly otherwise). From zero momentum (eq. (163)-(164))

    omega_b = -I_c^-1 F theta_dot_tail = J_omega theta_dot_tail.

For I_t = 0 the matrix F equals the document's eq. (162) term by term (tested). Eq. (165)-(170)
then map omega_b to Euler-angle rates through Q (``euler_rate_matrix``, ZYX yaw-pitch-roll);
Q is singular at pitch = +-pi/2, so the controller works with omega_b and rotation vectors
and uses J_bt = Q^-1 J_omega only where Euler rates are asked for.

The tail cannot drive the body axis along the tail itself (z_b at rest): at th4 = th6 = 0 the
columns of F are along -y_b and -x_b. A closed loop in (th4, th6) turns the body about z_b
(geometric phase), which the baseline uses.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Tail3DParameters:
    """Masses (kg), inertias (kg m^2) and lengths (m) of the 3D tail robot."""

    body_mass: float  # m1
    body_inertia: tuple[float, float, float]  # diagonal of I_b about the body COM, body frame
    tail_mass: float  # m2
    tail_inertia: float  # I_t, isotropic inertia of the tail mass about its own centre
    tail_length: float  # l2, pivot to tail mass at d7 = 0
    tail_offset: float  # d5, body COM to tail pivot along z_b

    @property
    def reduced_mass(self) -> float:
        """m_r = m1 m2 / (m1 + m2), eq. (155)."""
        return self.body_mass * self.tail_mass / (self.body_mass + self.tail_mass)

    @classmethod
    def from_model(cls, model) -> "Tail3DParameters":
        """Read the parameters from a compiled ``assets/tail3d`` MuJoCo model."""
        body, tail = model.body("body"), model.body("tail")
        if np.any(np.abs(body.iquat - [1, 0, 0, 0]) > 1e-12) or np.any(np.abs(body.ipos) > 1e-12):
            raise ValueError("tail3d model: body inertia must be at the body frame, axis-aligned")
        inertia = tail.inertia
        if np.ptp(inertia) > 1e-12 or np.abs(tail.ipos[:2]).max() > 1e-12:
            raise ValueError("tail3d model: the tail mass must be an isotropic body on the tail axis")
        return cls(body_mass=float(body.mass[0]),
                   body_inertia=tuple(float(v) for v in body.inertia),
                   tail_mass=float(tail.mass[0]), tail_inertia=float(inertia[0]),
                   tail_length=float(tail.ipos[2]), tail_offset=float(tail.pos[2]))


def _sin_cos(angle) -> tuple[np.ndarray, np.ndarray]:
    """(sin, cos) of a float or an array of angles, entry by entry through ``math``: a
    batch's row gets the numbers of its own float, bit for bit (numpy's vectorised
    kernels may round differently)."""
    a = np.asarray(angle, dtype=float)
    flat = a.ravel().tolist()
    sin = np.fromiter(map(math.sin, flat), dtype=float, count=a.size).reshape(a.shape)
    cos = np.fromiter(map(math.cos, flat), dtype=float, count=a.size).reshape(a.shape)
    return sin, cos


# The functions below take floats, or (n,) arrays for n tail states at once (a batch):
# a vector becomes (n, 3) and a matrix (n, 3, k), each row equal, bit for bit, to what its
# floats give (entry-by-entry products and sums, one LAPACK solve per row).

def _geometry(p: Tail3DParameters, pitch, yaw, extension):
    """The tail's sines and cosines (s4, c4, s6, c6), its length L = l2 + d7, and r_b =
    d5 z_b + L u (eq. (157)) as a ``(..., 3)`` array."""
    s4, c4 = _sin_cos(pitch)
    s6, c6 = _sin_cos(yaw)
    length = p.tail_length + np.asarray(extension, dtype=float)
    r = np.empty(length.shape + (3,))
    r[..., 0] = length * (-s4 * c6)
    r[..., 1] = length * s6
    r[..., 2] = length * (c4 * c6) + p.tail_offset
    return (s4, c4, s6, c6), length, r


#: the components of a x b: a[_NEXT] * b[_LAST] - a[_LAST] * b[_NEXT]
_NEXT, _LAST = [1, 2, 0], [2, 0, 1]


def tail_direction(pitch: float, yaw: float) -> np.ndarray:
    """Unit tail direction u in the body frame, eq. (157)."""
    s4, c4 = _sin_cos(pitch)
    s6, c6 = _sin_cos(yaw)
    return np.stack([-s4 * c6, s6, c4 * c6], axis=-1)


def tail_vector(p: Tail3DParameters, pitch: float, yaw: float, extension: float) -> np.ndarray:
    """r_b, body COM to tail mass in the body frame, m (eq. (157))."""
    return _geometry(p, pitch, yaw, extension)[2]


def _locked_inertia(p: Tail3DParameters, r: np.ndarray) -> np.ndarray:
    """I_c = I_b + I_t 1 + m_r (|r|^2 1 - r r^T) of r_b (``(..., 3)``)."""
    x, y, z = r[..., 0], r[..., 1], r[..., 2]
    squared = x * x + y * y + z * z
    return (np.diag(p.body_inertia) + p.tail_inertia * _EYE) + p.reduced_mass * (
        squared[..., None, None] * _EYE - r[..., :, None] * r[..., None, :])


def _coupling_matrix(p: Tail3DParameters, geometry) -> np.ndarray:
    """F = m_r [r x dr/dth4, r x dr/dth6] + I_t [dw/dth4_dot, dw/dth6_dot] of ``_geometry``."""
    (s4, c4, s6, c6), length, r = geometry
    # columns dr/dth4 = L (-c4 c6, 0, -s4 c6), dr/dth6 = L (s4 s6, c6, -c4 s6)
    dr = np.zeros(length.shape + (3, 2))
    dr[..., 0, 0], dr[..., 0, 1] = length * (-c4 * c6), length * (s4 * s6)
    dr[..., 1, 1] = length * c6
    dr[..., 2, 0], dr[..., 2, 1] = length * (-s4 * c6), length * (-c4 * s6)
    orbit = r[..., _NEXT, None] * dr[..., _LAST, :] - r[..., _LAST, None] * dr[..., _NEXT, :]
    # tail spin per (pitch, yaw) rate: rows [0, -c4], [-1, 0], [0, -s4]
    spin = np.zeros(length.shape + (3, 2))
    spin[..., 0, 1], spin[..., 1, 0], spin[..., 2, 1] = -c4, -1.0, -s4
    return p.reduced_mass * orbit + p.tail_inertia * spin


_EYE = np.eye(3)


def locked_inertia(p: Tail3DParameters, pitch: float, yaw: float,
                   extension: float) -> np.ndarray:
    """I_c: the whole robot's inertia about its COM with the tail joints locked, body frame."""
    return _locked_inertia(p, _geometry(p, pitch, yaw, extension)[2])


def coupling_matrix(p: Tail3DParameters, pitch: float, yaw: float,
                    extension: float) -> np.ndarray:
    """F (3 x 2): momentum per unit (pitch, yaw) rate, body frame, kg m^2 (eq. (162))."""
    return _coupling_matrix(p, _geometry(p, pitch, yaw, extension))


def extension_coupling(p: Tail3DParameters, pitch: float, yaw: float) -> np.ndarray:
    """Momentum per unit extension rate (3,), kg m: m_r r x u (zero for d5 = 0)."""
    u = tail_direction(pitch, yaw)
    return p.reduced_mass * np.cross([0.0, 0.0, p.tail_offset], u)


def body_rate_jacobian(p: Tail3DParameters, pitch: float, yaw: float,
                       extension: float) -> np.ndarray:
    """J_omega = -I_c^-1 F (3 x 2): body angular velocity (body frame) per tail rate at zero
    angular momentum, eq. (164)."""
    geometry = _geometry(p, pitch, yaw, extension)
    return -np.linalg.solve(_locked_inertia(p, geometry[2]), _coupling_matrix(p, geometry))


def body_angular_velocity(p: Tail3DParameters, tail: np.ndarray, tail_rate: np.ndarray,
                          momentum: np.ndarray | None = None) -> np.ndarray:
    """omega_b (rad/s, body frame) for tail state ``(pitch, yaw, extension)`` and rates, given
    the angular momentum about the COM in the body frame (default zero)."""
    pitch, yaw, extension = tail
    h = np.zeros(3) if momentum is None else np.asarray(momentum, dtype=float)
    h = h - coupling_matrix(p, pitch, yaw, extension) @ tail_rate[:2] \
        - extension_coupling(p, pitch, yaw) * tail_rate[2]
    return np.linalg.solve(locked_inertia(p, pitch, yaw, extension), h)


def angular_momentum(p: Tail3DParameters, tail: np.ndarray, tail_rate: np.ndarray,
                     omega: np.ndarray) -> np.ndarray:
    """H_b = I_c omega + F theta_dot + m_r (r x u) d7_dot: momentum about the COM, body frame."""
    pitch, yaw, extension = tail
    return (locked_inertia(p, pitch, yaw, extension) @ omega
            + coupling_matrix(p, pitch, yaw, extension) @ tail_rate[:2]
            + extension_coupling(p, pitch, yaw) * tail_rate[2])


def euler_rate_matrix(roll: float, pitch: float) -> np.ndarray:
    """Q: body angular velocity = Q (yaw_dot, pitch_dot, roll_dot) for ZYX (yaw-pitch-roll)
    Euler angles, R = Rz(yaw) Ry(pitch) Rx(roll). Singular at pitch = +-pi/2 (eq. (171))."""
    sr, cr, sp, cp = np.sin(roll), np.cos(roll), np.sin(pitch), np.cos(pitch)
    return np.array([[-sp, 0.0, 1.0],
                     [cp * sr, cr, 0.0],
                     [cp * cr, -sr, 0.0]])


def euler_rate_jacobian(p: Tail3DParameters, tail: np.ndarray, roll: float,
                        pitch: float) -> np.ndarray:
    """J_bt = -Q^-1 I_c^-1 F (3 x 2): ZYX Euler-angle rates per tail rate, eq. (170)."""
    return np.linalg.solve(euler_rate_matrix(roll, pitch),
                           body_rate_jacobian(p, *tail))


def seed_coupling_matrix(p: Tail3DParameters, pitch: float, yaw: float,
                         extension: float) -> np.ndarray:
    """The document's eq. (162) as printed (point tail, I_t = 0), for the test that pins it."""
    length = p.tail_length + extension
    k = p.tail_offset / length
    s4, c4, s6, c6 = np.sin(pitch), np.cos(pitch), np.sin(yaw), np.cos(yaw)
    return p.reduced_mass * length**2 * np.array([
        [-s4 * s6 * c6, -c4 - k * c6],
        [-c6**2 - k * c4 * c6, k * s4 * s6],
        [c4 * s6 * c6, -s4]])


def motor_from_tail(pitch: float, yaw: float, w_over_r: float) -> tuple[float, float]:
    """Motor angles (phi1, phi2) of the tail mechanism for tail (pitch, yaw), rad.

    Integrates eq. (172)-(174): phi1 = pitch + f(yaw), phi2 = -pitch + f(yaw) with
    f(yaw) = asin((w / 2r) tan yaw) / 2, whose derivative is the J_mt entry
    w sec^2(yaw) / (4 r sqrt(1 - (w tan(yaw) / 2r)^2)).
    """
    f = 0.5 * np.arcsin(0.5 * w_over_r * np.tan(yaw))
    return pitch + f, -pitch + f


def tail_from_motor(phi1: float, phi2: float, w_over_r: float) -> tuple[float, float]:
    """Inverse of :func:`motor_from_tail`: tail (pitch, yaw) from motor angles, rad."""
    return 0.5 * (phi1 - phi2), float(np.arctan(2.0 / w_over_r * np.sin(phi1 + phi2)))


def motor_jacobian(yaw: float, w_over_r: float) -> np.ndarray:
    """J_mt (2 x 2) of eq. (174): motor rates per (pitch, yaw) rate."""
    c = 0.5 * w_over_r
    g = 0.5 * c / np.cos(yaw)**2 / np.sqrt(1.0 - (c * np.tan(yaw))**2)
    return np.array([[1.0, g], [-1.0, g]])
