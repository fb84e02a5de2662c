"""Realism in the envs (``realism=``): ``"ideal"`` changes nothing, ``"hardware"`` keeps
every guarantee (pickling, snapshots, the native vector env bit for bit), the task's own
draws do not depend on it, and a bad argument fails at construction, naming itself."""

from __future__ import annotations

import pickle

import gymnasium as gym
import numpy as np
import pytest

import hopper_envs  # noqa: F401  (registers the ids)
from hopper_envs.realism import Delay, Realism, RealismError, hardware
from hopper_envs.tasks import TASKS

IDS = sorted(TASKS)
VECTOR_IDS = sorted(i for i, spec in TASKS.items() if spec.vector_entry_point)


def _actions(env, steps: int, seed: int = 0, n: int | None = None) -> np.ndarray:
    shape = env.action_space.shape if n is None else (n, *env.single_action_space.shape)
    return np.random.default_rng(seed).uniform(-1, 1, (steps, *shape))


def _rollout(env, actions, seed: int = 3):
    obs, info = env.reset(seed=seed)
    out = [(obs.copy(), 0.0, info)]
    for action in actions:
        obs, reward, terminated, truncated, info = env.step(action)
        out.append((obs.copy(), reward, info))
        if terminated or truncated:
            break
    return out


@pytest.mark.parametrize("env_id", IDS)
def test_ideal_is_the_default_and_changes_nothing(env_id):
    plain, ideal = gym.make(env_id), gym.make(env_id, realism=Realism())
    actions = _actions(plain, 200)
    for (o1, r1, i1), (o2, r2, i2) in zip(_rollout(plain, actions), _rollout(ideal, actions)):
        np.testing.assert_array_equal(o1, o2)
        assert r1 == r2 and i1.keys() == i2.keys() and "realism" not in i1
    assert plain.unwrapped.realism.is_ideal and plain.unwrapped.realism_random is None


@pytest.mark.parametrize("env_id", IDS)
def test_hardware_reports_its_draws_and_changes_the_episode(env_id):
    ideal, real = gym.make(env_id), gym.make(env_id, realism="hardware")
    actions = _actions(ideal, 40)
    a, b = _rollout(ideal, actions), _rollout(real, actions)
    info = b[-1][2]["realism"]
    assert "action_delay" in info and 0.001 <= info["action_delay"] <= 0.003
    assert all(0.9 <= v <= 1.1 for k, v in info.items() if k.startswith("strength_"))
    assert any(k.startswith("bias_") for k in info)
    assert not np.array_equal(a[-1][0], b[-1][0])


@pytest.mark.parametrize("env_id", IDS)
def test_the_tasks_draws_do_not_depend_on_realism(env_id):
    """The same seed gives the same command and start state at every realism (the realism
    draws have their own generator): a sweep compares one set of episodes."""
    ideal, real = gym.make(env_id).unwrapped, gym.make(env_id, realism="hardware").unwrapped
    for seed in (5000, 5001):
        ideal.reset(seed=seed)
        real.reset(seed=seed)
        assert ideal.command == real.command
        np.testing.assert_array_equal(ideal.data.qpos, real.data.qpos)
        np.testing.assert_array_equal(ideal.data.qvel, real.data.qvel)


@pytest.mark.parametrize("env_id", IDS)
def test_a_hardware_env_pickles_and_restores_bit_for_bit(env_id):
    env = gym.make(env_id, realism="hardware").unwrapped
    env.reset(seed=11)
    actions = _actions(env, 30)
    for action in actions[:10]:
        env.step(action)
    copy, snapshot = pickle.loads(pickle.dumps(env)), env.snapshot()
    first = [env.step(a)[0] for a in actions[10:]]
    env.restore(snapshot)
    again = [env.step(a)[0] for a in actions[10:]]
    pickled = [copy.step(a)[0] for a in actions[10:]]
    np.testing.assert_array_equal(first, again)
    np.testing.assert_array_equal(first, pickled)


@pytest.mark.parametrize("looped", [False, True], ids=["batch", "looped"])
@pytest.mark.parametrize("env_id", VECTOR_IDS)
def test_the_vector_env_is_n_single_envs_with_hardware(env_id, looped):
    n, steps = 3, 120
    venv = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point",
                        realism="hardware", looped=looped)
    envs = [gym.make(env_id, realism="hardware") for _ in range(n)]
    obs, info = venv.reset(seed=7)
    np.testing.assert_array_equal(obs, [e.reset(seed=7 + k)[0] for k, e in enumerate(envs)])
    ended = [False] * n
    for t, actions in enumerate(_actions(venv, steps, n=n)):
        obs, reward, terminated, truncated, info = venv.step(actions)
        for k, env in enumerate(envs):
            if ended[k]:  # NEXT_STEP: this step reset the sub-env
                first, single = env.reset()
                np.testing.assert_array_equal(obs[k], first, err_msg=f"reset {k} at {t}")
                ended[k] = False
            else:
                o, r, te, tr, single = env.step(actions[k])
                np.testing.assert_array_equal(obs[k], o, err_msg=f"sub-env {k} at {t}")
                assert reward[k] == r and terminated[k] == te and truncated[k] == tr
                ended[k] = te or tr
            assert {key: info["realism"][key][k] for key in single["realism"]} \
                == single["realism"]


def test_the_dc_motor_caps_the_torque_at_speed():
    """The hopper's tail at full command: the ideal motor gives 10 N m at any speed, the
    hardware DC motor (no-load speed 50 rad/s) less as the tail spins up."""
    forces = {}
    for realism in ("ideal", {"motors": hardware("tailed_hopper").motors}):
        env = gym.make("hopper_envs/VerticalHop-v0", realism=realism).unwrapped
        env.reset(seed=0)
        dof, tail = env.model.joint("tail").dofadr[0], env.model.actuator("tail").id
        env.data.qvel[dof] = 20.0
        env.step(np.array([1.0]))
        forces[str(realism)[:5]] = (env.data.actuator_force[tail], env.data.qvel[dof])
    assert forces["ideal"][0] == pytest.approx(10.0)
    force, speed = forces["{'mot"]
    # (the force of the step's last substep, at a speed a substep before the final one)
    assert force == pytest.approx(10.0 * (1 - speed / 50.0), rel=0.01) and force < 7.0


_FH, _TR = "hopper_envs/ForwardHop-v0", "hopper_envs/TailReorient3D-v0"


@pytest.mark.parametrize("env_id, realism, named", [
    (_FH, "lab", "realism='lab': unknown preset"),
    (_FH, {"sensors": {"gyro": {"bias": 0.1}}}, "realism.sensors: unknown key(s) ['gyro']"),
    (_FH, {"motors": {"knee": {"velocity_limit": 5.0}}}, "realism.motors: unknown actuator"),
    (_FH, {"action_delay": {"max_delay": -0.1}}, "max_delay must be a finite number >= 0"),
    (_TR, {"action_delay": {"max_delay": 0.6}}, "reaches the episode's end (0.5 s)"),
    (_TR, {"sensors": {"imu_rate": {"delay": {"max_delay": 0.7}}}}, "reaches the episode's end"),
    (_FH, {"stiffness_scale": (0.9, 1.1)}, "act on position servos"),
])
def test_a_bad_realism_fails_at_construction(env_id, realism, named):
    with pytest.raises(RealismError) as info:
        gym.make(env_id, realism=realism)
    assert named in str(info.value)


def test_an_action_delay_holds_the_command_back():
    env = gym.make("hopper_envs/VerticalHop-v0",
                   realism=Realism(action_delay=Delay(0.004, 0.004))).unwrapped
    env.reset(seed=0)
    tail = env.model.actuator("tail").id
    forces = []
    for _ in range(3):  # 2 ms control steps: the command arrives in the third step
        env.step(np.array([0.5]))
        forces.append(env.data.actuator_force[tail])
    assert forces[0] == 0.0 and forces[1] == 0.0 and forces[2] == pytest.approx(5.0)


@pytest.mark.parametrize("env_id", ["hopper_envs/ForwardHop-v0", "hopper_envs/TailReorient3D-v0"])
def test_reset_options_fix_the_draws_and_replay_an_episode(env_id):
    env = gym.make(env_id, realism="hardware").unwrapped
    _, info = env.reset(seed=1)
    drawn = info["realism"]
    actions = _actions(env, 20)
    first = [env.step(a)[0] for a in actions]
    _, again = env.reset(seed=2, options={"realism": drawn})
    assert again["realism"] == drawn  # every draw fixed: another seed, the same draws
    name = next(k for k in drawn if k.startswith("strength_"))
    _, one = env.reset(seed=1, options={"realism": {name: 0.5}})
    assert one["realism"][name] == 0.5
    assert {k: v for k, v in one["realism"].items() if k != name} \
        == {k: v for k, v in drawn.items() if k != name}
    env.reset(seed=1, options={"realism": drawn})
    np.testing.assert_array_equal(first, [env.step(a)[0] for a in actions])


@pytest.mark.parametrize("options, named", [
    ({"realism": {"strength_knee": 1.0}}, "realism draws ['strength_knee'] unknown"),
    ({"realism": {"action_delay": 0.01}}, "beyond the longest delay"),
    ({"realism": {"action_delay": -0.001}}, "must be a finite number"),
    ({"realism": [1.0]}, "must be a dict of draws"),
])
def test_bad_realism_options_change_nothing(options, named):
    env = gym.make("hopper_envs/ForwardHop-v0", realism="hardware").unwrapped
    env.reset(seed=1)
    env.step(np.zeros(2))
    before = env.snapshot()
    with pytest.raises(RealismError, match=named.replace("[", r"\[").replace("]", r"\]")):
        env.reset(seed=3, options=options)
    after = env.snapshot()
    np.testing.assert_array_equal(before["physics"], after["physics"])
    assert before["np_random"] == after["np_random"]
    with pytest.raises(RealismError, match="realism is ideal"):
        gym.make("hopper_envs/ForwardHop-v0").reset(options={"realism": {}})


def test_the_vector_env_takes_the_same_realism_options():
    venv = gym.make_vec("hopper_envs/ForwardHop-v0", num_envs=2,
                        vectorization_mode="vector_entry_point", realism="hardware")
    _, info = venv.reset(seed=0, options={"realism": {"action_delay": 0.002}})
    np.testing.assert_array_equal(info["realism"]["action_delay"], [0.002, 0.002])
    with pytest.raises(RealismError):
        venv.reset(seed=0, options={"realism": {"strength_knee": 1.0}})
