"""Pin the analytic spring-mass (SLIP) relations of ``hopper_envs.analytic.slip`` to the
tailed-hopper MuJoCo model (``assets/tailed_hopper``) and to their own algebra.

Every model change a test needs (zero damping, zero tail mass, point foot, stiffer contact)
is made on the compiled ``MjModel`` inside the test; the MJCF is never edited.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from hopper_envs._assets import load_model
from hopper_envs.analytic import slip
from hopper_envs.physics.tailed_hopper import TailedHopperPhysics

SCENE = "tailed_hopper/scene.xml"
G = slip.GRAVITY


def _qadr(model: mujoco.MjModel, joint: str) -> int:
    return int(model.jnt_qposadr[model.joint(joint).id])


def _vadr(model: mujoco.MjModel, joint: str) -> int:
    return int(model.jnt_dofadr[model.joint(joint).id])


# ---------------------------------------------------------------------------------------
# 1. Passive drop: peak spring compression vs eq. (75)
# ---------------------------------------------------------------------------------------
VERTICAL_LOCKS = ("rootx", "rooty", "hip", "tail", "tail_slide")
DROP_TOLERANCE = 0.03  # relative; measured -2.2 % (0.04 m), -2.5 % (0.08 m), -2.6 % (0.12 m)


def _drop(height: float, damped: bool) -> tuple[float, float, float]:
    """Drop the vertical-only hopper from ``height`` above touchdown and return
    (peak compression, sprung mass, leg stiffness)."""
    model = load_model(SCENE, locked_joints=VERTICAL_LOCKS)
    assert [model.joint(j).name for j in range(model.njnt)] == ["rootz", "leg"]
    if not damped:
        model.dof_damping[:] = 0.0
    data = mujoco.MjData(model)
    physics = TailedHopperPhysics(model, data)
    q_z, q_leg = _qadr(model, "rootz"), _qadr(model, "leg")
    foot = model.geom("foot").id

    # rootz = 0 is the touchdown height: the foot sphere's bottom on the floor at rest length.
    mujoco.mj_resetData(model, data)
    mujoco.mj_kinematics(model, data)
    assert data.geom_xpos[foot][2] - model.geom_size[foot][0] == pytest.approx(0.0, abs=1e-12)

    key = model.key("drop")
    assert key.qpos[q_z] == pytest.approx(0.08) and key.qpos[q_leg] == 0.0
    mujoco.mj_resetDataKeyframe(model, data, key.id)
    data.qpos[q_z] = height
    peak = 0.0
    while data.time < 0.5:  # fall <= 0.16 s, first compression ~0.03 s
        mujoco.mj_step(model, data)
        peak = max(peak, -float(data.qpos[q_leg]))
    # The leg's travel stop (-0.04 m) would cut the compression short; stay clear of it.
    assert peak < physics.leg_compression_limit()
    return peak, physics.sprung_mass(), physics.leg_stiffness()


@pytest.mark.parametrize("height", [0.04, 0.08, 0.12])
def test_undamped_drop_compression_matches_eq75(height):
    """Lossless leg: MuJoCo's peak compression is within 3 % of eq. (75).

    The residual (MuJoCo compresses ~2.2-2.6 % less) comes from the soft foot contact and the
    6 g unsprung foot, whose landing energy eq. (75) does not see.
    """
    peak, mass, k = _drop(height, damped=False)
    assert mass == pytest.approx(2.37)  # torso 2.0 + thigh 0.01 + tail 0.36, without the foot
    predicted = slip.drop_compression(mass, k, height)
    assert abs(peak / predicted - 1.0) <= DROP_TOLERANCE, (peak, predicted)


@pytest.mark.parametrize("height", [0.04, 0.12])
def test_damped_drop_compresses_visibly_less(height):
    """With the model's 12 N s/m leg damping the peak falls outside the 3 % band (measured
    -8.8 % to -9.1 %), so the undamped test above does tell losses apart."""
    peak, mass, k = _drop(height, damped=True)
    predicted = slip.drop_compression(mass, k, height)
    assert peak < (1.0 - DROP_TOLERANCE) * predicted, (peak, predicted)


# ---------------------------------------------------------------------------------------
# eq. (75) algebra
# ---------------------------------------------------------------------------------------
def test_apex_from_compression_inverts_drop_compression():
    mass, k = 2.37, 6000.0
    # Zero height: the spring must reach twice its static deflection m g / k.
    assert slip.drop_compression(mass, k, 0.0) == pytest.approx(2 * mass * G / k, rel=1e-12)
    for height in (0.0, 0.01, 0.08, 0.3, 1.0):
        dw = slip.drop_compression(mass, k, height)
        # energy balance of eq. (75): m g (H + dw) = k dw^2 / 2
        assert mass * G * (height + dw) == pytest.approx(0.5 * k * dw * dw, rel=1e-12)
        assert slip.apex_from_compression(mass, k, dw) == pytest.approx(height, abs=1e-12)
    # and the other way round, on the branch dw >= 2 m g / k (apex above touchdown)
    for dw in (2 * mass * G / k, 0.01, 0.03, 0.05):
        apex = slip.apex_from_compression(mass, k, dw)
        assert slip.drop_compression(mass, k, apex) == pytest.approx(dw, rel=1e-12)


# ---------------------------------------------------------------------------------------
# 2. Energy pumping limit cycle (sec. 4)
# ---------------------------------------------------------------------------------------
OMEGA, BETA, EPS, TARGET = 50.0, 0.05, 0.002, 0.02
# omega dt = 0.005. PumpedOscillator holds tau over each RK4 step even when sample_time=0,
# which moves the norm by ~1e-4 relative at this dt (measured), far inside the 2 % band.
PUMP_DT = 1e-4
PERIOD = 2.0 * math.pi / OMEGA


def _oscillator() -> slip.PumpedOscillator:
    k_t = slip.pumping_gain(TARGET, BETA, OMEGA, EPS)
    assert k_t == pytest.approx(2 * BETA * OMEGA**2 * (TARGET + EPS))
    assert slip.limit_cycle_norm(k_t, BETA, OMEGA, EPS) == pytest.approx(TARGET, rel=1e-12)
    return slip.PumpedOscillator(omega=OMEGA, beta=BETA, k_t=k_t, epsilon=EPS)


def _norms_over_last_periods(states: np.ndarray, periods: int) -> np.ndarray:
    n = int(round(periods * PERIOD / PUMP_DT))
    return np.hypot(states[-n:, 0], states[-n:, 1])


@pytest.mark.parametrize("x1_0", [0.002, 0.05], ids=["from_small", "from_large"])
def test_pumping_converges_to_limit_cycle(x1_0):
    """Continuous pumping drives ||x|| to ||x||* = 0.02 m from 10x below and 2.5x above.

    Near ||x||* the norm relaxes with a time constant of ~0.44 s. Over the last 4 periods
    (0.5 s) of a 4 s run it stays within 2 % of ||x||* (measured: between -0.04 % and
    -0.005 % from below, between +0.01 % and +0.06 % from above).
    """
    states = _oscillator().simulate((x1_0, 0.0), duration=4.0, sample_time=0.0, dt=PUMP_DT)
    norms = _norms_over_last_periods(states, periods=4)
    assert np.max(np.abs(norms / TARGET - 1.0)) <= 0.02, (norms.min(), norms.max())


def test_sampled_pumping_settles_lower():
    """Zero-order hold delays the pumping force, so the settled norm shrinks with the sample
    time (fig. 13): 5 ms < 1 ms <= continuous. Measured, relative to ||x||*: -0.97 %,
    -0.015 %, +0.003 %. Started on the continuous limit cycle so 2.5 s settle each
    run; the norm is averaged over whole periods because sampling makes it ripple."""
    osc = _oscillator()
    settled = {}
    for sample_time in (0.0, 1e-3, 5e-3):
        states = osc.simulate((TARGET, 0.0), duration=2.5, sample_time=sample_time, dt=PUMP_DT)
        settled[sample_time] = float(np.mean(_norms_over_last_periods(states, periods=6)))
    assert settled[5e-3] < settled[1e-3] <= settled[0.0], settled
    assert abs(settled[0.0] / TARGET - 1.0) <= 0.02


# ---------------------------------------------------------------------------------------
# 3. Stance equations (7)-(8) vs MuJoCo accelerations
# ---------------------------------------------------------------------------------------
PLANAR_LOCKS = ("tail", "tail_slide")
FOOT_RADIUS = 1e-4  # m, point foot (see _stance_model)
PENETRATION = 1e-6  # m, just enough for the contact to be active
L_DDOT_TOL = 0.005  # of the spring term k/m |l - l0|; measured <= 1e-4 of it
THETA_DDOT_TOL = 0.01  # of (g |sin theta| + 2 |l_dot theta_dot|) / l; measured <= 0.36 %

# (theta, l - l0, l_dot, theta_dot, body pitch, body pitch rate): the body's own pitch is
# arbitrary, the leg angle in the world is theta = pitch + hip.
STANCE_CASES = [
    (0.20, -0.020, -0.3, 2.0, 0.1, 0.5),
    (-0.30, -0.010, 0.5, -3.0, -0.2, -1.0),
    (0.35, -0.030, 0.2, 4.0, 0.3, 2.0),
    (0.10, -0.005, -0.8, 1.0, 0.0, 0.0),
    (-0.15, -0.025, 0.0, -2.0, 0.05, -0.3),
]


def _stance_model() -> tuple[mujoco.MjModel, mujoco.MjData]:
    """Planar hopper reduced to the SLIP: body = point mass at the hip on a massless leg.

    * tail locked and massless, so the body's mass centre is the hip: with zero hip torque
      the body's rotational inertia then decouples from the leg;
    * all damping zero (eq. (7)-(8) are lossless);
    * foot sphere shrunk to a point (radius 10 mm -> 0.1 mm) so it pivots about a fixed
      point instead of rolling (rolling moves the pivot by r theta, 5 % of l);
    * foot-floor impedance raised to MuJoCo's maximum (0.9999 instead of 0.9-0.95). The
      SLIP pins the foot; a soft contact lets the 6 g foot accelerate, and the leg link
      (16 g) passes part of that to the body. With the default impedance this alone puts
      theta_ddot off by up to 13 %.
    """
    model = load_model(SCENE, locked_joints=PLANAR_LOCKS)
    assert [model.joint(j).name for j in range(model.njnt)] == [
        "rootx", "rootz", "rooty", "hip", "leg"]
    data = mujoco.MjData(model)
    for body in ("tail", "tail_mass"):
        b = model.body(body).id
        model.body_mass[b] = 0.0
        model.body_inertia[b] = 0.0
    model.dof_damping[:] = 0.0
    model.dof_armature[:] = 0.0  # the hip motor's reflected inertia is not part of the SLIP
    foot = model.geom("foot").id
    model.geom_size[foot][0] = FOOT_RADIUS
    model.geom_rbound[foot] = FOOT_RADIUS
    for geom in (foot, model.geom("floor").id):
        model.geom_solimp[geom][:2] = 0.9999
    mujoco.mj_setConst(model, data)  # recomputes body_subtreemass after the mass change
    torso = model.body("torso").id
    assert np.allclose(model.body_ipos[torso], 0.0)  # torso mass centre at the hip
    return model, data


@pytest.mark.parametrize("case", STANCE_CASES)
def test_stance_accelerations_match_mujoco(case):
    """eq. (7)-(8) give the polar accelerations of the sprung mass about the pinned foot.

    Conventions, worked out from the MJCF: the hip is the torso origin; the leg points along
    R_y(phi) (0, 0, -1) = (-sin phi, 0, -cos phi) with phi = pitch + hip, so the hip sits at
    l (sin phi, cos phi) from the foot and falls towards +x for phi > 0: the SLIP theta is
    phi. The slide axis is (0, 0, -1), so l = l0 + q_leg.

    The comparison uses the hip's acceleration (qacc of rootx, rootz) in the foot's polar
    frame, l_ddot = a.e_l + l theta_dot^2 and theta_ddot = (a.e_theta - 2 l_dot theta_dot)/l.
    MuJoCo's joint accelerations qacc[leg] and qacc[rooty] + qacc[hip] are these minus
    the foot's acceleration, and even with the stiffest contact that acceleration is
    1-3 m/s^2 (with the default contact, ~1300 m/s^2 into the floor: qacc[leg] is then 21x
    the spring term). That is contact softness on the 6 g foot, not SLIP dynamics, so the
    joint accelerations cannot be held to a few percent.

    Tolerances: l_ddot within 0.5 % of the spring term k/m |l - l0| (measured <= 0.01 %);
    theta_ddot within 1 % of (g |sin theta| + 2 |l_dot theta_dot|) / l, the size of the
    terms it is made of (measured <= 0.36 %). What is left over comes from the 16 g leg
    link (0.8 % of the sprung mass) and the foot's residual acceleration.
    """
    theta, deflection, l_dot, theta_dot, pitch, pitch_rate = case
    model, data = _stance_model()
    physics = TailedHopperPhysics(model, data)
    mass, k = physics.sprung_mass(), physics.leg_stiffness()
    assert mass == pytest.approx(2.01)  # torso 2.0 + thigh 0.01: the tail is gone

    # Rest length: hip (torso origin) to the foot centre (site "foot") at q_leg = 0.
    mujoco.mj_resetData(model, data)
    mujoco.mj_kinematics(model, data)
    l0 = float(np.linalg.norm(data.site("foot").xpos - data.body("torso").xpos))
    assert l0 == pytest.approx(0.19)
    length = l0 + deflection

    e_l = np.array([math.sin(theta), math.cos(theta)])  # foot -> hip, (x, z)
    e_t = np.array([math.cos(theta), -math.sin(theta)])  # direction of increasing theta
    hip_velocity = l_dot * e_l + length * theta_dot * e_t  # the foot is at rest

    mujoco.mj_resetData(model, data)
    data.qpos[_qadr(model, "rootx")] = 0.0
    # foot centre at z = radius - penetration; the torso origin is 0.2 m up at rootz = 0
    data.qpos[_qadr(model, "rootz")] = (FOOT_RADIUS - PENETRATION + length * math.cos(theta)
                                        - float(model.body("torso").pos[2]))
    data.qpos[_qadr(model, "rooty")] = pitch
    data.qpos[_qadr(model, "hip")] = theta - pitch
    data.qpos[_qadr(model, "leg")] = deflection
    data.qvel[_vadr(model, "rootx")] = hip_velocity[0]
    data.qvel[_vadr(model, "rootz")] = hip_velocity[1]
    data.qvel[_vadr(model, "rooty")] = pitch_rate
    data.qvel[_vadr(model, "hip")] = theta_dot - pitch_rate
    data.qvel[_vadr(model, "leg")] = l_dot
    mujoco.mj_forward(model, data)

    # The state is what the conventions above say: the foot is where the SLIP puts it,
    # at rest, and the only contact is foot-floor.
    foot_pos = data.site("foot").xpos
    assert foot_pos[0] == pytest.approx(-length * math.sin(theta), abs=1e-12)
    assert foot_pos[2] == pytest.approx(FOOT_RADIUS - PENETRATION, abs=1e-12)
    foot_vel = np.zeros(6)
    mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_SITE, model.site("foot").id,
                             foot_vel, 0)
    assert np.allclose(foot_vel[3:], 0.0, atol=1e-12)
    assert data.ncon == 1
    contact_geoms = {int(data.contact[0].geom1), int(data.contact[0].geom2)}
    assert contact_geoms == {model.geom("foot").id, model.geom("floor").id}

    hip_acc = np.array([data.qacc[_vadr(model, "rootx")], data.qacc[_vadr(model, "rootz")]])
    l_ddot_mj = float(hip_acc @ e_l) + length * theta_dot**2
    theta_ddot_mj = (float(hip_acc @ e_t) - 2.0 * l_dot * theta_dot) / length

    l_ddot, theta_ddot = slip.stance_accelerations(length, l_dot, theta, theta_dot,
                                                   mass, k, l0)
    spring_term = k / mass * abs(deflection)
    theta_terms = (G * abs(math.sin(theta)) + 2.0 * abs(l_dot * theta_dot)) / length
    assert abs(l_ddot_mj - l_ddot) <= L_DDOT_TOL * spring_term, (l_ddot_mj, l_ddot)
    assert abs(theta_ddot_mj - theta_ddot) <= THETA_DDOT_TOL * theta_terms, (
        theta_ddot_mj, theta_ddot)


def test_stance_cases_resolve_every_term():
    """Each term of eq. (7)-(8) is at least 5x the tolerance in some case, so dropping it or
    flipping its sign (or the printed eq. (8)'s l in place of l_dot) fails the test above."""
    l0 = 0.19
    mass, k = 2.01, 6000.0
    best = {"l theta_dot^2": 0.0, "g cos theta": 0.0, "spring": 0.0,
            "g sin theta / l": 0.0, "2 l_dot theta_dot / l": 0.0, "eq. (8) as printed": 0.0}
    for theta, deflection, l_dot, theta_dot, _, _ in STANCE_CASES:
        length = l0 + deflection
        l_tol = L_DDOT_TOL * k / mass * abs(deflection)
        t_tol = THETA_DDOT_TOL * (G * abs(math.sin(theta))
                                  + 2.0 * abs(l_dot * theta_dot)) / length
        best["l theta_dot^2"] = max(best["l theta_dot^2"], length * theta_dot**2 / l_tol)
        best["g cos theta"] = max(best["g cos theta"], G * math.cos(theta) / l_tol)
        best["spring"] = max(best["spring"], k / mass * abs(deflection) / l_tol)
        best["g sin theta / l"] = max(best["g sin theta / l"],
                                      G * abs(math.sin(theta)) / length / t_tol)
        best["2 l_dot theta_dot / l"] = max(best["2 l_dot theta_dot / l"],
                                            2 * abs(l_dot * theta_dot) / length / t_tol)
        best["eq. (8) as printed"] = max(best["eq. (8) as printed"],
                                         2 * abs((length - l_dot) * theta_dot) / length / t_tol)
    assert all(ratio >= 5.0 for ratio in best.values()), best
