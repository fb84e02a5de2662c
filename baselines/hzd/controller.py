"""HZD baseline for ``BipedWalkHZD-v0``: input-output linearisation of the virtual
constraints (HZD seed, sec. 4) with PD on ``y`` and ``y_dot``.

With ``q_ddot = D^-1 (B u - H)`` (the analytic pinned model, ``baselines.hzd.model``) and
``y = H0 q - h_d(theta)``,

    y_ddot = J_y D^-1 B u - J_y D^-1 H - h_d'' theta_dot^2,   J_y = H0 - h_d' c,

so the torque ``u = (J_y D^-1 B)^-1 (v + J_y D^-1 H + h_d'' theta_dot^2)`` gives
``y_ddot = v = -k_p y - k_d y_dot``. The stance leg is the env's (switched when the swing
foot touches the floor past mid-step); the gait is the stored one for the commanded speed
(``baselines.hzd.gait.gait_for_speed``: coefficients interpolated between the designed
gaits).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from baselines.hzd.gait import C, H0, Gait, gait_for_speed
from baselines.hzd.model import B, RabbitModel
from hopper_envs.physics.rabbit import swap_legs


@dataclass(frozen=True)
class HZDGains:
    """Frozen gains: ``y_ddot = -kp y - kd y_dot`` (a critically damped pair at
    ``sqrt(kp)`` = 10 rad/s, time constant 0.1 s: the seed's epsilon = 0.1)."""

    kp: float = 100.0  # 1/s^2
    kd: float = 20.0  # 1/s


def hzd_torque(model: RabbitModel, gait: Gait, q, qd, gains: HZDGains = HZDGains()):
    """Joint torques ``(hip_s, knee_s, hip_w, knee_w)`` of the input-output linearising
    controller at the pinned state ``(q, q_dot)`` (not clipped)."""
    theta_dot = float(C @ qd)
    b, d1, d2 = gait.desired(float(C @ q))
    y, y_dot = H0 @ q - b, H0 @ qd - d1 * theta_dot
    D = model.mass_matrix(q)
    H = model.bias(q, qd)
    j_y = H0 - np.outer(d1, C)
    d_inv_b = np.linalg.solve(D, np.column_stack([B, H]))
    decoupling = j_y @ d_inv_b[:, :4]
    v = -gains.kp * y - gains.kd * y_dot
    return np.linalg.solve(decoupling, v + j_y @ d_inv_b[:, 4] + d2 * theta_dot ** 2)


class HZDController:
    """Baseline for ``BipedWalkHZD-v0``; see the module docstring.

    ``act(env)`` (the ``baselines.Controller`` protocol) reads the unwrapped env's pinned
    joint state (``env.physics.pinned_state``), stance leg (``env.stance_leg``) and
    command (``env.target_speed``) and returns the normalised (hip1, knee1, hip2, knee2)
    torques; it never writes simulation state. The constructor reads the actuators'
    torque limits from ``env.physics``.
    """

    def __init__(self, env, gains: HZDGains = HZDGains(), model: RabbitModel | None = None):
        self.gains = gains
        self.model = RabbitModel() if model is None else model
        self._limits = env.physics.actuator_limits()  # N m
        self.reset()

    def reset(self) -> None:
        self._command = None
        self.gait = None

    def gait_for(self, speed: float) -> Gait:
        if speed != self._command:
            self._command, self.gait = speed, gait_for_speed(speed)
        return self.gait

    def torques(self, env) -> np.ndarray:
        """Joint torques in actuator order (hip1, knee1, hip2, knee2), N m, clipped."""
        stance = env.stance_leg
        gait = self.gait_for(env.target_speed)
        q, qd = env.physics.pinned_state(stance)
        u = hzd_torque(self.model, gait, q, qd, self.gains)  # (stance leg, swing leg)
        ordered = u if stance == 0 else swap_legs(u)
        return np.clip(ordered, -self._limits, self._limits)

    def outputs(self, env) -> tuple[np.ndarray, np.ndarray]:
        """``(y, y_dot)`` of the current state (for checks and plots)."""
        q, qd = env.physics.pinned_state(env.stance_leg)
        return self.gait_for(env.target_speed).outputs(q, qd)

    def act(self, env) -> np.ndarray:
        """The normalised torques (``torques(env)`` over the actuator limits)."""
        return (self.torques(env) / self._limits).astype(np.float32)
