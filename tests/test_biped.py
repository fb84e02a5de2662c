"""RABBIT (BipedWalkHZD-v0): the analytic model against MuJoCo, the impact map, the zero
dynamics, the stored gaits' Poincaré fixed points, the HZD controller, pushes and
randomisation."""

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import hopper_envs  # noqa: F401
from hopper_envs.baselines import make_baseline
from hopper_envs.baselines.hzd import _generated as gen
from hopper_envs.baselines.hzd import poincare
from hopper_envs.baselines.hzd.controller import HZDGains, hzd_torque
from hopper_envs.baselines.hzd.design import evaluate
from hopper_envs.baselines.hzd.gait import C, GAITS, Gait, gait_for_speed, load_gaits
from hopper_envs.baselines.hzd.model import (NOMINAL, RELABEL, RabbitModel, mujoco_from_pinned,
                                 pinned_from_mujoco)
from hopper_envs._assets import load_model
from hopper_envs.envs.biped_walk import NOMINAL_PHASE_RANGE

ENV = "hopper_envs/BipedWalkHZD-v0"
PERTURBED = "hopper_envs/BipedWalkHZDPerturbed-v0"


@pytest.fixture(scope="module")
def mj():
    model = load_model("rabbit/scene.xml")
    return model, mujoco.MjData(model)


@pytest.fixture(scope="module")
def rabbit():
    return RabbitModel()


@pytest.fixture(scope="module")
def gait():
    return Gait.load(GAITS / "walk_0.80.json")


def _random_states(n, seed=0):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        qpos = rng.uniform(-1.2, 1.2, 7)
        qpos[1] = 3.0  # high above the floor: no contact
        yield qpos, rng.uniform(-3, 3, 7)


def test_mjcf_parameters_are_the_published_rabbit_set(mj):
    model, _ = mj
    for link, mass, inertia, com in (("torso", NOMINAL.m_torso, NOMINAL.I_torso,
                                      NOMINAL.c_torso),
                                     ("femur1", NOMINAL.m_femur, NOMINAL.I_femur,
                                      -NOMINAL.c_femur),
                                     ("tibia2", NOMINAL.m_tibia, NOMINAL.I_tibia,
                                      -NOMINAL.c_tibia)):
        body = model.body(link)
        assert body.mass[0] == pytest.approx(mass)
        assert body.inertia[1] == pytest.approx(inertia)
        assert body.ipos[2] == pytest.approx(com)
    assert model.body("tibia1").pos[2] == pytest.approx(-NOMINAL.L_femur)
    assert model.site("foot1").pos[2] == pytest.approx(-NOMINAL.L_tibia)
    hinge = [model.joint(n).dofadr[0] for n in ("hip1", "knee1", "hip2", "knee2")]
    np.testing.assert_allclose(model.dof_armature[hinge], 50 ** 2 * 3.32e-4)
    np.testing.assert_allclose(model.actuator_ctrlrange, [[-150, 150]] * 4)


def test_extended_mass_matrix_and_bias_equal_mujoco(mj, rabbit):
    model, data = mj
    for qpos, qvel in _random_states(20):
        data.qpos[:], data.qvel[:] = qpos, qvel
        mujoco.mj_forward(model, data)
        assert data.ncon == 0
        full = np.zeros((7, 7))
        mujoco.mj_fullM(model, data, full)
        np.testing.assert_allclose(rabbit.extended_mass_matrix(qpos), full, atol=1e-10)
        np.testing.assert_allclose(rabbit.extended_bias(qpos, qvel), data.qfrc_bias,
                                   atol=1e-9)


def test_pinned_model_equals_mujoco_projected_on_the_stance_foot(mj, rabbit):
    """With the stance foot pinned, q_e = (hip(q), q) and q_e_dot = T q_dot: the pinned
    D = T^T M T and H = T^T (qfrc_bias + M T_dot q_dot), M and qfrc_bias from MuJoCo."""
    model, data = mj
    for stance in (0, 1):
        for qpos, qvel in _random_states(10, seed=stance + 1):
            q, qd = pinned_from_mujoco(qpos, qvel, stance)
            qpos, qvel = mujoco_from_pinned(rabbit, q, qd, stance, 0.0, 3.0)
            data.qpos[:], data.qvel[:] = qpos, qvel
            mujoco.mj_forward(model, data)
            full = np.zeros((7, 7))
            mujoco.mj_fullM(model, data, full)
            index = [0, 1, *([2, 3, 4, 5, 6] if stance == 0 else [2, 5, 6, 3, 4])]
            M, bias = full[np.ix_(index, index)], data.qfrc_bias[index]
            T = np.vstack([gen.pinned_hip_jacobian(q, rabbit.p), np.eye(5)])
            t_dot_qd = np.concatenate([gen.pinned_hip_jacobian_dot(q, qd, rabbit.p)[:, 0],
                                       np.zeros(5)])
            np.testing.assert_allclose(rabbit.mass_matrix(q), T.T @ M @ T, atol=1e-10)
            np.testing.assert_allclose(rabbit.bias(q, qd), T.T @ (bias + M @ t_dot_qd),
                                       atol=1e-9)
            foot = data.site_xpos[model.site(f"foot{stance + 1}").id][[0, 2]]
            swing = data.site_xpos[model.site(f"foot{2 - stance}").id][[0, 2]]
            np.testing.assert_allclose(foot, [0.0, 3.0], atol=1e-12)
            np.testing.assert_allclose(swing - foot, rabbit.swing_foot(q), atol=1e-12)


def _angular_momentum_about(model, data, point):
    """Links' angular momentum about ``point`` (y component), from MuJoCo's subtree
    momentum about the COM."""
    mujoco.mj_forward(model, data)
    mujoco.mj_subtreeVel(model, data)
    torso = model.body("torso").id
    com, mass = data.subtree_com[torso], model.body_subtreemass[torso]
    velocity = data.subtree_linvel[torso]
    return data.subtree_angmom[torso][1] + mass * np.cross(com - point, velocity)[1]


def test_impact_conserves_angular_momentum_about_the_impact_point(mj, rabbit, gait):
    model, data = mj
    rng = np.random.default_rng(3)
    for _ in range(10):
        q, dq, _ = gait.configuration(gait.theta_minus)
        q = q + rng.normal(0, 0.02, 5)
        qd = dq * 1.2 + rng.normal(0, 0.3, 5)
        before = mujoco_from_pinned(rabbit, q, qd, 0)
        after_e = rabbit.impact_extended(q, qd)
        data.qpos[:], data.qvel[:] = before
        foot = rabbit.swing_foot(q)
        point = np.array([foot[0], 0.0, foot[1]])
        l_before = _angular_momentum_about(model, data, point)
        data.qvel[:2] = after_e[:2]
        data.qvel[2:] = after_e[2:]
        l_after = _angular_momentum_about(model, data, point)
        assert l_after == pytest.approx(l_before, rel=1e-9, abs=1e-9)
        # the impacting foot stops; relabelled, it is the new stance foot
        swing_velocity = gen.feet_jacobian(q, rabbit.p)[2:4] @ after_e[2:] + after_e[:2]
        np.testing.assert_allclose(swing_velocity, 0.0, atol=1e-10)
        q_plus, qd_plus, _ = rabbit.impact(q, qd)
        np.testing.assert_allclose(rabbit.hip_velocity(q_plus, qd_plus), after_e[:2],
                                   atol=1e-10)
    np.testing.assert_array_equal(RELABEL @ RELABEL, np.eye(5))


def test_zero_dynamics_kappas_match_the_full_model(rabbit, gait):
    """On y = 0 the full closed loop gives theta_dot = kappa_1 sigma and sigma_dot =
    kappa_2 (sigma the angular momentum about the stance foot)."""
    def rhs(t, x):
        u = hzd_torque(rabbit, gait, x[:5], x[5:], HZDGains())
        return np.concatenate([x[5:], rabbit.acceleration(x[:5], x[5:], u)])

    h = 1e-4
    for theta in np.linspace(gait.theta_plus + 0.05, gait.theta_minus - 0.05, 5):
        q, qd = gait.state(theta, 1.3)
        sigma = rabbit.angular_momentum_about_stance(q, qd)
        k1, k2 = gait.kappa(rabbit, theta)
        assert C @ qd == pytest.approx(k1 * sigma, rel=1e-10)
        x0 = np.concatenate([q, qd])
        ends = [solve_ivp(rhs, (0, s * h), x0, rtol=1e-11, atol=1e-12).y[:, -1]
                for s in (1, -1)]
        sigmas = [rabbit.angular_momentum_about_stance(e[:5], e[5:]) for e in ends]
        assert (sigmas[0] - sigmas[1]) / (2 * h) == pytest.approx(k2, rel=1e-5, abs=1e-6)
        y, _ = gait.outputs(ends[0][:5], ends[0][5:])
        assert np.abs(y).max() < 1e-8


def test_stored_gaits_are_fixed_points_of_the_return_map_with_stable_eigenvalues(rabbit):
    gaits = load_gaits()
    assert len(gaits) >= 3
    for g in gaits:
        assert g.command.startswith("python -m baselines.hzd.design --speed")
        assert g.report["feasible"]
        x = poincare.designed_state(rabbit, g)
        x_next, step_time, _ = poincare.step(rabbit, g, x)
        assert np.abs(x_next - x).max() < 1e-3
        assert step_time == pytest.approx(g.report["step_time_s"], rel=2e-3)
        assert g.report["fixed_point_residual"] < 1e-8
        assert g.report["max_abs_eigenvalue"] < 1.0
        assert g.report["delta2"] < 1.0
        assert g.report["max_abs_eigenvalue"] == pytest.approx(g.report["delta2"], abs=0.01)


def test_design_evaluation_reproduces_the_stored_gait(rabbit):
    for g in load_gaits():
        e = evaluate(rabbit, np.asarray(g.report["decision_vector"]))
        assert e["speed"] == pytest.approx(g.speed, abs=1e-6)
        assert e["ineq"].min() > -1e-6
        np.testing.assert_allclose(e["gait"].alpha, g.alpha, atol=1e-12)


def test_interpolated_gait_lies_between_its_neighbours():
    a, b = Gait.load(GAITS / "walk_0.70.json"), Gait.load(GAITS / "walk_0.80.json")
    mid = gait_for_speed(0.75)
    np.testing.assert_allclose(mid.alpha, 0.5 * (a.alpha + b.alpha))
    assert gait_for_speed(0.1).speed == load_gaits()[0].speed


def test_gait_start_keyframe_and_phase_range_are_the_stored_fixed_point(mj, rabbit, gait):
    model, _ = mj
    x = np.asarray(gait.report["fixed_point"])
    qpos, qvel = mujoco_from_pinned(rabbit, x[:5], x[5:], 0, 0.0,
                                    model.geom("foot1").size[0])
    key = model.key("gait_start")
    np.testing.assert_allclose(key.qpos, qpos, atol=1e-6)
    np.testing.assert_allclose(key.qvel, qvel, atol=1e-6)
    np.testing.assert_allclose(NOMINAL_PHASE_RANGE, (gait.theta_plus, gait.theta_minus),
                               atol=1e-6)


def test_controller_keeps_the_outputs_near_zero_on_the_nominal_gait():
    env = gym.make(ENV)
    env.reset(seed=0, options={"target_speed": 0.8})
    u = env.unwrapped
    controller = make_baseline(ENV, u)
    worst, stance = 0.0, []
    for _ in range(int(2.0 / u.dt)):
        _, _, terminated, _, info = env.step(controller.act(u))
        assert not terminated
        y, _ = controller.outputs(u)
        worst = max(worst, np.abs(y).max())
        stance.append(info["stance_leg"])
    assert info["step_count"] >= 2 and len(set(stance)) == 2
    assert worst < 0.03  # rad


def test_pushes_are_drawn_and_reported():
    env = gym.make(ENV, push_force_range=(50.0, 60.0), push_interval_range=(0.3, 0.4))
    env.reset(seed=0)
    forces = []
    for _ in range(int(1.5 / env.unwrapped.dt)):
        _, _, _, _, info = env.step(np.zeros(4, np.float32))
        forces.append(info["push_force"])
        assert env.unwrapped.data.xfrc_applied[env.unwrapped.physics.torso_body, 0] \
            == info["push_force"]
    pushed = [abs(f) for f in forces if f != 0]
    assert pushed and all(50 <= f <= 60 for f in pushed) and info["push_count"] >= 3


def test_domain_randomisation_draws_around_nominal_and_keeps_the_start_state():
    env = gym.make(PERTURBED)
    nominal = gym.make(ENV)
    _, base = nominal.reset(seed=0)
    draws = []
    for seed in range(4):
        obs, info = env.reset(seed=seed)
        draws.append(info["dr_torso_mass"])
        assert 0.85 * 12 <= info["dr_torso_mass"] <= 1.15 * 12
        assert 0.5 <= info["dr_friction"] <= 1.0
        assert info["hip_height"] > 0.7  # the gait_start keyframe, not qpos0
        assert info["total_mass"] == pytest.approx(sum(
            info[f"dr_{n}_mass"] for n in ("torso", "femur1", "tibia1", "femur2", "tibia2")))
    assert len(set(draws)) == 4
    assert base["dr_torso_mass"] == 12.0 and base["dr_friction"] == pytest.approx(0.9)


def test_an_episode_without_a_step_for_stall_time_ends_as_stalled():
    from hopper_envs.envs.biped_walk import episode_metrics
    from hopper_envs.tasks import task

    env = gym.make(ENV, stall_time=0.3)
    env.reset(seed=0, options={"target_speed": 0.8})
    u = env.unwrapped
    controller = make_baseline(ENV, u)
    steps = []
    for _ in range(int(1.0 / u.dt)):
        _, reward, terminated, _, info = env.step(controller.act(u))
        steps.append({k: info[k] for k in task(ENV).metric_info_keys})
        if terminated:
            break
    assert terminated and info["stalled"] and not info["fallen"]
    assert 0.3 < info["time"] < 0.3 + 2 * u.dt and info["step_count"] == 0
    assert info["reward_alive"] == 0.0
    # the episode's metrics tell the stall from a fall; an episode that ran its time
    # did not stall, whatever its last step says
    metrics = episode_metrics(steps, truncated_or_full=False)
    assert metrics["stalled"] == 1.0 and metrics["falls"] == 1.0
    assert episode_metrics(steps, truncated_or_full=True)["stalled"] == 0.0
    with pytest.raises(ValueError, match="stall_time"):
        gym.make(ENV, stall_time=0.0)


def test_the_fall_penalty_costs_the_step_that_ends_the_episode_early():
    # a stall and a fall both end the episode early: each costs fall_penalty on its last
    # step, and no step before it; at the default penalty the term is 0 and the rewards
    # are those without it
    def run(actions, **kwargs):
        env = gym.make(ENV, **kwargs)
        env.reset(seed=0, options={"target_speed": 0.8})
        u, out = env.unwrapped, []
        controller = make_baseline(ENV, u)
        for _ in range(int(1.0 / u.dt)):
            action = controller.act(u) if actions is None else actions
            _, reward, terminated, _, info = env.step(action)
            out.append((reward, info))
            if terminated:
                break
        return out

    stall = run(None, stall_time=0.3, fall_penalty=50.0)
    fall = run(np.ones(4, dtype=np.float32), fall_penalty=50.0)
    assert stall[-1][1]["stalled"] and fall[-1][1]["fallen"] and not fall[-1][1]["stalled"]
    for steps in (stall, fall):
        assert steps[-1][1]["reward_fall"] == -50.0
        assert all(info["reward_fall"] == 0.0 for _, info in steps[:-1])
        assert all(reward == pytest.approx(sum(v for k, v in info.items()
                                                if k.startswith("reward_")))
                   for reward, info in steps)
    plain = run(None, stall_time=0.3)
    assert [r for r, _ in plain[:-1]] == [r for r, _ in stall[:-1]]
    assert len(plain) == len(stall) and plain[-1][0] == pytest.approx(stall[-1][0] + 50.0)
    assert plain[-1][1]["reward_fall"] == 0.0
    with pytest.raises(ValueError, match="fall_penalty"):
        gym.make(ENV, fall_penalty=-1.0)


def test_the_analytic_torque_limit_is_the_actuators():
    from hopper_envs.baselines.hzd.model import ACTUATOR_TORQUE_LIMIT

    model = load_model("rabbit/scene.xml")
    np.testing.assert_array_equal(model.actuator_ctrlrange[:, 1], ACTUATOR_TORQUE_LIMIT)


def test_pinned_state_and_leg_swap_accessors():
    from hopper_envs.physics.rabbit import ACTUATED, LEG_SWAP, swap_legs

    env = gym.make("hopper_envs/BipedWalkHZD-v0")
    u = env.unwrapped
    env.reset(seed=4)
    for _ in range(20):
        env.step(env.action_space.sample())
    for stance in (0, 1):
        q, qd = u.physics.pinned_state(stance)
        q_ref, qd_ref = pinned_from_mujoco(u.data.qpos, u.data.qvel, stance)
        np.testing.assert_array_equal(q, q_ref)
        np.testing.assert_array_equal(qd, qd_ref)
        hip, knee = u.physics.leg_joint_angles(stance)
        assert (hip, knee) == (q[1], q[2])
    assert [ACTUATED[i] for i in LEG_SWAP] == ["hip2", "knee2", "hip1", "knee1"]
    np.testing.assert_array_equal(swap_legs([1.0, 2.0, 3.0, 4.0]), [3.0, 4.0, 1.0, 2.0])
    np.testing.assert_array_equal(swap_legs(np.arange(8).reshape(2, 4)),
                                  [[2, 3, 0, 1], [6, 7, 4, 5]])
    np.testing.assert_array_equal(u.physics.actuator_limits(), [150.0] * 4)


def test_info_reports_the_models_gravity_for_the_cost_of_transport():
    env = gym.make("hopper_envs/BipedWalkHZD-v0")
    _, info = env.reset(seed=0)
    assert info["gravity"] == 9.81 == -env.unwrapped.model.opt.gravity[2]


def test_generated_model_over_rows_is_each_state_bit_for_bit():
    """``baselines.hzd.rows.over_rows``: the generated D(q) and H(q, q_dot) on a batch's
    rows equal the single state's, to the last bit (Python's x ** 2 and math.cos/sin, not
    numpy's, in both)."""
    from hopper_envs.baselines.hzd.rows import over_rows

    rng = np.random.default_rng(3)
    q, qd = rng.uniform(-1.5, 1.5, (200, 5)), rng.uniform(-6.0, 6.0, (200, 5))
    p = RabbitModel().p
    mass = over_rows(gen.pinned_mass_matrix)(q, p)
    bias = over_rows(gen.pinned_bias)(q, qd, p)
    assert mass.shape == (200, 5, 5) and bias.shape == (200, 5, 1)
    assert np.array_equal(mass, [gen.pinned_mass_matrix(x, p) for x in q])
    assert np.array_equal(bias, [gen.pinned_bias(x, v, p) for x, v in zip(q, qd)])
