"""The 3D tail robot's model and its zero-momentum kinematics (eq. (153)-(176))."""

import mujoco
import numpy as np
import pytest

from hopper_envs._assets import load_model
from hopper_envs.analytic import tail3d
from hopper_envs.physics import Tail3DPhysics

SCENE = "tail3d/scene.xml"


@pytest.fixture(scope="module")
def model():
    return load_model(SCENE)


def _set_state(model, data, tail, tail_rate, omega, quat=(1.0, 0.0, 0.0, 0.0)):
    mujoco.mj_resetDataKeyframe(model, data, model.key("flight").id)
    p = Tail3DPhysics(model, data)
    p.set_body_quat(np.asarray(quat) / np.linalg.norm(quat))
    p.set_tail_state(tail)
    data.qvel[6:9] = tail_rate  # tail_pitch, tail_yaw, tail_ext dofs (pinned below)
    data.qvel[3:6] = omega  # free joint: angular velocity in the body frame
    mujoco.mj_forward(model, data)
    return p


def _random_tail(rng):
    return (rng.uniform([-2.2, -2.2, 0.0], [2.2, 2.2, 0.15]), rng.uniform(-5, 5, 3))


def test_tail3d_sizes_and_axes_are_pinned(model):
    assert (model.nq, model.nv, model.nu, model.nsensor, model.nkey) == (10, 9, 3, 3, 2)
    assert [model.joint(i).name for i in range(model.njnt)] == [
        "root", "tail_pitch", "tail_yaw", "tail_ext"]
    assert [model.actuator(i).name for i in range(model.nu)] == [
        "tail_pitch", "tail_yaw", "tail_ext"]
    data = mujoco.MjData(model)
    p = Tail3DPhysics(model, data)
    assert p._v_tail == [6, 7, 8]
    # the DH table's axes: the tail direction of eq. (157) at random joint angles
    rng = np.random.default_rng(0)
    for _ in range(5):
        tail, _ = _random_tail(rng)
        _set_state(model, data, tail, np.zeros(3), np.zeros(3))
        pivot = data.xpos[model.body("body").id]  # d5 = 0: the pivot is at the body centre
        r = (data.site("tail_tip").xpos - pivot)
        np.testing.assert_allclose(r, (0.30 + tail[2]) * tail3d.tail_direction(*tail[:2]),
                                   atol=1e-12)


def _dh(alpha, a, theta, d):
    """Craig's modified DH transform: Rx(alpha) Tx(a) Rz(theta) Tz(d)."""
    ca, sa, ct, st = np.cos(alpha), np.sin(alpha), np.cos(theta), np.sin(theta)
    rx = np.array([[1, 0, 0], [0, ca, -sa], [0, sa, ca]])
    rz = np.array([[ct, -st, 0], [st, ct, 0], [0, 0, 1]])
    out = np.eye(4)
    out[:3, :3] = rx @ rz
    out[:3, 3] = np.array([a, 0, 0]) + rx @ rz @ np.array([0, 0, d])
    return out


def test_dh_table_gives_eq_157():
    """Rows 4-7 of the DH table (figs. 18/20) chain to the tail vector of eq. (157) in
    frame 3, the body frame b."""
    rng = np.random.default_rng(5)
    for _ in range(10):
        th4, th6, length = rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(0.3, 0.45)
        chain = (_dh(np.pi / 2, 0, th4, 0) @ _dh(-np.pi / 2, 0, -np.pi / 2, 0)
                 @ _dh(np.pi / 2, 0, th6, 0) @ _dh(-np.pi / 2, 0, 0, length))
        np.testing.assert_allclose(chain[:3, 3], length * tail3d.tail_direction(th4, th6),
                                   atol=1e-12)


def test_parameters_come_from_the_model(model):
    p = tail3d.Tail3DParameters.from_model(model)
    assert p.body_mass == 2.0 and p.tail_mass == 0.35 and p.tail_length == 0.3
    np.testing.assert_allclose(p.body_inertia, (0.012, 0.012, 0.0048))
    assert p.tail_inertia == pytest.approx(0.001) and p.tail_offset == 0.0
    assert p.reduced_mass == pytest.approx(2.0 * 0.35 / 2.35)


@pytest.mark.parametrize("offset", [0.0, 0.08])
def test_coupling_matrix_is_the_documents_eq_162_for_a_point_tail(offset):
    p = tail3d.Tail3DParameters(2.0, (0.012, 0.012, 0.0048), 0.35, 0.0, 0.3, offset)
    rng = np.random.default_rng(1)
    for _ in range(20):
        pitch, yaw, ext = rng.uniform([-3, -3, 0], [3, 3, 0.15])
        np.testing.assert_allclose(tail3d.coupling_matrix(p, pitch, yaw, ext),
                                   tail3d.seed_coupling_matrix(p, pitch, yaw, ext),
                                   atol=1e-14)


@pytest.mark.parametrize("offset", [0.0, 0.08])
def test_analytic_momentum_and_body_rate_match_mujoco(model, offset):
    """H_b = I_c omega + F theta_dot (+ extension term) equals MuJoCo's momentum about the
    COM; from zero momentum omega_b = -I_c^-1 F theta_dot."""
    model = load_model(SCENE)
    model.body_pos[model.body("tail").id, 2] = offset
    data = mujoco.MjData(model)
    params = tail3d.Tail3DParameters.from_model(model)
    rng = np.random.default_rng(2)
    for _ in range(20):
        tail, rate = _random_tail(rng)
        omega = rng.uniform(-3, 3, 3)
        quat = rng.normal(size=4)
        p = _set_state(model, data, tail, rate, omega, quat)
        h_world = p.angular_momentum()  # subtreeangmom sensor: about the robot's COM
        np.testing.assert_allclose(p.body_rotation().T @ h_world,
                                   tail3d.angular_momentum(params, tail, rate, omega),
                                   atol=1e-12)
        zero = tail3d.body_angular_velocity(params, tail, rate)
        p = _set_state(model, data, tail, rate, zero, quat)
        np.testing.assert_allclose(p.angular_momentum(), 0.0, atol=1e-12)
        if offset == 0.0:
            np.testing.assert_allclose(
                zero, tail3d.body_rate_jacobian(params, *tail) @ rate[:2], atol=1e-12)


def test_body_rate_follows_the_jacobian_through_a_simulated_flight(model):
    """With zero initial momentum and random smooth tail motions the simulated body angular
    velocity equals -I_c^-1 F theta_dot_tail at every step, and the momentum stays zero."""
    data = mujoco.MjData(model)
    params = tail3d.Tail3DParameters.from_model(model)
    rng = np.random.default_rng(3)
    freqs, phases = rng.uniform(0.5, 2.0, (3, 3)), rng.uniform(0, 2 * np.pi, (3, 3))
    amp = np.array([1.2, 1.2, 0.07])
    p = _set_state(model, data, np.array([0.0, 0.0, 0.07]), np.zeros(3), np.zeros(3))
    worst_rate, worst_momentum, scale = 0.0, 0.0, 0.0
    for _ in range(500):  # 0.5 s
        t = data.time
        target = amp * np.sin(2 * np.pi * freqs[0] * t + phases[0]) * np.sin(
            2 * np.pi * freqs[1] * t) + np.array([0.0, 0.0, 0.075])
        data.ctrl[:] = target
        mujoco.mj_step(model, data)
        predicted = tail3d.body_angular_velocity(params, p.tail_state(), p.tail_rates())
        omega = p.body_angular_velocity()
        worst_rate = max(worst_rate, np.abs(omega - predicted).max())
        scale = max(scale, np.abs(omega).max())
        mujoco.mj_forward(model, data)
        worst_momentum = max(worst_momentum, np.abs(p.angular_momentum()).max())
        assert abs(np.linalg.norm(data.qpos[3:7]) - 1.0) < 1e-9  # unit quaternion
    assert scale > 1.0  # the body did turn (rad/s)
    assert worst_rate < 1e-4 * scale, (worst_rate, scale)
    assert worst_momentum < 5e-5, worst_momentum  # kg m^2/s (the tail's is about 0.3)


def test_euler_rate_jacobian_matches_finite_differences(model):
    """J_bt = -Q^-1 I_c^-1 F (eq. (170)) against ZYX Euler angles of the simulated body."""
    data = mujoco.MjData(model)
    params = tail3d.Tail3DParameters.from_model(model)
    quat = np.empty(4)
    mujoco.mju_euler2Quat(quat, np.array([0.3, -0.4, 0.5]), "ZYX")  # yaw, pitch, roll
    tail, rate = np.array([0.4, -0.3, 0.1]), np.array([1.5, -2.0, 0.0])
    p = _set_state(model, data, tail, rate,
                   tail3d.body_angular_velocity(params, tail, rate), quat)

    def euler(q):
        m = np.empty(9)
        mujoco.mju_quat2Mat(m, q)
        m = m.reshape(3, 3)
        return np.array([np.arctan2(m[1, 0], m[0, 0]), -np.arcsin(m[2, 0]),
                         np.arctan2(m[2, 1], m[2, 2])])

    h = 1e-6
    q_plus = p.body_quat().copy()
    mujoco.mju_quatIntegrate(q_plus, p.body_angular_velocity(), h)
    numeric = (euler(q_plus) - euler(p.body_quat())) / h
    roll, pitch = euler(p.body_quat())[2], euler(p.body_quat())[1]
    analytic = tail3d.euler_rate_jacobian(params, tail, roll, pitch) @ rate[:2]
    np.testing.assert_allclose(numeric, analytic, rtol=1e-4, atol=1e-5)


def test_tail_cannot_drive_its_own_axis_at_rest(model):
    params = tail3d.Tail3DParameters.from_model(model)
    for ext in (0.0, 0.15):
        jac = tail3d.body_rate_jacobian(params, 0.0, 0.0, ext)
        np.testing.assert_allclose(jac[2], 0.0, atol=1e-15)  # no z_b row
        assert abs(jac[1, 0]) > 0.5 and abs(jac[0, 1]) > 0.5  # pitch -> y_b, yaw -> x_b


def test_mechanism_kinematics_invert_and_differentiate_to_j_mt():
    rng = np.random.default_rng(4)
    for _ in range(20):
        pitch, yaw, ratio = rng.uniform(-1, 1), rng.uniform(-0.9, 0.9), rng.uniform(0.3, 1.5)
        if abs(0.5 * ratio * np.tan(yaw)) >= 1:
            continue
        phi = tail3d.motor_from_tail(pitch, yaw, ratio)
        np.testing.assert_allclose(tail3d.tail_from_motor(*phi, ratio), (pitch, yaw),
                                   atol=1e-12)
        h = 1e-6
        numeric = np.column_stack([
            (np.subtract(tail3d.motor_from_tail(pitch + h, yaw, ratio), phi)) / h,
            (np.subtract(tail3d.motor_from_tail(pitch, yaw + h, ratio), phi)) / h])
        np.testing.assert_allclose(numeric, tail3d.motor_jacobian(yaw, ratio), rtol=1e-4,
                                   atol=1e-5)


@pytest.mark.parametrize("offset", [0.0, 0.08])
def test_the_kinematics_of_many_tail_states_are_each_states_bit_for_bit(model, offset):
    # (n,) arrays of tail states (a batch's rows, for the 3D tail baseline on arrays) give
    # each state's matrices to the last bit, and the Jacobian is -I_c^-1 F
    params = tail3d.Tail3DParameters.from_model(model)
    params = tail3d.Tail3DParameters(**{**params.__dict__, "tail_offset": offset})
    rng = np.random.default_rng(3)
    pitch, yaw, ext = rng.uniform(-1.2, 1.2, 40), rng.uniform(-1.2, 1.2, 40), \
        rng.uniform(0.0, 0.05, 40)
    for f in (tail3d.tail_vector, tail3d.locked_inertia, tail3d.coupling_matrix,
              tail3d.body_rate_jacobian):
        rows = f(params, pitch, yaw, ext)
        assert rows.shape[0] == 40
        for i in range(40):
            assert np.array_equal(rows[i], f(params, pitch[i], yaw[i], ext[i])), (f, i)
    i_c = tail3d.locked_inertia(params, pitch[0], yaw[0], ext[0])
    f_m = tail3d.coupling_matrix(params, pitch[0], yaw[0], ext[0])
    np.testing.assert_allclose(tail3d.body_rate_jacobian(params, pitch[0], yaw[0], ext[0]),
                               -np.linalg.inv(i_c) @ f_m, rtol=1e-12, atol=1e-14)
