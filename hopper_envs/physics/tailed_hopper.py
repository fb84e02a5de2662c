"""Named accessors for the tailed hopper (``assets/tailed_hopper``).

Every method returns one physical quantity in SI units. Literal array indices appear only
here, looked up once from joint, sensor and actuator names, so a change to the MJCF cannot
silently shift the env, reward or controller code. Joints that a task locked (removed from
the model) read as 0.
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numpy as np

from hopper_envs.analytic.flip import pitch_inertia
from hopper_envs.ops import SCALAR


class HopState(NamedTuple):
    """The hopping tasks' per-step state (``TailedHopperPhysics.hop_state``)."""

    torso_height: float  # m, above the touchdown height (``rootz``)
    torso_z_velocity: float  # m/s
    leg_deflection: float  # m, l1 - l01, negative compressed (``leg``)
    leg_rate: float  # m/s
    tail_angle: float  # rad, relative to the body, positive up (``tail``)
    tail_rate: float  # rad/s
    foot_contact: bool  # the foot's touch sensor reads a force


class PlanarState(NamedTuple):
    """The planar tasks' per-step state besides ``HopState``
    (``TailedHopperPhysics.planar_state``)."""

    torso_x_velocity: float  # m/s (``rootx``)
    body_pitch: float  # rad, cumulative, positive nose down (``rooty``)
    body_pitch_rate: float  # rad/s
    hip_angle: float  # rad, leg relative to the body (``hip``)
    hip_rate: float  # rad/s


# tuple.__new__ fills a NamedTuple without the generated __new__'s argument handling (the
# per-step hot path)
_tuple_new = tuple.__new__


class TailedHopperPhysics:
    """Read-only view of a tailed-hopper ``MjModel``/``MjData`` pair."""

    #: the robot's hinge and slide joints; a task may have removed (locked) some of them
    JOINTS = ("rootx", "rootz", "rooty", "hip", "leg", "tail", "tail_slide")

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData):
        self.model = model
        self.data = data
        # Views stay valid for the life of ``data``; -1 marks a locked joint.
        self._qpos_view, self._qvel_view = data.qpos, data.qvel
        self._qpos, self._dof = {}, {}
        for j in range(model.njnt):
            name = model.joint(j).name
            self._qpos[name] = int(model.jnt_qposadr[j])
            self._dof[name] = int(model.jnt_dofadr[j])
        (self._q_rootx, self._q_rootz, self._q_rooty, self._q_hip, self._q_leg, self._q_tail,
         self._q_tail_slide) = (self._qpos.get(n, -1) for n in self.JOINTS)
        (self._v_rootx, self._v_rootz, self._v_rooty, self._v_hip, self._v_leg, self._v_tail,
         self._v_tail_slide) = (self._dof.get(n, -1) for n in self.JOINTS)
        self._sensordata = data.sensordata
        self._touch = int(model.sensor_adr[model.sensor("foot_touch").id])
        self._com_vel = int(model.sensor_adr[model.sensor("torso_subtreelinvel").id])
        self._torso = model.body("torso").id
        self._tail_mass_body = model.body("tail_mass").id
        self.actuator_names = tuple(model.actuator(i).name for i in range(model.nu))
        self._torso_floor = int(model.sensor_adr[model.sensor("torso_floor").id])
        self.refresh_constants()

    def refresh_constants(self) -> None:
        """Re-read the model constants cached for the hot path (after changing the model)."""
        self._gravity = float(np.linalg.norm(self.model.opt.gravity))
        self._k = float(self.model.jnt_stiffness[self.model.joint("leg").id])
        self._spring_scale = self._k / (2.0 * self.sprung_mass() * self._gravity)

    def gravity(self) -> float:
        """Magnitude of the model's gravity (``opt.gravity``, along -z), m/s^2."""
        return self._gravity

    def spring_scale(self) -> float:
        """The energy apex's spring factor k / (2 m g), 1/m (``energy_apex``)."""
        return self._spring_scale

    # -- structure ---------------------------------------------------------------------
    def has_joint(self, name: str) -> bool:
        """Whether the joint ``name`` is free in this (possibly reduced) model."""
        return name in self._qpos

    def _q(self, adr: int) -> float:
        return float(self._qpos_view[adr]) if adr >= 0 else 0.0

    def _v(self, adr: int) -> float:
        return float(self._qvel_view[adr]) if adr >= 0 else 0.0

    # -- body ----------------------------------------------------------------------------
    def torso_height(self) -> float:
        """Torso height above its touchdown height (leg vertical at natural length), m."""
        return self._q(self._q_rootz)

    def torso_z_velocity(self) -> float:
        """Vertical velocity of the torso, m/s."""
        return self._v(self._v_rootz)

    def torso_x(self) -> float:
        """Horizontal position of the torso, m."""
        return self._q(self._q_rootx)

    def torso_x_velocity(self) -> float:
        """Horizontal velocity of the torso, m/s."""
        return self._v(self._v_rootx)

    def body_pitch(self) -> float:
        """Body pitch, rad, cumulative (never wrapped); positive is nose down."""
        return self._q(self._q_rooty)

    def body_pitch_rate(self) -> float:
        """Body pitch rate, rad/s."""
        return self._v(self._v_rooty)

    # -- leg -----------------------------------------------------------------------------
    def hip_angle(self) -> float:
        """Leg angle relative to the body, rad (0 = perpendicular to the body's long axis)."""
        return self._q(self._q_hip)

    def hip_rate(self) -> float:
        """Hip angular rate, rad/s."""
        return self._v(self._v_hip)

    def leg_deflection(self) -> float:
        """Spring deflection l1 - l01, m; negative when compressed."""
        return self._q(self._q_leg)

    def leg_rate(self) -> float:
        """Spring length rate d(l1)/dt, m/s; negative while compressing."""
        return self._v(self._v_leg)

    def foot_in_contact(self) -> bool:
        """Whether the foot touches the ground (touch sensor of the last physics step)."""
        return self._sensordata[self._touch] > 0.0

    def com_velocity(self) -> tuple[float, float]:
        """(forward, vertical) velocity of the robot's centre of mass, m/s (sensor of the
        last physics step)."""
        return (float(self._sensordata[self._com_vel]),
                float(self._sensordata[self._com_vel + 2]))

    def com_offset(self) -> float:
        """Forward offset of the robot's centre of mass from the hip, m (world frame)."""
        return float(self.data.subtree_com[self._torso][0] - self.data.xpos[self._torso][0])

    def torso_touches_ground(self) -> bool:
        """Whether the torso's collision box touches the floor (the ``torso_floor`` contact
        sensor of the latest physics step)."""
        return bool(self._sensordata[self._torso_floor] > 0.0)

    def foot_force(self) -> float:
        """Normal force on the foot, N (touch sensor)."""
        return float(self._sensordata[self._touch])

    # -- tail ----------------------------------------------------------------------------
    def tail_angle(self) -> float:
        """Tail angle relative to the body, rad (0 = straight back, positive = up)."""
        return self._q(self._q_tail)

    def tail_rate(self) -> float:
        """Tail angular rate relative to the body, rad/s."""
        return self._v(self._v_tail)

    def tail_retraction(self) -> float:
        """Tail retraction, m (0 = fully extended)."""
        return self._q(self._q_tail_slide)

    def tail_retraction_rate(self) -> float:
        """Rate of the tail retraction, m/s (positive = retracting)."""
        return self._v(self._v_tail_slide)

    def tail_length(self) -> float:
        """Pivot-to-tail-mass distance l2 (shortened by the retraction), m."""
        return self.tail_length_extended() - self.tail_retraction()

    def tail_length_extended(self) -> float:
        """Pivot-to-tail-mass distance at zero retraction, m."""
        geom = self.model.geom("tail_mass")
        return float(-geom.pos[0])

    def tail_travel(self) -> float:
        """Full retraction of the tail slide (upper limit of ``tail_slide``), m. Needs the
        ``tail_slide`` joint."""
        return float(self.model.jnt_range[self.model.joint("tail_slide").id][1])

    # -- lumped parameters ------------------------------------------------------------
    def total_mass(self) -> float:
        """Mass of the whole robot, kg."""
        return float(self.model.body_subtreemass[self._torso])

    def sprung_mass(self) -> float:
        """Mass carried by the leg spring (all but the foot link), kg."""
        foot = self.model.body("foot").id
        return self.total_mass() - float(self.model.body_subtreemass[foot])

    def tail_mass(self) -> float:
        """Tail end mass m2, kg."""
        return float(self.model.body_mass[self._tail_mass_body])

    def leg_stiffness(self) -> float:
        """Leg spring stiffness k, N/m."""
        return self._k

    def leg_damping(self) -> float:
        """Leg spring damping b_l1, N s/m."""
        return float(self.model.dof_damping[self._dof["leg"]])

    def leg_compression_limit(self) -> float:
        """Maximum spring compression, m (positive)."""
        return float(-self.model.jnt_range[self.model.joint("leg").id][0])

    def standing_height(self) -> float:
        """Torso height at static equilibrium on the ground, m (``stand`` keyframe)."""
        key = self.model.key("stand")
        return float(key.qpos[self._qpos["rootz"]]) if "rootz" in self._qpos else 0.0

    def actuator_limit(self, name: str) -> float:
        """Symmetric control limit of actuator ``name`` (N m or N)."""
        return float(self.model.actuator(name).ctrlrange[1])

    def hop_state(self) -> HopState:
        """Torso height and vertical velocity, leg deflection and rate, tail angle and rate
        and foot contact in one read (``HopState``): the per-step hot path of the hopping
        tasks. Needs the ``rootz``, ``leg`` and ``tail`` joints."""
        q, v = self._qpos_view, self._qvel_view
        return _tuple_new(HopState, (
            float(q[self._q_rootz]), float(v[self._v_rootz]), float(q[self._q_leg]),
            float(v[self._v_leg]), float(q[self._q_tail]), float(v[self._v_tail]),
            float(self._sensordata[self._touch]) > 0.0))

    def planar_state(self) -> PlanarState:
        """Torso x velocity, body pitch and pitch rate, hip angle and rate in one read
        (``PlanarState``): with ``hop_state`` the hot path of the planar tasks. Needs the
        ``rootx``, ``rooty`` and ``hip`` joints."""
        q, v = self._qpos_view, self._qvel_view
        return _tuple_new(PlanarState, (
            float(v[self._v_rootx]), float(q[self._q_rooty]), float(v[self._v_rooty]),
            float(q[self._q_hip]), float(v[self._v_hip])))

    def leg_world_angle(self) -> float:
        """Leg angle from the vertical in the world, rad (body pitch + hip); positive puts
        the foot behind the hip."""
        return self.body_pitch() + self.hip_angle()

    def leg_length_rest(self) -> float:
        """Hip-to-ground distance of the unloaded leg (natural length l01), m."""
        foot = self.model.geom("foot")
        return float(-self.model.body("foot").pos[2] - foot.pos[2] + foot.size[0])

    # -- derived ---------------------------------------------------------------------
    def pitch_inertia(self) -> float:
        """Pitch inertia of the whole robot about its centre of mass with the joints held,
        kg m^2, in the current configuration (``hopper_envs.analytic.flip.pitch_inertia``).
        Needs the ``rootx``, ``rootz`` and ``rooty`` joints."""
        return pitch_inertia(self.model, self.data, self._v_rooty, self._v_rootx,
                             self._v_rootz)

    def pitch_inertia_at(self, retraction: float) -> float:
        """``pitch_inertia`` at the ``stand`` keyframe with the tail retracted by
        ``retraction`` (m), kg m^2, computed on a scratch ``MjData`` (the state is not
        touched). Needs every joint."""
        model = self.model
        data = mujoco.MjData(model)
        mujoco.mj_resetDataKeyframe(model, data, model.key("stand").id)
        data.qpos[self._qpos["tail_slide"]] = retraction
        mujoco.mj_forward(model, data)
        return type(self)(model, data).pitch_inertia()

    def pitch_angular_momentum(self) -> float:
        """Angular momentum of the robot about its centre of mass, pitch (+y) component,
        N m s (MuJoCo's ``subtree_angmom`` of the torso, computed here)."""
        mujoco.mj_subtreeVel(self.model, self.data)
        return float(self.data.subtree_angmom[self._torso][1])

    def energy_apex_estimate(self) -> float:
        """Apex height predicted from the vertical mechanical energy, m (torso height).

        h = z + z_dot^2 / (2 g) + k d^2 / (2 m g) with d the leg deflection while the foot
        is loaded: exact in flight (ballistic torso, tail still) and a lossless, rigid-tail
        estimate in stance.
        """
        return self.energy_apex(self.torso_height(), self.torso_z_velocity(),
                                self.leg_deflection(), self.foot_in_contact())

    def energy_apex(self, z: float, z_dot: float, deflection: float,
                    in_contact: bool, ops=SCALAR) -> float:
        """``energy_apex_estimate`` from given torso height, velocity and deflection (floats,
        or a batch's arrays with ``ops=hopper_envs.ops.ARRAY``)."""
        spring = ops.where(in_contact, self._spring_scale * deflection * deflection, 0.0)
        return z + z_dot * z_dot / (2.0 * self._gravity) + spring


class BatchTailedHopperPhysics(TailedHopperPhysics):
    """The per-step readers of ``TailedHopperPhysics`` over a ``mujoco.batch.Batch``: each
    returns one ``(num_envs,)`` array (a ``HopState`` or ``PlanarState`` of them) from the
    batch's bound ``qpos``, ``qvel`` and ``sensordata``, at the indices the single env's
    physics looks up by name. The model constants are the batch model's, except
    ``spring_scales`` (one per simulation: domain randomisation changes them), set by the
    vector env.

    Args:
        model: the batch's model.
        qpos, qvel, sensordata: the batch's live ``(num_envs, ...)`` arrays.
        subtree_com, xpos, subtree_angmom: the batch's bound output arrays of those
            fields, for ``com_offset`` and ``pitch_angular_momentum``.
    """

    def __init__(self, model: mujoco.MjModel, qpos: np.ndarray, qvel: np.ndarray,
                 sensordata: np.ndarray, subtree_com: np.ndarray | None = None,
                 xpos: np.ndarray | None = None, subtree_angmom: np.ndarray | None = None):
        super().__init__(model, mujoco.MjData(model))
        self._qpos_rows, self._qvel_rows, self._sensor_rows = qpos, qvel, sensordata
        self._subtree_com_rows, self._xpos_rows = subtree_com, xpos
        self._angmom_rows = subtree_angmom

    def set_spring_scales(self, scales: np.ndarray) -> None:
        """The energy apex's spring factor k / (2 m g), one per simulation."""
        self._spring_scale = scales

    # every reader copies: the bound arrays change with the next batch call
    def _column(self, rows: np.ndarray, adr: int) -> np.ndarray:
        return rows[:, adr].copy() if adr >= 0 else np.zeros(len(rows))

    def hop_state(self) -> HopState:
        q, v = self._q, self._v
        return HopState(q(self._q_rootz), v(self._v_rootz), q(self._q_leg), v(self._v_leg),
                        q(self._q_tail), v(self._v_tail), self._sensor_rows[:, self._touch] > 0.0)

    def planar_state(self) -> PlanarState:
        q, v = self._q, self._v
        return PlanarState(v(self._v_rootx), q(self._q_rooty), v(self._v_rooty),
                           q(self._q_hip), v(self._v_hip))

    def _q(self, adr: int) -> np.ndarray:  # the single-joint readers, per simulation
        return self._column(self._qpos_rows, adr)

    def _v(self, adr: int) -> np.ndarray:
        return self._column(self._qvel_rows, adr)

    def torso_touches_ground(self) -> np.ndarray:
        return self._sensor_rows[:, self._torso_floor] > 0.0

    def com_velocity(self) -> tuple[np.ndarray, np.ndarray]:
        rows = self._sensor_rows
        return rows[:, self._com_vel].copy(), rows[:, self._com_vel + 2].copy()

    def com_offset(self) -> np.ndarray:
        return (self._subtree_com_rows[:, self._torso, 0]
                - self._xpos_rows[:, self._torso, 0])

    def pitch_angular_momentum(self) -> np.ndarray:
        # the batch's subtree_angmom, which the step's sensor stage computed (the model's
        # subtree velocity sensor) from the state that the single env's mj_subtreeVel reads
        return self._angmom_rows[:, self._torso, 1].copy()
