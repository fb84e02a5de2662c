"""Spring-mass (SLIP) relations of the hopping-robot document, sections 2, 4, 6 and 7.

All functions are pure and in SI units. Where the document has a typo, the corrected form
is used and the docstring says so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hopper_envs.analytic import GRAVITY  # m/s^2
from hopper_envs.ops import SCALAR


def stance_accelerations(l: float, l_dot: float, theta: float, theta_dot: float,
                         mass: float, stiffness: float, rest_length: float,
                         g: float = GRAVITY) -> tuple[float, float]:
    """Point-mass SLIP stance dynamics, eq. (7)-(8) corrected.

    ``theta`` is the leg angle from the vertical, ``l`` the foot-to-mass distance.
    The kinetic energy is 1/2 m (l_dot^2 + l^2 theta_dot^2) (eq. (2) drops a square),
    which gives

        l_ddot     = l theta_dot^2 - g cos(theta) - (k/m) (l - l0)
        theta_ddot = (g/l) sin(theta) - 2 l_dot theta_dot / l     (eq. (8) has l for l_dot)

    Returns ``(l_ddot, theta_ddot)``.
    """
    l_ddot = l * theta_dot**2 - g * math.cos(theta) - stiffness / mass * (l - rest_length)
    theta_ddot = g / l * math.sin(theta) - 2.0 * l_dot * theta_dot / l
    return l_ddot, theta_ddot


def drop_compression(mass: float, stiffness: float, drop_height: float,
                     g: float = GRAVITY, ops=SCALAR) -> float:
    """Maximum spring compression after a drop from ``drop_height`` above touchdown, eq. (75).

    Energy balance m g (H + dw) = k dw^2 / 2 (no losses), solved for dw > 0. ``drop_height``
    may be a batch's array (``ops=ARRAY``, ``hopper_envs.ops``).
    """
    mg = mass * g
    return (mg + ops.sqrt(mg * mg + 2.0 * stiffness * mg * drop_height)) / stiffness


def apex_from_compression(mass: float, stiffness: float, compression: float,
                          g: float = GRAVITY) -> float:
    """Apex height above touchdown reached from a bottom compression ``compression``, eq. (75)."""
    return stiffness * compression**2 / (2.0 * mass * g) - compression


def pumping_gain(limit_norm: float, beta: float, omega: float, epsilon: float) -> float:
    """Gain k_t that puts the pumped oscillator's limit cycle at ``limit_norm``, eq. (66).

    ||x||* = k_t / (2 beta omega^2) - epsilon  =>  k_t = 2 beta omega^2 (||x||* + epsilon).
    """
    return 2.0 * beta * omega**2 * (limit_norm + epsilon)


def limit_cycle_norm(k_t: float, beta: float, omega: float, epsilon: float) -> float:
    """Radius ||x||* of the pumped oscillator's limit cycle, eq. (64)."""
    return k_t / (2.0 * beta * omega**2) - epsilon


@dataclass(frozen=True)
class PumpedOscillator:
    """The 1-DOF damped spring-mass system under energy pumping, sec. 4, corrected.

    State x = (x1, x2) with x2 = x1_dot / omega. With J as printed, eq. (59)/(61) has the
    wrong sign in the first row; the intended system is

        x1_dot = omega x2
        x2_dot = -omega x1 - 2 beta omega x2 + tau / omega,   tau = k_t x2 / (||x|| + eps)

    where tau is a force per unit mass (m/s^2). The control is held for ``sample_time``
    (zero-order hold), as on a real controller; 0 means continuous.
    """

    omega: float  # rad/s
    beta: float  # damping ratio, b / (2 m omega)
    k_t: float  # m/s^2
    epsilon: float  # m

    def force(self, x: np.ndarray) -> float:
        """Pumping force per unit mass tau(x), m/s^2."""
        return self.k_t * x[1] / (math.hypot(x[0], x[1]) + self.epsilon)

    def derivative(self, x: np.ndarray, tau: float) -> np.ndarray:
        w = self.omega
        return np.array([w * x[1], -w * x[0] - 2.0 * self.beta * w * x[1] + tau / w])

    def simulate(self, x0, duration: float, sample_time: float = 0.0,
                 dt: float = 1e-5) -> np.ndarray:
        """Integrate with RK4 at step ``dt``; return the states, shape (n, 2)."""
        x = np.asarray(x0, dtype=float)
        hold = max(1, int(round(sample_time / dt))) if sample_time > 0 else 1
        n = int(round(duration / dt))
        out = np.empty((n + 1, 2))
        out[0] = x
        held = self.force(x)

        def f(state):  # continuous control is evaluated at every RK4 stage
            return self.derivative(state, self.force(state) if sample_time == 0 else held)

        for i in range(n):
            if sample_time > 0 and i % hold == 0:
                held = self.force(x)
            k1 = f(x)
            k2 = f(x + 0.5 * dt * k1)
            k3 = f(x + 0.5 * dt * k2)
            k4 = f(x + dt * k3)
            x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
            out[i + 1] = x
        return out
