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

    It also acts on a vector env's batch view (``baselines.batch``): its episode state is
    held per row (the tail targets, the loops planned), each step's resolved rate runs on
    the batch's arrays, and a loop is planned row by row, at most twice an episode. A
    single env is a batch of one row, run by the same code, so row ``i`` of a batch gets
    sub-env ``i``'s action, bit for bit.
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
        self.started = False  # the first step has read the tail and planned the first loop
        self.loops = 0  # loops planned (0-2); a planned loop of period 0 is skipped
        self.target = np.zeros(3)  # tail targets (pitch, yaw, extension)
        self.loop_start = np.zeros(2)  # s, per planned loop
        self.loop_period = np.zeros(2)  # s
        self.loop_radius = np.zeros(2)  # rad, signed

    def batch_state(self) -> dict:
        """The episode state, as ``baselines.batch`` stacks it."""
        return {"started": self.started, "loops": self.loops, "target": self.target,
                "loop_start": self.loop_start, "loop_period": self.loop_period,
                "loop_radius": self.loop_radius}

    def set_batch_state(self, state: dict) -> None:
        self.__dict__.update(state)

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
    def _loop_path(radius, phases: np.ndarray) -> np.ndarray:
        """(pitch, yaw) on a circle of |radius| through the rest pose; the sign of radius
        picks the direction (and so the sign of the twist). ``radius`` a float, or an
        array of the phases' shape."""
        a = np.abs(radius)
        sin, cos = tail3d._sin_cos(phases)
        return np.stack([a * sin, radius * (1.0 - cos)], axis=-1)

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
        """The normalised action: ``(3,)`` on a single env, ``(n, 3)`` on a batch view."""
        single = env.ops.name == "scalar"
        rows = lambda x: np.atleast_1d(np.asarray(x))  # noqa: E731  (one row on a single env)
        time = rows(env.time).astype(float)
        tail = np.atleast_2d(env.physics.tail_state())
        started, loops = rows(self.started).copy(), rows(self.loops).copy()
        target = np.atleast_2d(self.target).copy()
        start, period, radius = (np.atleast_2d(x).copy() for x in
                                 (self.loop_start, self.loop_period, self.loop_radius))
        plan = (start, period, radius, loops)
        first = ~started
        if first.any():
            target[first] = tail[first]
            self._plan_loops(env, first, time, self.gains.loop_period, *plan)
            started[first] = True
        active = self._active(time, start, period)
        second = ~active.any(axis=1) & (loops == 1) & (time >= start[:, 0] + period[:, 0])
        if second.any():
            self._plan_loops(env, second, time, self.gains.second_loop_period, *plan)
            active = self._active(time, start, period)
        looping = active.any(axis=1)
        second_runs = active[:, 1]  # the running loop (when looping) is the second
        loop_start, loop_period, loop_radius = (np.where(second_runs, x[:, 1], x[:, 0])
                                                for x in (start, period, radius))
        fraction = (time + self.dt - loop_start) / np.where(looping, loop_period, 1.0)
        phase = 2.0 * math.pi * np.minimum(1.0, fraction)
        target[:, :2] = np.where(looping[:, None], self._loop_path(loop_radius, phase),
                                 self._resolved_rate(env, target))
        target[:, 2] = self.extension
        action = np.clip((target - self._center) / self._half, -1.0, 1.0).astype(np.float32)
        state = {"started": started, "loops": loops, "target": target, "loop_start": start,
                 "loop_period": period, "loop_radius": radius}
        if single:
            state = {k: v[0].item() if v.ndim == 1 else v[0] for k, v in state.items()}
            action = action[0]
        self.set_batch_state(state)
        return action

    def _plan_loops(self, env, rows: np.ndarray, time: np.ndarray, period: float,
                    start: np.ndarray, periods: np.ndarray, radius: np.ndarray,
                    loops: np.ndarray) -> None:
        """Plan the next loop of each row of ``rows`` (bools) from its twist error, in the
        arrays given (a loop of period 0 where the twist is too small or the flight too
        short for it)."""
        body = np.atleast_2d(env.physics.body_quat())
        goal = np.atleast_2d(env.target_quat)
        error = np.empty(4)
        for i in np.flatnonzero(rows):
            mujoco.mju_mulQuat(error, _conjugate(body[i]), goal[i])
            twist, k, t = twist_about_z(error), loops[i], float(time[i])
            start[i, k] = t
            if abs(twist) < self.gains.twist_threshold \
                    or t + period > env.flight_duration - 2.0 * self.dt:
                periods[i, k], radius[i, k] = 0.0, 0.0
            else:
                periods[i, k], radius[i, k] = period, self.radius_for_twist(twist)
            loops[i] = k + 1

    @staticmethod
    def _active(time: np.ndarray, start: np.ndarray, period: np.ndarray) -> np.ndarray:
        """``(n, 2)`` bools: each planned loop that runs at ``time`` (one at most a row)."""
        t = time[:, None]
        return (period > 0.0) & (start <= t) & (t < start + period)

    def _resolved_rate(self, env, target: np.ndarray) -> np.ndarray:
        """``(n, 2)`` tail (pitch, yaw) targets one step on along the damped least-squares
        rate towards the target attitude, from the held ``target``."""
        g = self.gains
        rate = g.k_p * np.atleast_2d(env.attitude_error_vector)
        x, y, z = rate[:, 0], rate[:, 1], rate[:, 2]
        norm = np.sqrt(x * x + y * y + z * z)
        rate = np.where((norm > g.max_body_rate)[:, None],
                        rate * (g.max_body_rate / np.where(norm > 0.0, norm, 1.0))[:, None],
                        rate)
        tail = np.atleast_2d(env.physics.tail_state())
        jac = tail3d.body_rate_jacobian(self.params, tail[:, 0], tail[:, 1], tail[:, 2])
        # J J^T + lambda^2 1, entry by entry
        gram = jac[:, :, None, 0] * jac[:, None, :, 0] + jac[:, :, None, 1] * jac[:, None, :, 1]
        gram = gram + _DAMPING_EYE * g.damping**2
        solved = np.linalg.solve(gram, rate[:, :, None])[:, :, 0]
        tail_rate = (jac[:, 0, :] * solved[:, 0, None] + jac[:, 1, :] * solved[:, 1, None]
                     + jac[:, 2, :] * solved[:, 2, None])
        low = self.range[:2, 0] + g.hold_margin
        high = self.range[:2, 1] - g.hold_margin
        return np.clip(target[:, :2] + tail_rate * self.dt, low, high)


_DAMPING_EYE = np.eye(3)


def _conjugate(quat: np.ndarray) -> np.ndarray:
    return np.array([quat[0], -quat[1], -quat[2], -quat[3]])

