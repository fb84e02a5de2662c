"""Named accessors for the RABBIT biped (``assets/rabbit``).

Every method returns one physical quantity in SI units; the qpos/qvel indices are looked
up once from the joint names.
"""

from __future__ import annotations

import mujoco
import numpy as np

#: the robot's joints in qpos order
JOINTS = ("rootx", "rootz", "rooty", "hip1", "knee1", "hip2", "knee2")
#: the actuated joints, in action order
ACTUATED = ("hip1", "knee1", "hip2", "knee2")
#: the per-leg joints of each leg (0: leg 1, 1: leg 2), (hip, knee)
LEG_JOINTS = (("hip1", "knee1"), ("hip2", "knee2"))
#: index permutation of an ``ACTUATED``-ordered vector that swaps the two legs' entries:
#: (hip1, knee1, hip2, knee2) -> (hip2, knee2, hip1, knee1)
LEG_SWAP = [ACTUATED.index(n) for n in (*LEG_JOINTS[1], *LEG_JOINTS[0])]


def swap_legs(values):
    """``values`` (last axis in ``ACTUATED`` order: hip1, knee1, hip2, knee2) with the two
    legs' entries exchanged, e.g. stance/swing-ordered torques or angles -> leg 1/leg 2
    order when leg 2 is the stance leg. Works on any leading shape."""
    return np.asarray(values)[..., LEG_SWAP]


class RabbitPhysics:
    """Read-only view of a RABBIT ``MjModel``/``MjData`` pair."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData):
        self.model, self.data = model, data
        self._qpos_view, self._qvel_view = data.qpos, data.qvel
        self._force_view, self._xpos_view = data.actuator_force, data.xpos
        adr = {n: int(model.jnt_qposadr[model.joint(n).id]) for n in JOINTS}
        dof = {n: int(model.jnt_dofadr[model.joint(n).id]) for n in JOINTS}
        self._qx, self._qz, self._qpitch = adr["rootx"], adr["rootz"], adr["rooty"]
        self._vx, self._vz, self._vpitch = dof["rootx"], dof["rootz"], dof["rooty"]
        self._q_joints = [adr[n] for n in ACTUATED]
        self._v_joints = [dof[n] for n in ACTUATED]
        # pinned coordinates of the HZD model with leg ``stance`` in stance:
        # (torso pitch, hip_s, knee_s, hip_w, knee_w)
        self._q_pinned = [[adr["rooty"], *(adr[n] for n in LEG_JOINTS[s]),
                           *(adr[n] for n in LEG_JOINTS[1 - s])] for s in (0, 1)]
        self._v_pinned = [[dof["rooty"], *(dof[n] for n in LEG_JOINTS[s]),
                           *(dof[n] for n in LEG_JOINTS[1 - s])] for s in (0, 1)]
        self._q_leg = [[adr[n] for n in LEG_JOINTS[leg]] for leg in (0, 1)]
        self._sensordata = data.sensordata
        self._touch = [int(model.sensor_adr[model.sensor(f"foot{i}_touch").id])
                       for i in (1, 2)]
        self._foot_sites = [model.site(f"foot{i}").id for i in (1, 2)]
        self._foot_radius = float(model.geom_size[model.geom("foot1").id, 0])
        self.torso_body = model.body("torso").id
        self._knee_bodies = [model.body(n).id for n in ("tibia1", "tibia2")]  # origin: knee
        self.actuator_names = tuple(model.actuator(i).name for i in range(model.nu))
        self._gravity = float(np.linalg.norm(model.opt.gravity))

    # -- base ----------------------------------------------------------------------------
    def hip_x(self) -> float:
        """Hip (torso origin) forward position, m."""
        return self._qpos_view.item(self._qx)

    def hip_height(self) -> float:
        """Hip height above the floor, m."""
        return self._qpos_view.item(self._qz)

    def hip_velocity(self) -> tuple[float, float]:
        """Hip (forward, vertical) velocity, m/s."""
        v = self._qvel_view
        return v.item(self._vx), v.item(self._vz)

    def torso_pitch(self) -> float:
        """Torso pitch, rad: 0 upright, positive leaning forward (cumulative)."""
        return self._qpos_view.item(self._qpitch)

    def torso_pitch_rate(self) -> float:
        """Torso pitch rate, rad/s."""
        return self._qvel_view.item(self._vpitch)

    # -- joints --------------------------------------------------------------------------
    def joint_angles(self) -> list[float]:
        """(hip1, knee1, hip2, knee2), rad: hips relative to the torso, knees to the femur."""
        q = self._qpos_view.tolist()
        return [q[i] for i in self._q_joints]

    def joint_rates(self) -> list[float]:
        """(hip1, knee1, hip2, knee2) rates, rad/s."""
        v = self._qvel_view.tolist()
        return [v[i] for i in self._v_joints]

    def leg_joint_angles(self, leg: int) -> tuple[float, float]:
        """(hip, knee) angles of leg ``leg`` (0 or 1), rad."""
        q = self._qpos_view
        hip, knee = self._q_leg[leg]
        return q.item(hip), q.item(knee)

    def pinned_state(self, stance: int) -> tuple[np.ndarray, np.ndarray]:
        """The HZD pinned coordinates ``q = (torso pitch, hip_s, knee_s, hip_w, knee_w)``
        (rad) and their rates ``q_dot`` (rad/s) with leg ``stance`` (0 or 1) in stance
        (``baselines.hzd.model``'s coordinates)."""
        q, v = self._qpos_view, self._qvel_view
        return q[self._q_pinned[stance]], v[self._v_pinned[stance]]

    def joint_power(self) -> float:
        """Sum of |torque x rate| over the actuated joints, W (as of the last step), summed
        in actuator order."""
        torque, v = self._force_view.tolist(), self._qvel_view.tolist()
        total = 0.0
        for tau, i in zip(torque, self._v_joints):
            total += abs(tau * v[i])
        return total

    # -- feet ----------------------------------------------------------------------------
    def foot_touch(self, leg: int) -> bool:
        """Whether foot ``leg`` (0 or 1) touches the floor (touch sensor of the last step)."""
        return self._sensordata.item(self._touch[leg]) > 0.0

    def foot_position(self, leg: int) -> tuple[float, float]:
        """Foot ``leg``'s (x, z) of the contact point (sphere bottom), m."""
        p = self.data.site_xpos[self._foot_sites[leg]]
        return float(p[0]), float(p[2]) - self._foot_radius

    def lowest_knee_height(self) -> float:
        """Height of the lower knee (the tibia bodies' origins) above the floor, m."""
        xpos = self._xpos_view
        knee1, knee2 = self._knee_bodies
        return min(xpos.item(knee1, 2), xpos.item(knee2, 2))

    # -- model ---------------------------------------------------------------------------
    def total_mass(self) -> float:
        """Mass of the whole robot, kg."""
        return float(self.model.body_subtreemass[self.torso_body])

    def gravity(self) -> float:
        """Magnitude of the model's gravity (``opt.gravity``, along -z), m/s^2."""
        return self._gravity

    def actuator_limits(self) -> np.ndarray:
        """Torque limits of the actuators in action order (upper ``ctrlrange``), N m."""
        return self.model.actuator_ctrlrange[:, 1].copy()


class BatchRabbitPhysics(RabbitPhysics):
    """The per-step readers of ``RabbitPhysics`` over a ``mujoco.batch.Batch``: each returns
    ``(num_envs,)`` arrays (a leg argument is one leg per simulation) from the batch's
    bound ``qpos``, ``qvel``, ``sensordata``, ``xpos`` and ``actuator_force``, at the indices
    the single env's physics looks up by name.

    The bound arrays change with the next batch call, so the readers read a copy of each
    field, taken at its first read after a batch call (``sync``: the vector env calls it
    after each) and transposed to ``(dim, num_envs)``, so that a reader's array is one row
    of it. The copies are read-only: a reader's array is never written in place, by the
    task logic or by anything else."""

    def __init__(self, model: mujoco.MjModel, bound: dict[str, np.ndarray]):
        super().__init__(model, mujoco.MjData(model))
        self._b = bound
        self._rows = np.arange(len(bound["qpos"]))
        self._columns: dict[str, np.ndarray] = {}

    def sync(self) -> None:
        """Forget the copies read since the last batch call (the batch changed)."""
        self._columns = {}

    def _field(self, name: str) -> np.ndarray:
        """The read-only ``(dim, num_envs)`` copy of the bound field ``name`` as of the
        latest batch call."""
        out = self._columns.get(name)
        if out is None:
            out = self._b[name].T.copy()
            out.flags.writeable = False
            self._columns[name] = out
        return out

    def hip_x(self):
        return self._field("qpos")[self._qx]

    def hip_height(self):
        return self._field("qpos")[self._qz]

    def hip_velocity(self):
        v = self._field("qvel")
        return v[self._vx], v[self._vz]

    def torso_pitch(self):
        return self._field("qpos")[self._qpitch]

    def torso_pitch_rate(self):
        return self._field("qvel")[self._vpitch]

    def joint_angles(self):
        q = self._field("qpos")
        return [q[i] for i in self._q_joints]

    def joint_rates(self):
        v = self._field("qvel")
        return [v[i] for i in self._v_joints]

    def leg_joint_angles(self, leg):
        q = self._field("qpos")
        (hip1, knee1), (hip2, knee2) = self._q_leg
        second = np.asarray(leg) == 1
        return np.where(second, q[hip2], q[hip1]), np.where(second, q[knee2], q[knee1])

    def pinned_state(self, stance):
        """``(n, 5)`` pinned ``q`` and ``q_dot``, row ``i`` with leg ``stance[i]`` in stance."""
        stance = np.broadcast_to(stance, self._rows.shape)
        rows = self._rows[:, None]
        return (self._b["qpos"][rows, np.asarray(self._q_pinned)[stance]],
                self._b["qvel"][rows, np.asarray(self._v_pinned)[stance]])

    def joint_power(self):
        torque, v = self._field("actuator_force"), self._field("qvel")
        terms = np.abs(torque * v[self._v_joints])
        total = terms[0]
        for k in range(1, len(terms)):  # in actuator order, as the single env sums
            total = total + terms[k]
        return total

    def foot_touch(self, leg):
        sensors = self._field("sensordata")
        touch = np.where(np.asarray(leg) == 1, sensors[self._touch[1]], sensors[self._touch[0]])
        return touch > 0.0

    def lowest_knee_height(self):
        xpos = self._b["xpos"]  # read once a step: no copy of the field is kept
        return np.minimum(xpos[:, self._knee_bodies[0], 2], xpos[:, self._knee_bodies[1], 2])
