"""The closed-loop Poincaré return map of a gait on the analytic hybrid model.

One step of the map: the post-impact state ``x = (q+, q_dot+)`` is integrated under the
input-output linearising controller (``baselines.hzd.controller.hzd_torque``) on the pinned
model until the swing foot reaches the floor (descending, past mid-step); then the impact
map and relabelling give the next post-impact state. The designed gait is a fixed point;
the eigenvalues of the map's Jacobian (finite differences) decide its stability. One
eigenvalue is 0 by construction (a shift along the orbit maps to the same point).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from hopper_envs.baselines.hzd.controller import HZDGains, hzd_torque
from hopper_envs.baselines.hzd.gait import Gait
from hopper_envs.baselines.hzd.model import ACTUATOR_TORQUE_LIMIT, RabbitModel


def designed_state(model: RabbitModel, gait: Gait) -> np.ndarray:
    """The post-impact state of the designed orbit (from the restricted fixed point)."""
    fixed = gait.restricted_fixed_point(model)
    q, dq, _ = gait.configuration(gait.theta_minus)
    sigma_minus = np.sqrt(fixed["sigma_minus2"])
    rate = sigma_minus / float(model.mass_matrix(q)[0] @ dq)
    q_plus, qd_plus, _ = model.impact(q, dq * rate)
    return np.concatenate([q_plus, qd_plus])


def step(model: RabbitModel, gait: Gait, x: np.ndarray, gains: HZDGains = HZDGains(),
         max_time: float = 3.0, rtol: float = 1e-9):
    """One return: ``(next post-impact state, step time, solve_ivp solution)``; raises
    ``RuntimeError`` if the swing foot does not land within ``max_time``."""
    def rhs(t, state):
        q, qd = state[:5], state[5:]
        u = np.clip(hzd_torque(model, gait, q, qd, gains), -ACTUATOR_TORQUE_LIMIT,
                    ACTUATOR_TORQUE_LIMIT)
        return np.concatenate([qd, model.acceleration(q, qd, u)])

    def touchdown(t, state):
        q = state[:5]
        return model.swing_foot(q)[1] if gait.phase(q) > 0.5 else 1.0

    touchdown.terminal, touchdown.direction = True, -1
    sol = solve_ivp(rhs, (0.0, max_time), x, rtol=rtol, atol=rtol, events=touchdown,
                    dense_output=True)
    if not sol.t_events[0].size:
        raise RuntimeError("the swing foot did not land")
    end = sol.y_events[0][0]
    q_plus, qd_plus, _ = model.impact(end[:5], end[5:])
    return np.concatenate([q_plus, qd_plus]), float(sol.t_events[0][0]), sol


def fixed_point(model: RabbitModel, gait: Gait, gains: HZDGains = HZDGains(),
                iterations: int = 3, eps: float = 1e-6):
    """Newton iterations on ``P(x) - x`` from the designed state; returns ``(x*, J,
    residual)`` with ``J`` the Jacobian of ``P`` at ``x*``."""
    x = designed_state(model, gait)
    for _ in range(iterations):
        jac = jacobian(model, gait, x, gains, eps)
        residual = step(model, gait, x, gains)[0] - x
        dx = np.linalg.lstsq(jac - np.eye(len(x)), -residual, rcond=None)[0]
        x = x + dx
    jac = jacobian(model, gait, x, gains, eps)
    residual = float(np.linalg.norm(step(model, gait, x, gains)[0] - x))
    return x, jac, residual


def jacobian(model, gait, x, gains=HZDGains(), eps: float = 1e-6) -> np.ndarray:
    """Central-difference Jacobian of the return map at ``x``."""
    columns = []
    for i in range(len(x)):
        dx = np.zeros(len(x))
        dx[i] = eps
        columns.append((step(model, gait, x + dx, gains)[0]
                        - step(model, gait, x - dx, gains)[0]) / (2 * eps))
    return np.column_stack(columns)


def poincare_report(model: RabbitModel, gait: Gait, gains: HZDGains = HZDGains()) -> dict:
    """Fixed point, its distance from the designed state, and the eigenvalues."""
    designed = designed_state(model, gait)
    x, jac, residual = fixed_point(model, gait, gains)
    eig = np.linalg.eigvals(jac)
    eig = eig[np.argsort(-np.abs(eig))]
    return {"fixed_point": x.tolist(), "designed_state": designed.tolist(),
            "fixed_point_residual": residual,
            "fixed_point_distance_from_design": float(np.linalg.norm(x - designed)),
            "eigenvalues": [[float(v.real), float(v.imag)] for v in eig],
            "max_abs_eigenvalue": float(np.abs(eig).max()),
            "poincare_gains": {"kp": gains.kp, "kd": gains.kd}}
