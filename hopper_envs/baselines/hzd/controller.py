"""HZD baseline for ``BipedWalkHZD-v0``: input-output linearisation of the virtual
constraints (the HZD source document, section 4) with PD on ``y`` and ``y_dot``.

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

import math
from dataclasses import dataclass

import numpy as np

from hopper_envs.baselines.hzd import _generated as gen
from hopper_envs.baselines.hzd.gait import C, H0, Gait, bezier, gait_for_speed
from hopper_envs.baselines.hzd.model import B, RabbitModel
from hopper_envs.baselines.hzd.rows import over_rows
from hopper_envs.ops import ARRAY
from hopper_envs.physics.rabbit import swap_legs


@dataclass(frozen=True)
class HZDGains:
    """Frozen gains: ``y_ddot = -kp y - kd y_dot`` (a critically damped pair at
    ``sqrt(kp)`` = 10 rad/s, time constant 0.1 s: the source document's epsilon = 0.1)."""

    kp: float = 100.0  # 1/s^2
    kd: float = 20.0  # 1/s


def hzd_torque(model: RabbitModel, gait: Gait, q, qd, gains: HZDGains = HZDGains()):
    """Joint torques ``(hip_s, knee_s, hip_w, knee_w)`` of the input-output linearising
    controller at the pinned state ``(q, q_dot)`` (not clipped)."""
    theta_dot = float(C @ qd)
    b, d1, d2 = gait.desired(float(C @ q))
    return linearising_torque(model.mass_matrix(q), model.bias(q, qd), q, qd, theta_dot,
                              b, d1, d2 * theta_dot ** 2, gains)


def linearising_torque(D, H, q, qd, theta_dot, b, d1, d2_rate2, gains: HZDGains):
    """The torque ``u = (J_y D^-1 B)^-1 (v + J_y D^-1 H + h_d'' theta_dot^2)`` from the
    model's ``D`` (5 x 5) and ``H`` (5), the state, ``theta_dot``, the gait's ``h_d``,
    ``h_d'`` and ``h_d'' theta_dot^2``: one state's, or a batch's with a leading
    dimension (``(n, 5, 5)``, ``(n, 5)``, ``(n,)`` ...). Each row goes through the same
    BLAS and LAPACK calls as one state (a matrix-vector product stays one, a 5 x 5 solve
    stays one), so a batch's rows are the single state's torques to the last bit."""
    batch = D.shape[:-2]
    y = _mv(H0, q) - b
    y_dot = _mv(H0, qd) - d1 * np.asarray(theta_dot)[..., None]
    j_y = H0 - d1[..., :, None] * C
    d_inv_b = np.linalg.solve(D, np.concatenate(
        [np.broadcast_to(B, batch + B.shape), H[..., None]], axis=-1))
    decoupling = j_y @ d_inv_b[..., :4]
    v = -gains.kp * y - gains.kd * y_dot
    rhs = v + _mv(j_y, d_inv_b[..., 4]) + d2_rate2
    return np.linalg.solve(decoupling, rhs[..., None])[..., 0]


def _mv(matrix, vector):
    """``matrix @ vector`` for one vector or a batch's ``(n, k)`` rows (each a BLAS
    matrix-vector product, as for one)."""
    return (matrix @ vector[..., None])[..., 0]


def _dot(vector, rows):
    """``vector @ row`` for each of a batch's ``(n, k)`` rows (each a BLAS dot product, as
    ``C @ q`` is for one)."""
    return (rows[:, None, :] @ vector[:, None])[:, 0, 0]


class HZDController:
    """Baseline for ``BipedWalkHZD-v0``; see the module docstring.

    ``act(env)`` (the ``baselines.Controller`` protocol) reads the unwrapped env's pinned
    joint state (``env.physics.pinned_state``), stance leg (``env.stance_leg``) and
    command (``env.target_speed``) and returns the normalised (hip1, knee1, hip2, knee2)
    torques; it never writes simulation state. The constructor reads the actuators'
    torque limits from ``env.physics``. On a vector env's batch view (``env.ops`` is
    ``ARRAY``) it acts on every row at once (``baselines.batch.BatchController``), with
    the same numbers: the generated model over the rows (``baselines.hzd.rows``), the
    Bezier gait of each row's command, batched solves.
    """

    #: reads no constant of the env's model that domain randomisation changes (its own
    #: nominal model, the actuator limits): ``train.policies.BaselinePolicy``
    model_constants = False

    def __init__(self, env, gains: HZDGains = HZDGains(), model: RabbitModel | None = None):
        self.gains = gains
        self.model = RabbitModel() if model is None else model
        self._limits = env.physics.actuator_limits()  # N m
        self._mass_matrix_rows = over_rows(gen.pinned_mass_matrix)
        self._bias_rows = over_rows(gen.pinned_bias)
        self._rows: dict | None = None  # a batch's gaits (set_batch_state)
        self.reset()

    def reset(self) -> None:
        self._command = None
        self.gait = None

    def batch_state(self) -> dict:
        """The episode state as numbers (``baselines.batch``): the command the gait is for
        (nan: none yet) and that gait's coefficients and phase range; a batch's rows once
        ``set_batch_state`` gave them."""
        if self._rows is not None:
            return self._rows
        alpha = gait_for_speed(0.0).alpha
        return {"command": math.nan, "alpha": np.zeros_like(alpha), "theta_plus": 0.0,
                "delta": 1.0, "delta2": 1.0}

    def set_batch_state(self, state: dict) -> None:
        self._rows = state

    def gait_for(self, speed: float) -> Gait:
        if speed != self._command:
            self._command, self.gait = speed, gait_for_speed(speed)
        return self.gait

    def torques(self, env) -> np.ndarray:
        """Joint torques in actuator order (hip1, knee1, hip2, knee2), N m, clipped."""
        if env.ops is ARRAY:
            return self._torques_rows(env)
        stance = env.stance_leg
        gait = self.gait_for(env.target_speed)
        q, qd = env.physics.pinned_state(stance)
        u = hzd_torque(self.model, gait, q, qd, self.gains)  # (stance leg, swing leg)
        ordered = u if stance == 0 else swap_legs(u)
        return np.clip(ordered, -self._limits, self._limits)

    def _torques_rows(self, view) -> np.ndarray:
        """``torques`` for every row of a batch view, ``(n, 4)``."""
        stance, rows = view.stance_leg, self._gaits_for(view.target_speed)
        q, qd = view.physics.pinned_state(stance)
        theta_dot = _dot(C, qd)
        s = (_dot(C, q) - rows["theta_plus"]) / rows["delta"]
        b, d1, d2 = bezier(rows["alpha"], s, ARRAY)
        d1, d2 = d1 / rows["delta"][:, None], d2 / rows["delta2"][:, None]
        p = self.model.p
        u = linearising_torque(self._mass_matrix_rows(q, p), self._bias_rows(q, qd, p)[..., 0],
                               q, qd, theta_dot, b, d1,
                               d2 * ARRAY.pow(theta_dot, 2)[:, None], self.gains)
        ordered = np.where((stance == 0)[:, None], u, swap_legs(u))
        return np.clip(ordered, -self._limits, self._limits)

    def _gaits_for(self, speeds: np.ndarray) -> dict:
        """The rows' gaits (``gait_for`` of each row's command, for the rows whose command
        changed: a reset one)."""
        rows = self._rows
        for i in np.flatnonzero(speeds != rows["command"]):
            speed = float(speeds[i])
            gait = gait_for_speed(speed)
            rows["command"][i], rows["alpha"][i] = speed, gait.alpha
            rows["theta_plus"][i], rows["delta"][i] = gait.theta_plus, gait.delta_theta
            rows["delta2"][i] = gait.delta_theta ** 2
        return rows

    def outputs(self, env) -> tuple[np.ndarray, np.ndarray]:
        """``(y, y_dot)`` of the current state (for checks and plots)."""
        q, qd = env.physics.pinned_state(env.stance_leg)
        return self.gait_for(env.target_speed).outputs(q, qd)

    def act(self, env) -> np.ndarray:
        """The normalised torques (``torques(env)`` over the actuator limits)."""
        return (self.torques(env) / self._limits).astype(np.float32)
