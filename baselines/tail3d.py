"""Attitude control in flight through the zero-momentum Jacobian, for ``TailReorient3D-v0``.

Derivation (hopping-robot document, sec. 11, eq. (163)-(170); ``hopper_envs.analytic.tail3d``):

* With zero angular momentum the body turns at ``omega_b = J_omega theta_dot_tail``,
  ``J_omega = -I_c^-1 F`` (3 x 2, body frame). Resolved-rate control asks for the body rate
  ``omega* = k_p e`` along the attitude error's rotation vector ``e`` (body frame, from
  quaternions: no Euler angles, so none of Q's singularities; J_bt = Q^-1 J_omega of eq.
  (170) is the same map in Euler-angle rates) and moves the tail at the damped
  least-squares solution ``theta_dot = J^T (J J^T + lambda^2 1)^-1 omega*``. The servo
  targets integrate that rate.
* J_omega has rank 2 and, with the tail at rest, no component along z_b (the tail's own
  axis): the tail drives x_b and y_b directly but cannot turn the body about z_b. A closed
  loop of the tail in (pitch, yaw) does (geometric phase): a circle of radius a through the
  rest pose turns the body about z_b by an angle that grows with a. Swing-twist
  decomposition of the error, ``q_err = q_twist(z_b) q_swing``, gives the twist to make
  first; the controller draws one loop whose radius it reads from a table of the twist per
  loop (the analytic model integrated once, at construction), then a second, smaller loop
  for the twist left over, then resolves the rest (the swing) by resolved rate.
* The tail extension is held fully out: it adds no momentum (its axis passes through the
  body's COM for d5 = 0) and raises the tail's share of the inertia, so a tail sweep turns
  the body further.

Assumptions: zero angular momentum (the env's flight), a point-like tail mass, servos that
track their targets (the loop's period is chosen for their bandwidth).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from hopper_envs.analytic import tail3d


@dataclass(frozen=True)
class Tail3DGains:
    """Frozen controller gains (units in the comments)."""

    k_p: float = 20.0  # 1/s, body rate per rad of attitude error (resolved rate)
    max_body_rate: float = 12.0  # rad/s, bound on the commanded body rate
    damping: float = 0.05  # 1 (rad/s per rad/s), lambda of the damped least squares
    loop_period: float = 0.16  # s, duration of one twist loop
    second_loop_period: float = 0.10  # s, duration of the correction loop
    twist_threshold: float = math.radians(2.0)  # rad, smallest twist worth a loop
    max_loop_radius: float = 0.9  # rad, largest loop radius in (pitch, yaw)
    hold_margin: float = 0.1  # rad, tail targets stay this far inside the joint range


def twist_about_z(error_quat: np.ndarray) -> float:
    """Twist angle about z_b (rad, in (-pi, pi]) of the swing-twist decomposition
    ``q = q_twist q_swing`` (the twist is the same for either order)."""
    w, z = error_quat[0], error_quat[3]
    angle = 2.0 * math.atan2(z, w)
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


class Tail3DController:
    """Baseline for ``TailReorient3D-v0``; see the module docstring.

    ``act(env)`` (the ``baselines.Controller`` protocol) reads the unwrapped env's physics
    accessors (``env.physics``), target attitude (``env.target_quat``,
    ``env.attitude_error_vector``), clock (``env.time``, ``env.dt``,
    ``env.flight_duration``) and returns a normalised action; it never writes simulation
    state.
    """

    def __init__(self, env, gains: Tail3DGains = Tail3DGains()):
        self.gains = gains
        self.dt = env.dt
        self.params = env.physics.parameters
        self.range = env.physics.tail_range.copy()  # rows pitch, yaw, extension
        self._center = self.range.mean(axis=1)
        self._half = 0.5 * (self.range[:, 1] - self.range[:, 0])
        self.extension = float(self.range[2, 1])  # m, held fully out
        self._radii, self._twists = self._loop_table()
        self.reset()

    def reset(self) -> None:
        """Forget the episode's plan (call at every env reset)."""
        self._target = None
        self._loops = []  # (start time, period, signed radius)

    # -- geometric phase ---------------------------------------------------------------
    def loop_twist(self, radius: float, samples: int = 120) -> float:
        """Twist about z_b (rad) from one tail loop of ``radius`` (rad) through the rest
        pose, at full extension, by integrating omega = J_omega theta_dot (zero momentum)."""
        quat = np.array([1.0, 0.0, 0.0, 0.0])
        phases = np.linspace(0.0, 2.0 * math.pi, samples + 1)
        path = self._loop_path(radius, phases)
        for a, b in zip(path[:-1], path[1:]):
            mid = 0.5 * (a + b)
            omega = tail3d.body_rate_jacobian(self.params, mid[0], mid[1], self.extension) \
                @ (b - a)
            mujoco.mju_quatIntegrate(quat, omega, 1.0)
        return twist_about_z(quat)

    @staticmethod
    def _loop_path(radius: float, phases: np.ndarray) -> np.ndarray:
        """(pitch, yaw) on a circle of |radius| through the rest pose; the sign of radius
        picks the direction (and so the sign of the twist)."""
        a = abs(radius)
        return np.column_stack([a * np.sin(phases), radius * (1.0 - np.cos(phases))])

    def _loop_table(self) -> tuple[np.ndarray, np.ndarray]:
        radii = np.linspace(0.0, self.gains.max_loop_radius, 19)
        twists = np.array([self.loop_twist(r) for r in radii])
        # keep the monotone part, so that the table inverts
        keep = np.concatenate([[True], np.diff(twists) > 0])
        stop = int(np.argmin(keep)) if not keep.all() else len(keep)
        return radii[:stop], twists[:stop]

    def radius_for_twist(self, twist: float) -> float:
        """Signed loop radius (rad) whose loop turns the body by ``twist`` about z_b."""
        magnitude = float(np.interp(abs(twist), np.abs(self._twists), self._radii))
        return math.copysign(magnitude, twist * self._twists[-1])

    # -- control -----------------------------------------------------------------------
    def act(self, env) -> np.ndarray:
        p, g = env.physics, self.gains
        time = env.time
        tail = p.tail_state()
        if self._target is None:
            self._target = tail.copy()
            self._plan_loop(env, time, g.loop_period)
        loop = self._active_loop(time)
        if loop is None and len(self._loops) == 1 and time >= self._loop_end(0):
            self._plan_loop(env, time, g.second_loop_period)
            loop = self._active_loop(time)
        if loop is not None:
            start, period, radius = loop
            phase = 2.0 * math.pi * min(1.0, (time + self.dt - start) / period)
            self._target[:2] = self._loop_path(radius, np.array([phase]))[0]
        else:
            self._target[:2] = self._resolved_rate(env, tail)
        self._target[2] = self.extension
        action = (self._target - self._center) / self._half
        return np.clip(action, -1.0, 1.0).astype(np.float32)

    def _plan_loop(self, env, time: float, period: float) -> None:
        error = np.empty(4)
        mujoco.mju_mulQuat(error, _conjugate(env.physics.body_quat()), env.target_quat)
        twist = twist_about_z(error)
        if abs(twist) < self.gains.twist_threshold \
                or time + period > env.flight_duration - 2.0 * self.dt:
            self._loops.append((time, 0.0, 0.0))
            return
        self._loops.append((time, period, self.radius_for_twist(twist)))

    def _loop_end(self, index: int) -> float:
        start, period, _ = self._loops[index]
        return start + period

    def _active_loop(self, time: float):
        for start, period, radius in self._loops:
            if period > 0.0 and start <= time < start + period:
                return start, period, radius
        return None

    def _resolved_rate(self, env, tail: np.ndarray) -> np.ndarray:
        g = self.gains
        error = env.attitude_error_vector
        rate = g.k_p * error
        norm = float(np.linalg.norm(rate))
        if norm > g.max_body_rate:
            rate *= g.max_body_rate / norm
        jac = tail3d.body_rate_jacobian(self.params, tail[0], tail[1], tail[2])
        tail_rate = jac.T @ np.linalg.solve(jac @ jac.T + g.damping**2 * np.eye(3), rate)
        low = self.range[:2, 0] + g.hold_margin
        high = self.range[:2, 1] - g.hold_margin
        return np.clip(self._target[:2] + tail_rate * self.dt, low, high)


def _conjugate(quat: np.ndarray) -> np.ndarray:
    return np.array([quat[0], -quat[1], -quat[2], -quat[3]])

