"""Virtual constraints, zero dynamics and stored gaits (the HZD source document, sections 4-5).

Outputs ``y = h(q) = H0 q - h_d(theta)``: ``H0 q`` the four actuated joints (hip_s, knee_s,
hip_w, knee_w), ``h_d`` Bezier polynomials of order ``M`` in the normalised phase

    s = (theta - theta+) / (theta- - theta+),    theta = c q = phi + hip_s + knee_s / 2,

``theta`` the absolute angle of the line from the stance foot to the hip (exact for equal
femur and tibia lengths), which grows monotonically through a forward step: from
``theta+`` just after an impact to ``theta-`` at the next one.

Zero dynamics (the source document's ``xi_1_dot = kappa_1(xi_1) xi_2``, ``xi_2_dot = kappa_2(xi_1)``):
``xi_1 = theta`` and ``xi_2 = sigma``, the angular momentum about the stance foot. On the
surface ``y = 0`` the configuration is ``q_d(theta) = [H0; c]^-1 [h_d(s); theta]``, so
``sigma = I(theta) theta_dot`` with ``I = D(q_d)[phi] . dq_d/dtheta`` and

    kappa_1 = 1 / I(theta),    kappa_2 = -dV/dphi (q_d(theta)),

(``phi`` rotates the whole robot about the stance foot, and the torques act on relative
joints only.) Through an impact ``sigma- -> delta sigma-``; the restricted Poincaré map
is ``sigma-^2 -> delta^2 sigma-^2 - 2 V_z(theta-)``, with ``V_z(theta) = -int_{theta+}^theta
I kappa_2``: a fixed point exists where ``-2 V_z(theta-) / (1 - delta^2) > 0`` and is
stable iff ``delta^2 < 1``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hopper_envs.baselines.hzd.model import B, RabbitModel
from hopper_envs.ops import SCALAR

GAITS = Path(__file__).resolve().parent / "gaits"

#: theta = C @ q, the stance leg's absolute angle
C = np.array([1.0, 1.0, 0.5, 0.0, 0.0])
#: H0 @ q, the controlled (actuated) joints
H0 = np.eye(5)[1:]
#: q = PHI @ [H0 q; theta]
PHI = np.linalg.inv(np.vstack([H0, C]))


def bezier(alpha: np.ndarray, s: float, ops=SCALAR) -> tuple[np.ndarray, np.ndarray,
                                                               np.ndarray]:
    """Bezier polynomial with coefficients ``alpha`` (outputs x (M+1)) and its first two
    derivatives in ``s`` (clipped to [0, 1]). With ``ops=ARRAY`` (``hopper_envs.ops``)
    for a batch: ``alpha`` is ``(n, outputs, M+1)``, ``s`` is ``(n,)`` and each result is
    ``(n, outputs)``, row ``i`` that of ``alpha[i]`` and ``s[i]`` to the last bit."""
    m = alpha.shape[-1] - 1
    s = ops.minimum(ops.maximum(s, 0.0), 1.0)
    column = (lambda x: x) if ops is SCALAR else (lambda x: x[:, None])

    def basis(order, k):
        return column(math.comb(order, k) * ops.pow(s, k) * ops.pow(1 - s, order - k))
    b = sum(alpha[..., k] * basis(m, k) for k in range(m + 1))
    d1 = m * sum((alpha[..., k + 1] - alpha[..., k]) * basis(m - 1, k) for k in range(m))
    d2 = m * (m - 1) * sum((alpha[..., k + 2] - 2 * alpha[..., k + 1] + alpha[..., k])
                           * basis(m - 2, k) for k in range(m - 1))
    return b, d1, d2


@dataclass
class Gait:
    """A periodic gait: Bezier coefficients over ``[theta_plus, theta_minus]``.

    ``command`` is the command line that produced it, ``report`` its figures (speed, step
    length and time, Poincaré fixed point and eigenvalues).
    """

    alpha: np.ndarray  # (4, M+1), rad
    theta_plus: float  # rad
    theta_minus: float  # rad
    speed: float = math.nan  # m/s, average forward speed of the designed orbit
    command: str = ""
    report: dict = field(default_factory=dict)

    @property
    def delta_theta(self) -> float:
        return self.theta_minus - self.theta_plus

    def phase(self, q) -> float:
        """Normalised phase ``s`` (not clipped)."""
        return (float(C @ q) - self.theta_plus) / self.delta_theta

    def desired(self, theta: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``h_d`` and its first two derivatives in ``theta`` at ``theta``."""
        s = (theta - self.theta_plus) / self.delta_theta
        b, d1, d2 = bezier(self.alpha, s)
        return b, d1 / self.delta_theta, d2 / self.delta_theta ** 2

    def outputs(self, q, qd) -> tuple[np.ndarray, np.ndarray]:
        """``y`` and ``y_dot``."""
        theta, theta_dot = float(C @ q), float(C @ qd)
        b, d1, _ = self.desired(theta)
        return H0 @ q - b, H0 @ qd - d1 * theta_dot

    def configuration(self, theta: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``q_d(theta)`` on the zero-dynamics surface and its two theta-derivatives."""
        b, d1, d2 = self.desired(theta)
        return (PHI @ np.append(b, theta), PHI @ np.append(d1, 1.0),
                PHI @ np.append(d2, 0.0))

    def state(self, theta: float, theta_dot: float) -> tuple[np.ndarray, np.ndarray]:
        """``(q, q_dot)`` on the zero-dynamics surface."""
        q, dq, _ = self.configuration(theta)
        return q, dq * theta_dot

    # -- zero dynamics -------------------------------------------------------------------
    def kappa(self, model: RabbitModel, theta: float) -> tuple[float, float]:
        """``(kappa_1, kappa_2)`` at ``theta``."""
        q, dq, _ = self.configuration(theta)
        inertia = float(model.mass_matrix(q)[0] @ dq)
        return 1.0 / inertia, -float(model.gravity(q)[0])

    def impact_ratio(self, model: RabbitModel) -> float:
        """``delta``: sigma+ / sigma- through the impact at ``theta-``."""
        q, dq, _ = self.configuration(self.theta_minus)
        q_plus, qd_plus, _ = model.impact(q, dq)
        sigma_minus = float(model.mass_matrix(q)[0] @ dq)
        return float(model.mass_matrix(q_plus)[0] @ qd_plus) / sigma_minus

    def zero_dynamics_grid(self, model: RabbitModel, n: int = 41):
        """``theta`` grid and ``I(theta) kappa_2(theta)`` and ``I(theta)`` on it."""
        thetas = np.linspace(self.theta_plus, self.theta_minus, n)
        inertia, i_kappa2 = np.empty(n), np.empty(n)
        for i, theta in enumerate(thetas):
            k1, k2 = self.kappa(model, theta)
            inertia[i] = 1.0 / k1
            i_kappa2[i] = k2 / k1
        return thetas, inertia, i_kappa2

    def restricted_fixed_point(self, model: RabbitModel, n: int = 41) -> dict:
        """Fixed point of the restricted Poincaré map: ``sigma-^2``, ``delta^2``, the
        minimum of ``sigma^2`` over the step (must be > 0) and the step time."""
        thetas, inertia, i_kappa2 = self.zero_dynamics_grid(model, n)
        increments = np.concatenate([[0.0], np.cumsum(
            0.5 * (i_kappa2[1:] + i_kappa2[:-1]) * np.diff(thetas))])
        v_zero = -increments  # V_z(theta)
        delta2 = self.impact_ratio(model) ** 2
        sigma_minus2 = -2 * v_zero[-1] / (1 - delta2) if delta2 != 1 else math.nan
        sigma2 = delta2 * sigma_minus2 - 2 * v_zero
        ok = sigma2.min() > 0
        rate = np.sqrt(np.maximum(sigma2, 1e-12)) / inertia  # theta_dot
        step_time = float(np.sum(0.5 * (1 / rate[1:] + 1 / rate[:-1]) * np.diff(thetas)))
        return {"sigma_minus2": float(sigma_minus2), "delta2": float(delta2),
                "sigma2_min": float(sigma2.min()), "step_time": step_time if ok else math.nan,
                "thetas": thetas, "theta_dot": rate, "exists": bool(ok)}

    def orbit_torques(self, model: RabbitModel, thetas, theta_dots) -> np.ndarray:
        """Joint torques that hold ``y = 0`` along the zero dynamics (per grid point), and
        ``theta_ddot``: ``D (q_d'' theta_dot^2 + q_d' theta_ddot) + H = B u``."""
        out = np.empty((len(thetas), 5))
        for i, (theta, rate) in enumerate(zip(thetas, theta_dots)):
            q, dq, ddq = self.configuration(theta)
            D = model.mass_matrix(q)
            H = model.bias(q, dq * rate)
            lhs = np.hstack([B, -(D @ dq)[:, None]])
            out[i] = np.linalg.solve(lhs, D @ ddq * rate ** 2 + H)
        return out

    # -- storage -------------------------------------------------------------------------
    def to_json(self) -> dict:
        return {"alpha": self.alpha.tolist(), "theta_plus": self.theta_plus,
                "theta_minus": self.theta_minus, "speed": self.speed,
                "command": self.command, "report": self.report}

    @classmethod
    def from_json(cls, data: dict) -> "Gait":
        return cls(np.asarray(data["alpha"], dtype=float), float(data["theta_plus"]),
                   float(data["theta_minus"]), float(data["speed"]), data.get("command", ""),
                   data.get("report", {}))

    def save(self, path: Path) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(self.to_json(), indent=1) + "\n")

    @classmethod
    def load(cls, path: Path) -> "Gait":
        return cls.from_json(json.loads(Path(path).read_text()))


def load_gaits(folder: Path = GAITS) -> list[Gait]:
    """The stored gaits, sorted by speed."""
    return sorted((Gait.load(p) for p in sorted(folder.glob("*.json"))),
                  key=lambda g: g.speed)


_CACHE: dict[str, list[Gait]] = {}


def gait_for_speed(speed: float, folder: Path = GAITS) -> Gait:
    """The gait for a commanded ``speed``: the stored gaits' coefficients and phase range
    interpolated linearly in speed between the two nearest designed gaits (the nearest
    one outside their range). Interpolated gaits are close to, not exactly, periodic."""
    key = str(folder)
    if key not in _CACHE:
        _CACHE[key] = load_gaits(folder)
    gaits = _CACHE[key]
    if not gaits:
        raise FileNotFoundError(f"no gait in {folder}")
    speeds = np.array([g.speed for g in gaits])
    if speed <= speeds[0]:
        return gaits[0]
    if speed >= speeds[-1]:
        return gaits[-1]
    i = int(np.searchsorted(speeds, speed)) - 1
    a, b = gaits[i], gaits[i + 1]
    w = (speed - a.speed) / (b.speed - a.speed)
    return Gait((1 - w) * a.alpha + w * b.alpha,
                (1 - w) * a.theta_plus + w * b.theta_plus,
                (1 - w) * a.theta_minus + w * b.theta_minus, speed,
                f"interpolated between {a.speed:.2f} and {b.speed:.2f} m/s")
