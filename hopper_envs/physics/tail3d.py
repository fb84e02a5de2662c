"""Named accessors for the 3D tail robot (``assets/tail3d``).

Every method returns one physical quantity in SI units; the body frame is the frame b of
the document's eq. (157) (the tail at rest along +z_b). Indices are looked up once from
names.
"""

from __future__ import annotations

import mujoco
import numpy as np

from hopper_envs import quaternion
from hopper_envs.analytic.tail3d import Tail3DParameters
from hopper_envs.ops import ARRAY, SCALAR

#: tail joints in action order
TAIL_JOINTS = ("tail_pitch", "tail_yaw", "tail_ext")


class Tail3DPhysics:
    """Read-only view of a tail3d ``MjModel``/``MjData`` pair."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData):
        self.model = model
        self.data = data
        root = model.joint("root")
        self._q_root = int(model.jnt_qposadr[root.id])  # x y z, then quaternion w x y z
        self._v_root = int(model.jnt_dofadr[root.id])  # linear (world), then angular (body)
        self._q_tail = [int(model.jnt_qposadr[model.joint(n).id]) for n in TAIL_JOINTS]
        self._v_tail = [int(model.jnt_dofadr[model.joint(n).id]) for n in TAIL_JOINTS]
        self._body = model.body("body").id
        self._momentum = int(model.sensor_adr[model.sensor("angular_momentum").id])
        self.tail_range = np.array([model.jnt_range[model.joint(n).id] for n in TAIL_JOINTS])
        self.refresh_constants()

    def refresh_constants(self) -> None:
        """Re-read the masses, inertias and lengths (after changing the model)."""
        self.parameters = Tail3DParameters.from_model(self.model)

    def gravity(self) -> float:
        """Magnitude of the model's gravity (``opt.gravity``, along -z), m/s^2."""
        return float(np.linalg.norm(self.model.opt.gravity))

    # -- body ----------------------------------------------------------------------------
    # The state accessors read qpos/qvel, which are current after mj_step; sensors and
    # derived positions lag them by the last physics step (MuJoCo computes them before it
    # integrates). ``body_quat`` and ``body_gyro`` read the same quantities at that time.
    def body_quat(self) -> np.ndarray:
        """Body attitude, unit quaternion (w, x, y, z), world from body."""
        quat = self.data.qpos[self._q_root + 3:self._q_root + 7].tolist()
        return SCALAR.pack(quaternion.normalize(quat))

    def body_rotation(self) -> np.ndarray:
        """Body attitude as a rotation matrix (3 x 3), world from body."""
        return SCALAR.pack(quaternion.to_matrix(self.body_quat().tolist())).reshape(3, 3)

    def body_angular_velocity(self) -> np.ndarray:
        """Body angular velocity in the body frame, rad/s (the free joint's angular qvel)."""
        return self.data.qvel[self._v_root + 3:self._v_root + 6].copy()

    def body_position(self) -> np.ndarray:
        """Body centre position in the world, m."""
        return self.data.xpos[self._body].copy()

    def angular_momentum(self) -> np.ndarray:
        """Total angular momentum about the robot's centre of mass, world frame, kg m^2/s
        (``angular_momentum`` sensor, as of the start of the last physics step)."""
        return self.data.sensordata[self._momentum:self._momentum + 3].copy()

    def angular_momentum_body(self) -> np.ndarray:
        """Total angular momentum about the centre of mass in the body frame, kg m^2/s."""
        return self.body_rotation().T @ self.angular_momentum()

    # -- tail ----------------------------------------------------------------------------
    def tail_state(self) -> np.ndarray:
        """(pitch rad, yaw rad, extension m) of the tail joints."""
        return self.data.qpos[self._q_tail].copy()

    def tail_rates(self) -> np.ndarray:
        """(pitch rad/s, yaw rad/s, extension m/s) rates of the tail joints."""
        return self.data.qvel[self._v_tail].copy()

    def actuator_force(self) -> np.ndarray:
        """The tail servos' forces (pitch, yaw in N m, extension in N), action order."""
        return self.data.actuator_force.copy()

    def tail_tip(self) -> np.ndarray:
        """World position of the tail mass, m."""
        return self.data.site("tail_tip").xpos.copy()

    # -- writers for resets (the env only) -------------------------------------------------
    def set_body_quat(self, quat: np.ndarray) -> None:
        """Set the body attitude (qpos of the free joint); the env's reset uses it."""
        self.data.qpos[self._q_root + 3:self._q_root + 7] = quat

    def set_tail_state(self, tail: np.ndarray) -> None:
        """Set the tail joint positions; the env's reset uses it."""
        self.data.qpos[self._q_tail] = tail

    def set_linear_velocity(self, velocity: np.ndarray) -> None:
        """Set the free joint's linear velocity (world frame), m/s; the env's reset uses it."""
        self.data.qvel[self._v_root:self._v_root + 3] = velocity


class BatchTail3DPhysics(Tail3DPhysics):
    """The per-step readers of ``Tail3DPhysics`` over a ``mujoco.batch.Batch``: each
    returns the ``(num_envs, k)`` array of the single env's ``(k,)`` one, from the batch's
    bound fields, at the indices the single physics looks up by name.

    Args:
        model: the batch's model.
        bound: the batch's live ``(num_envs, ...)`` arrays by MjData field: ``qpos``,
            ``qvel``, ``sensordata`` and ``actuator_force``.
    """

    def __init__(self, model: mujoco.MjModel, bound: dict[str, np.ndarray]):
        super().__init__(model, mujoco.MjData(model))
        self._bound = bound

    # every reader copies: the bound arrays change with the next batch call
    def body_quat(self) -> np.ndarray:
        quat = self._bound["qpos"][:, self._q_root + 3:self._q_root + 7]
        return ARRAY.pack(quaternion.normalize(ARRAY.unpack(quat), ARRAY))

    def body_rotation(self) -> np.ndarray:
        matrix = ARRAY.pack(quaternion.to_matrix(ARRAY.unpack(self.body_quat())))
        return matrix.reshape(-1, 3, 3)

    def body_angular_velocity(self) -> np.ndarray:
        return self._bound["qvel"][:, self._v_root + 3:self._v_root + 6].copy()

    def angular_momentum(self) -> np.ndarray:
        return self._bound["sensordata"][:, self._momentum:self._momentum + 3].copy()

    def tail_state(self) -> np.ndarray:
        return self._bound["qpos"][:, self._q_tail]

    def tail_rates(self) -> np.ndarray:
        return self._bound["qvel"][:, self._v_tail]

    def actuator_force(self) -> np.ndarray:
        return self._bound["actuator_force"].copy()

    def _single_only(self, *args, **kwargs):
        raise NotImplementedError("a batch's physics reads per-step state only")

    body_position = tail_tip = angular_momentum_body = _single_only
    set_body_quat = set_tail_state = set_linear_velocity = _single_only
