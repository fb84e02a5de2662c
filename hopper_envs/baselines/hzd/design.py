"""Gait optimisation: a periodic HZD walking gait at a commanded speed (scipy SLSQP).

    python -m baselines.hzd.design --speed 0.8            # writes gaits/walk_0.80.json

Decision variables (Westervelt, Grizzle, Koditschek's parametrisation): the pre-impact
configuration ``q-``, the pre-impact rates per unit ``theta_dot`` in the outputs
(``H0 q_dot- / theta_dot-``), and the free middle Bezier coefficients. The end
coefficients follow from periodicity: ``alpha_0 = H0 R q-``, ``alpha_M = H0 q-``, and
``alpha_1``, ``alpha_(M-1)`` put the post- and pre-impact rates on the zero-dynamics
surface, so the surface is invariant through the impact and the hybrid zero dynamics
exist. The speed follows from the restricted Poincaré map's fixed point (``gait.py``).

Constraints: swing foot on the floor at ``q-``; the commanded average speed; a fixed point
with ``theta_dot > 0`` through the step and ``delta^2 < 1``; torques within
``TORQUE_LIMIT``; stance-foot force inside a friction cone of ``mu``, and pushing; the
swing foot above the floor mid-step; knees not hyper-extended; the new stance foot's
impulse upwards and the old stance foot lifting off after the impact. Cost: the integral
of the squared torques over the step, per metre.
"""

from __future__ import annotations

import argparse
import math
import shlex
import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import minimize

from hopper_envs.baselines.hzd import _generated as gen
from hopper_envs.baselines.hzd.gait import C, GAITS, H0, PHI, Gait
from hopper_envs.baselines.hzd.model import RELABEL, RabbitModel

ORDER = 5  # Bezier order M
GRID = 31
TORQUE_LIMIT = 120.0  # N m, below the 150 N m actuators: margin for the feedback
MU = 0.6  # friction coefficient of the design (the model's 0.9: margin)
CLEARANCE = 0.04  # m, swing-foot height required mid-step (0.25 <= s <= 0.75)


def gait_from_vector(model: RabbitModel, x: np.ndarray) -> Gait:
    """Build the gait that the decision vector ``x`` describes."""
    q_minus, w = x[:5], x[5:9]
    middle = x[9:].reshape(4, ORDER - 3)
    v_minus = PHI @ np.append(w, 1.0)
    q_plus, qd_plus, _ = model.impact(q_minus, v_minus)
    theta_plus, theta_minus = float(C @ q_plus), float(C @ q_minus)
    dtheta = theta_minus - theta_plus
    a0, a_end = H0 @ q_plus, H0 @ q_minus
    rate_plus = float(C @ qd_plus)
    a1 = a0 + dtheta / ORDER * (H0 @ qd_plus) / rate_plus
    a_before_end = a_end - dtheta / ORDER * w
    alpha = np.column_stack([a0, a1, middle, a_before_end, a_end])
    return Gait(alpha, theta_plus, theta_minus)


def evaluate(model: RabbitModel, x: np.ndarray) -> dict:
    """The cost, speed and constraint values of the gait ``x``."""
    gait = gait_from_vector(model, x)
    q_minus = x[:5]
    v_minus = PHI @ np.append(x[5:9], 1.0)
    _, qd_plus, impulse = model.impact(q_minus, v_minus)
    fixed = gait.restricted_fixed_point(model, GRID)
    thetas, rates = fixed["thetas"], fixed["theta_dot"]
    sol = gait.orbit_torques(model, thetas, rates)
    torques, theta_ddot = sol[:, :4], sol[:, 4]
    step_length = float(model.swing_foot(q_minus)[0])
    step_time = fixed["step_time"]
    speed = step_length / step_time if fixed["exists"] else 0.0
    dts = np.diff(thetas) / (0.5 * (rates[1:] + rates[:-1]))
    u2 = np.sum(torques ** 2, axis=1)
    cost = float(np.sum(0.5 * (u2[1:] + u2[:-1]) * dts)) / max(step_length, 1e-3)
    foot_z, fx, fz, knees = [], [], [], []
    total_mass, g = model.parameters.total_mass, model.parameters.g  # kg, m/s^2
    for theta, rate, acc in zip(thetas, rates, theta_ddot):
        q, dq, ddq = gait.configuration(theta)
        qd, qdd = dq * rate, ddq * rate ** 2 + dq * acc
        foot_z.append(model.swing_foot(q)[1])
        hip_acc = gen.pinned_hip_jacobian(q, model.p) @ qdd \
            + gen.pinned_hip_jacobian_dot(q, qd, model.p)[:, 0]
        qe, qed = model.extended(q, qd)
        force = (model.extended_mass_matrix(qe)[:2] @ np.concatenate([hip_acc, qdd])
                 + model.extended_bias(qe, qed)[:2])
        fx.append(force[0])
        fz.append(force[1])
        knees.extend([q[2], q[4]])
    s = (thetas - gait.theta_plus) / gait.delta_theta
    mid = (s >= 0.25) & (s <= 0.75)
    fx, fz, foot_z = np.array(fx), np.array(fz), np.array(foot_z)
    lift = model.swing_foot_velocity(RELABEL @ q_minus, qd_plus)[1]
    ineq = np.concatenate([
        [fixed["sigma2_min"] / 10.0 - 0.05, 0.95 - fixed["delta2"], gait.delta_theta - 0.1,
         step_length - 0.15, impulse[1], lift * 10, float(C @ qd_plus)],
        (TORQUE_LIMIT - np.abs(torques).ravel()) / TORQUE_LIMIT,
        (MU * fz - np.abs(fx)) / (total_mass * g),
        (fz - 0.2 * total_mass * g) / (total_mass * g),
        (foot_z[mid] - CLEARANCE) * 10,
        foot_z[1:-1] * 10,
        np.array(knees) - 0.05,
    ])
    return {"gait": gait, "cost": cost, "speed": speed, "ineq": ineq,
            "foot_z_end": float(model.swing_foot(q_minus)[1]), "fixed": fixed,
            "step_length": step_length, "step_time": step_time,
            "max_torque": float(np.abs(torques).max())}


def initial_guess(speed: float) -> np.ndarray:
    """A symmetric posture with bent knees, the step length growing with the speed."""
    theta_s = 0.18 + 0.08 * speed
    knee, lean = 0.25, 0.08
    q_minus = np.array([lean, theta_s - lean - knee / 2, knee, -theta_s - lean - knee / 2,
                        knee])
    w = np.array([1.0, 0.0, 0.3, 0.0])
    model = RabbitModel()
    x = np.concatenate([q_minus, w, np.zeros(4 * (ORDER - 3))])
    gait = gait_from_vector(model, x)
    a = gait.alpha
    middle = a[:, [1]] + (a[:, [ORDER - 1]] - a[:, [1]]) * np.array([1, 2]) / 3
    middle[3] += 0.7  # swing knee bent mid-step for clearance
    middle[2] -= 0.35  # swing hip forward to keep the foot up
    x[9:] = middle.ravel()
    return x


def design(speed: float, maxiter: int = 400, seed_x: np.ndarray | None = None,
           verbose: bool = True):
    """Optimise a gait at ``speed`` (m/s); return (gait, optimiser result, evaluation)."""
    model = RabbitModel()
    cache = {}

    def ev(x):
        key = x.tobytes()
        if key not in cache:
            try:
                cache[key] = evaluate(model, x)
            except (np.linalg.LinAlgError, ValueError, ZeroDivisionError, FloatingPointError):
                cache[key] = None
        return cache[key]

    def cost(x):
        e = ev(x)
        return 1e3 if e is None else e["cost"] / 1e3

    def eq(x):
        e = ev(x)
        return np.array([-1.0, -1.0]) if e is None else np.array(
            [e["foot_z_end"] * 10, (e["speed"] - speed)])

    def ineq(x):
        e = ev(x)
        n = len(ev(x0)["ineq"])
        return -np.ones(n) if e is None else e["ineq"]

    x0 = initial_guess(speed) if seed_x is None else seed_x
    t0 = time.time()
    with np.errstate(all="ignore"):
        result = minimize(cost, x0, method="SLSQP",
                          constraints=[{"type": "eq", "fun": eq},
                                       {"type": "ineq", "fun": ineq}],
                          options={"maxiter": maxiter, "ftol": 1e-7})
    e = ev(result.x)
    if verbose:
        print(f"SLSQP: {result.message} ({result.nit} iterations, {time.time() - t0:.0f} s); "
              f"speed {e['speed']:.4f} m/s, cost {e['cost']:.1f}, min constraint "
              f"{e['ineq'].min():.2e}, foot z {e['foot_z_end']:.1e}", file=sys.stderr)
    gait = e["gait"]
    gait.speed = e["speed"]
    return gait, result, e


def main(argv=None) -> int:
    from hopper_envs.baselines.hzd.poincare import poincare_report

    p = argparse.ArgumentParser(prog="python -m baselines.hzd.design",
                                description=__doc__.split("\n")[0])
    p.add_argument("--speed", type=float, required=True, help="commanded speed, m/s")
    p.add_argument("--maxiter", type=int, default=400)
    p.add_argument("--start", default=None,
                   help="stored gait JSON whose decision vector starts the search "
                        "(default: the symmetric initial guess)")
    p.add_argument("--out", default=None, help="output JSON (default gaits/walk_<v>.json)")
    args = p.parse_args(argv)
    seed_x = None if args.start is None else np.asarray(
        Gait.load(args.start).report["decision_vector"])
    gait, result, e = design(args.speed, args.maxiter, seed_x)
    feasible = bool(result.success and e["ineq"].min() > -1e-6
                    and abs(e["speed"] - args.speed) < 1e-3)
    gait.command = "python -m baselines.hzd.design " + shlex.join(
        sys.argv[1:] if argv is None else argv)
    gait.report = {
        "optimiser": str(result.message), "feasible": feasible,
        "cost_torque2_per_m": e["cost"], "step_length_m": e["step_length"],
        "step_time_s": e["step_time"], "max_torque_Nm": e["max_torque"],
        "delta2": e["fixed"]["delta2"], "sigma_minus2": e["fixed"]["sigma_minus2"],
        "decision_vector": result.x.tolist(),
    }
    gait.report.update(poincare_report(RabbitModel(), gait))
    path = GAITS / f"walk_{args.speed:.2f}.json" if args.out is None else Path(args.out)
    gait.save(path)
    print(f"wrote {path}: {json_summary(gait)}")
    return 0 if feasible else 1


def json_summary(gait: Gait) -> str:
    r = gait.report
    return (f"speed {gait.speed:.3f} m/s, step {r['step_length_m']:.3f} m in "
            f"{r['step_time_s']:.3f} s, max torque {r['max_torque_Nm']:.0f} N m, "
            f"delta^2 {r['delta2']:.3f}, eigenvalues |.| max "
            f"{max(abs(complex(*v)) for v in r.get('eigenvalues', [[math.nan, 0]])):.3f}")


if __name__ == "__main__":
    sys.exit(main())
