"""The generic battery, parametrised over every registered environment."""

import pickle
import warnings

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env

STEPS = 300


def _rollout(env, seed, actions, options=None):
    obs, info = env.reset(seed=seed, options=options)
    out = [obs]
    rewards = []
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append(obs)
        rewards.append(r)
        if term or trunc:
            break
    return np.array(out), np.array(rewards)


def _actions(env, n=STEPS, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform(-1, 1, size=(n,) + env.action_space.shape).astype(np.float32)


def _physics_state(env):
    u = env.unwrapped
    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    state = np.empty(mujoco.mj_stateSize(u.model, spec))
    mujoco.mj_getState(u.model, u.data, state, spec)
    return state


def test_gymnasium_env_checker_passes_without_warnings(env_id):
    env = gym.make(env_id).unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check_env(env, skip_render_check=True)


def test_sb3_env_checker_passes_without_warnings(env_id):
    from stable_baselines3.common.env_checker import check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(gym.make(env_id).unwrapped, warn=True)


def test_same_seed_and_actions_give_identical_trajectories(env_id):
    a, b = gym.make(env_id), gym.make(env_id)
    actions = _actions(a)
    obs_a, rew_a = _rollout(a, 3, actions)
    _rollout(b, 99, _actions(b, seed=1))  # other episodes on the same instance first
    _rollout(b, 7, actions)
    obs_b, rew_b = _rollout(b, 3, actions)
    np.testing.assert_array_equal(obs_a, obs_b)
    np.testing.assert_array_equal(rew_a, rew_b)


def test_different_seeds_give_different_initial_states(env):
    first, _ = env.reset(seed=0)
    second, _ = env.reset(seed=1)
    assert not np.array_equal(first, second)


def test_observations_are_finite_and_in_the_space(env):
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    for a in _actions(env, 200):
        obs, *_ = env.step(a)
        assert np.isfinite(obs).all() and env.observation_space.contains(obs)


def test_reward_is_the_exact_sum_of_the_info_terms(env):
    env.reset(seed=0)
    nonzero = False
    for a in _actions(env, 200):
        _, reward, _, _, info = env.step(a)
        terms = [v for k, v in info.items() if k.startswith("reward_")]
        assert terms and reward == sum(terms)
        nonzero |= any(t != 0 for t in terms)
    assert nonzero


def test_reward_is_not_trivial_at_the_start(env):
    env.reset(seed=0)
    _, reward, _, _, info = env.step(np.zeros(env.action_space.shape, np.float32))
    positive = [k for k, v in info.items() if k.startswith("reward_") and v > 0]
    assert positive, info


def test_reset_and_step_report_the_same_info_keys(env):
    _, reset_info = env.reset(seed=0)
    _, _, _, _, step_info = env.step(env.action_space.sample())
    assert set(reset_info) <= set(step_info)


@pytest.mark.parametrize("bad", ["nan", "inf", "shape", "text"])
def test_bad_actions_raise_and_leave_the_state_untouched(env, bad):
    env.reset(seed=0)
    env.step(env.action_space.sample())
    before = _physics_state(env)
    shape = env.action_space.shape
    action = {"nan": np.full(shape, np.nan), "inf": np.full(shape, np.inf),
              "shape": np.zeros((shape[0] + 1,)), "text": ["a"] * shape[0]}[bad]
    with pytest.raises(ValueError, match="action"):
        env.step(action)
    np.testing.assert_array_equal(before, _physics_state(env))


def test_out_of_range_actions_act_as_the_bound(env_id):
    a, b = gym.make(env_id), gym.make(env_id)
    a.reset(seed=0)
    b.reset(seed=0)
    high = np.ones(a.action_space.shape, np.float32)
    for sign in (1, -1):
        oa, ra, *_ = a.step(sign * 5 * high)
        ob, rb, *_ = b.step(sign * high)
        np.testing.assert_array_equal(oa, ob)
        assert ra == rb


def test_unstable_simulation_ends_the_episode_with_physics_error(env):
    env.reset(seed=0)
    env.unwrapped.data.qvel[:] = 1e12  # diverges within one physics step
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert terminated and not truncated
    assert isinstance(info["physics_error"], str) and "diverged" in info["physics_error"]
    assert np.isfinite(obs).all()


def test_no_physics_error_in_a_normal_episode(env):
    env.reset(seed=0)
    for a in _actions(env, 200):
        *_, info = env.step(a)
        assert info["physics_error"] is None


def test_pickle_round_trip_continues_identically(env):
    env.reset(seed=5)
    actions = _actions(env, 100)
    for a in actions[:50]:
        env.step(a)
    clone = pickle.loads(pickle.dumps(env))
    for a in actions[50:]:
        o1, r1, t1, tr1, i1 = env.step(a)
        o2, r2, t2, tr2, i2 = clone.step(a)
        np.testing.assert_array_equal(o1, o2)
        assert (r1, t1, tr1) == (r2, t2, tr2)
    # and the random generator travels too
    np.testing.assert_array_equal(env.reset()[0], clone.reset()[0])


def test_restoring_a_snapshot_replays_the_episode_bit_for_bit(env):
    """``snapshot``/``restore``: a planner's roll-back (train.corrector) replays exactly,
    however far the env went on in between, and leaves the generator where it was."""
    env.reset(seed=7)
    actions = _actions(env, 80)
    u = env.unwrapped
    for a in actions[:30]:
        u.step(a)
    snapshot = u.snapshot()
    first = [u.step(a) for a in actions[30:]]
    after = u.reset()[0]
    u.restore(snapshot)
    again = [u.step(a) for a in actions[30:]]
    for (o1, r1, t1, _, i1), (o2, r2, t2, _, i2) in zip(first, again):
        np.testing.assert_array_equal(o1, o2)
        assert (r1, t1) == (r2, t2)
        assert i1.keys() == i2.keys()
    np.testing.assert_array_equal(after, u.reset()[0])


def test_rgb_array_rendering_is_headless(env_id):
    env = gym.make(env_id, render_mode="rgb_array", width=160, height=120)
    env.reset(seed=0)
    frame = env.render()
    env.close()
    assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8
    assert frame.std() > 1.0  # not a blank image


def test_depth_array_rendering(env_id):
    env = gym.make(env_id, render_mode="depth_array", width=160, height=120)
    env.reset(seed=0)
    depth = env.render()
    env.close()
    assert depth.shape == (120, 160) and np.isfinite(depth).all() and depth.std() > 0


def _needs_command(env):
    if not getattr(env.unwrapped, "command_name", None):
        pytest.skip("the task has no command")


def test_command_can_be_fixed_through_reset_options(env):
    _needs_command(env)
    u = env.unwrapped
    low, high = u.command_range
    value = low + 0.25 * (high - low)
    obs, info = env.reset(seed=0, options={u.command_name: value})
    assert obs[u.observation_index[u.command_name]] == value
    assert info[u.command_name] == value


@pytest.mark.parametrize("options", [{"bogus": 1.0}, "out_of_range", "nan"])
def test_bad_reset_options_raise_and_lose_nothing(env, options):
    u = env.unwrapped
    if options != {"bogus": 1.0}:
        _needs_command(env)
    env.reset(seed=0)
    env.step(env.action_space.sample())
    before = _physics_state(env)
    if options == "out_of_range":
        options = {u.command_name: u.command_range[1] + 1.0}
    elif options == "nan":
        options = {u.command_name: float("nan")}
    with pytest.raises(ValueError, match="reset options"):
        env.reset(options=options)
    np.testing.assert_array_equal(before, _physics_state(env))


def test_commands_are_sampled_within_the_range(env):
    _needs_command(env)
    u = env.unwrapped
    low, high = u.command_range
    values = [env.reset(seed=s)[1][u.command_name] for s in range(20)]
    assert all(low <= v <= high for v in values) and len(set(values)) == 20


def test_module_colon_id_form_of_make():
    env = gym.make("hopper_envs:hopper_envs/VerticalHop-v0")
    assert env.spec.max_episode_steps == 5000


@pytest.mark.filterwarnings("ignore:.*render_mode='film'")  # gym.make's own warning first
@pytest.mark.parametrize("kwargs, name", [
    ({"frame_skip": 0}, "frame_skip"),
    ({"frame_skip": 2.5}, "frame_skip"),
    ({"reset_noise_scale": -1.0}, "reset_noise_scale"),
    ({"target_height_range": (0.1, 0.05)}, "target_height_range"),
    ({"target_height_range": "high"}, "target_height_range"),
    ({"apex_tolerance": 0.0}, "apex_tolerance"),
    ({"ctrl_cost_weight": float("nan")}, "ctrl_cost_weight"),
    ({"render_mode": "film"}, "render_mode"),
    ({"xml_file": "nope/scene.xml"}, "xml_file"),
])
def test_bad_constructor_arguments_name_the_argument(kwargs, name):
    with pytest.raises((ValueError, FileNotFoundError), match=name):
        gym.make("hopper_envs/VerticalHop-v0", **kwargs)


def test_vertical_hop_episode_lasts_ten_seconds():
    env = gym.make("hopper_envs/VerticalHop-v0")
    assert env.spec.max_episode_steps * env.unwrapped.dt == pytest.approx(10.0)
    assert 1.0 / env.unwrapped.dt >= 500  # control rate, Hz
    low, high = env.unwrapped.command_range
    assert high / low >= 2.5


def test_task_helpers_are_built_once_and_kept_across_resets(env_id):
    env = gym.make(env_id)
    u = env.unwrapped
    physics = u.physics
    for seed in range(3):
        env.reset(seed=seed)
        env.step(env.action_space.sample())
    assert u.physics is physics
    assert u.time == u.data.time > 0
