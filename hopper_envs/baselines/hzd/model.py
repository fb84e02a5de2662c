"""The RABBIT swing-phase model, impact map and leg relabelling (the HZD source document, sections 2-3).

The functions of ``_generated.py`` are derived symbolically by ``baselines.hzd.derive``;
this module binds them to the nominal parameters and adds the hybrid pieces:

* swing phase: ``D(q) q_ddot + H(q, q_dot) = B u``, ``q = (phi, hip_s, knee_s, hip_w,
  knee_w)``, the stance foot pinned at the origin, ``u`` = (hip_s, knee_s, hip_w, knee_w)
  torques;
* impact (the source document's rigid impact): the extended model ``D_e`` with the swing foot's
  Jacobian ``E`` gives the post-impact rates and the impulse,
  ``[D_e, -E^T; E, 0] [q_e_dot+; F] = [D_e q_e_dot-; 0]``;
* relabelling ``R``: the swing leg becomes the stance leg (swap the two legs' joints).

Coordinates and signs: ``baselines.hzd.derive``. No torch or SB3 here.
"""

from __future__ import annotations

from dataclasses import astuple, dataclass

import numpy as np

from hopper_envs.baselines.hzd import _generated as gen
from hopper_envs.analytic import GRAVITY


@dataclass(frozen=True)
class RabbitParameters:
    """Published RABBIT parameters (sources: ``assets/rabbit/README.md``)."""

    m_torso: float = 12.0  # kg
    I_torso: float = 1.33  # kg m^2, about the torso's COM
    c_torso: float = 0.24  # m, hip to torso COM (above the hip)
    m_femur: float = 6.8  # kg
    I_femur: float = 0.47  # kg m^2, about the femur's COM
    c_femur: float = 0.11  # m, hip to femur COM (along the femur, below the hip)
    L_femur: float = 0.4  # m
    m_tibia: float = 3.2  # kg
    I_tibia: float = 0.20  # kg m^2, about the tibia's COM
    c_tibia: float = 0.24  # m, knee to tibia COM
    L_tibia: float = 0.4  # m
    armature: float = 50.0 ** 2 * 3.32e-4  # kg m^2, gear ratio^2 x rotor inertia
    g: float = GRAVITY  # m/s^2

    def vector(self) -> tuple[float, ...]:
        """The parameter vector of the generated functions (``PARAMETER_NAMES`` order)."""
        return astuple(self)

    @property
    def total_mass(self) -> float:
        return self.m_torso + 2 * (self.m_femur + self.m_tibia)


NOMINAL = RabbitParameters()
assert tuple(RabbitParameters.__dataclass_fields__) == gen.PARAMETER_NAMES

#: input matrix of the pinned model: the torques act on the four relative joints
B = np.vstack([np.zeros((1, 4)), np.eye(4)])
#: torque limit of each joint's actuator, N m (the MJCF's ``ctrlrange``, pinned by
#: ``tests/test_biped.py``): the analytic model's saturation
ACTUATOR_TORQUE_LIMIT = 150.0
#: leg relabelling of the pinned coordinates: (phi, hip_s, knee_s, hip_w, knee_w) -> swap
RELABEL = np.eye(5)[[0, 3, 4, 1, 2]]


class RabbitModel:
    """The pinned and extended models evaluated at one parameter set."""

    def __init__(self, parameters: RabbitParameters = NOMINAL):
        self.parameters = parameters
        self.p = parameters.vector()

    # -- swing phase ---------------------------------------------------------------------
    def mass_matrix(self, q) -> np.ndarray:
        """``D(q)``, 5x5, of the pinned model."""
        return gen.pinned_mass_matrix(q, self.p)

    def bias(self, q, qd) -> np.ndarray:
        """``H = C(q, q_dot) q_dot + G(q)`` of the pinned model."""
        return gen.pinned_bias(q, qd, self.p)[:, 0]

    def gravity(self, q) -> np.ndarray:
        """``G(q)`` of the pinned model."""
        return gen.pinned_bias(q, np.zeros(5), self.p)[:, 0]

    def acceleration(self, q, qd, u) -> np.ndarray:
        """``q_ddot`` of the pinned model under the joint torques ``u``."""
        return np.linalg.solve(self.mass_matrix(q), B @ u - self.bias(q, qd))

    def hip(self, q) -> np.ndarray:
        """Hip position (x, z) relative to the stance foot."""
        return gen.pinned_hip(q, self.p)[:, 0]

    def hip_velocity(self, q, qd) -> np.ndarray:
        return gen.pinned_hip_jacobian(q, self.p) @ qd

    def swing_foot(self, q) -> np.ndarray:
        """Swing-foot position (x, z) relative to the stance foot."""
        return gen.swing_foot(q, self.p)[:, 0]

    def swing_foot_velocity(self, q, qd) -> np.ndarray:
        return gen.swing_foot_jacobian(q, self.p) @ qd

    def angular_momentum_about_stance(self, q, qd) -> float:
        """``sigma``: angular momentum about the stance foot, ``(D q_dot)[phi]``: the
        momentum conjugate to ``phi``, the one coordinate that rotates the whole robot."""
        return float(self.mass_matrix(q)[0] @ qd)

    # -- extended model ------------------------------------------------------------------
    def extended(self, q, qd) -> tuple[np.ndarray, np.ndarray]:
        """Extended state ``(q_e, q_e_dot)`` (hip position first) with the stance foot at
        the origin."""
        return (np.concatenate([self.hip(q), q]),
                np.concatenate([self.hip_velocity(q, qd), qd]))

    def extended_mass_matrix(self, qe) -> np.ndarray:
        return gen.extended_mass_matrix(qe, self.p)

    def extended_bias(self, qe, qed) -> np.ndarray:
        return gen.extended_bias(qe, qed, self.p)[:, 0]

    def impact(self, q, qd) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rigid impact of the swing foot, then the relabelling ``R``.

        Returns ``(q+, q_dot+, F)``: the relabelled post-impact configuration and rates
        (pinned coordinates of the new stance leg) and the impulse on the new stance foot
        (N s, x and z).
        """
        qe, qed = self.extended(q, qd)
        De = self.extended_mass_matrix(qe)
        E = np.hstack([np.eye(2), gen.feet_jacobian(q, self.p)[2:4]])  # swing foot in world
        lhs = np.block([[De, -E.T], [E, np.zeros((2, 2))]])
        rhs = np.concatenate([De @ qed, np.zeros(2)])
        solution = np.linalg.solve(lhs, rhs)
        qed_plus, impulse = solution[:7], solution[7:]
        return RELABEL @ q, RELABEL @ qed_plus[2:], impulse

    def impact_extended(self, q, qd) -> np.ndarray:
        """Post-impact extended rates, before relabelling (for checks)."""
        qe, qed = self.extended(q, qd)
        De = self.extended_mass_matrix(qe)
        E = np.hstack([np.eye(2), gen.feet_jacobian(q, self.p)[2:4]])
        lhs = np.block([[De, -E.T], [E, np.zeros((2, 2))]])
        return np.linalg.solve(lhs, np.concatenate([De @ qed, np.zeros(2)]))[:7]


# -- MuJoCo coordinates ------------------------------------------------------------------
#: qpos/qvel indices of the MJCF (rootx rootz rooty hip1 knee1 hip2 knee2)
_ANGLES = {0: [2, 3, 4, 5, 6], 1: [2, 5, 6, 3, 4]}


def pinned_from_mujoco(qpos, qvel, stance: int) -> tuple[np.ndarray, np.ndarray]:
    """Pinned ``(q, q_dot)`` from MuJoCo's qpos/qvel, leg ``stance`` (0 or 1) the stance."""
    index = _ANGLES[stance]
    return np.asarray(qpos)[index], np.asarray(qvel)[index]


def mujoco_from_pinned(model: RabbitModel, q, qd, stance: int, foot_x: float = 0.0,
                       foot_z: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """MuJoCo qpos/qvel with the stance foot (leg ``stance``) at ``(foot_x, foot_z)``."""
    qe, qed = model.extended(q, qd)
    qpos, qvel = np.zeros(7), np.zeros(7)
    qpos[:2] = qe[:2] + (foot_x, foot_z)
    qvel[:2] = qed[:2]
    qpos[_ANGLES[stance]] = q
    qvel[_ANGLES[stance]] = qd
    return qpos, qvel
