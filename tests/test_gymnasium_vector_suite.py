"""Gymnasium's own vector and vector-wrapper tests, adapted to every native vector env.

The second half of ``tests/test_gymnasium_suite.py`` (whose docstring says how the tests
were adapted): Gymnasium 1.4's ``tests/vector/test_vector_env.py`` and
``test_sync_vector_env.py`` with ``SyncVectorEnv`` over ``gym.make`` as the reference,
``tests/wrappers/vector/``, and the project's own checks of the native env's choices.
"""

from __future__ import annotations

import re

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium import wrappers
from gymnasium.utils.env_checker import data_equivalence
from gymnasium.vector import SyncVectorEnv, VectorEnv

from hopper_envs.envs.vector import BatchedVectorEnv
from test_gymnasium_suite import NATIVE, ONE_PER_MODEL, RENDER_SIZE, SHORT_EPISODES, _fast_render


# -- tests/vector/test_vector_env.py: the native env against SyncVectorEnv -----------------
@pytest.mark.parametrize("env_id", NATIVE)
@pytest.mark.parametrize("looped", [False, True], ids=["arrays", "looped"])
def test_vector_env_equal(env_id, looped):
    """Test that the native vector env and SyncVectorEnv over gym.make are equal (spaces,
    observations, rewards, flags and infos, through NEXT_STEP autoresets)."""
    num_steps = 100
    native_env = gym.make_vec(env_id, num_envs=3, looped=looped,
                              max_episode_steps=SHORT_EPISODES)
    sync_env = gym.make_vec(env_id, num_envs=3, vectorization_mode="sync",
                            max_episode_steps=SHORT_EPISODES)
    assert isinstance(native_env, BatchedVectorEnv) and isinstance(sync_env, SyncVectorEnv)

    assert native_env.num_envs == sync_env.num_envs
    assert native_env.observation_space == sync_env.observation_space
    assert native_env.single_observation_space == sync_env.single_observation_space
    assert native_env.action_space == sync_env.action_space
    assert native_env.single_action_space == sync_env.single_action_space
    assert native_env.metadata["autoreset_mode"] == sync_env.metadata["autoreset_mode"]

    native_observations, native_infos = native_env.reset(seed=0)
    sync_observations, sync_infos = sync_env.reset(seed=0)
    assert np.all(native_observations == sync_observations)
    assert data_equivalence(native_infos, sync_infos)

    native_env.action_space.seed(0)
    for _ in range(num_steps):
        actions = native_env.action_space.sample()
        assert actions in sync_env.action_space

        (native_observations, native_rewards, native_terminations, native_truncations,
         native_infos) = native_env.step(actions)
        (sync_observations, sync_rewards, sync_terminations, sync_truncations,
         sync_infos) = sync_env.step(actions)

        assert np.all(native_observations == sync_observations)
        assert np.all(native_rewards == sync_rewards)
        assert np.all(native_terminations == sync_terminations)
        assert np.all(native_truncations == sync_truncations)
        assert data_equivalence(native_infos, sync_infos)

    native_env.close()
    sync_env.close()


@pytest.mark.parametrize("env_id", NATIVE)
def test_random_seeding_basics(env_id):
    """``np_random_seed`` after ``reset(seed=42)``: the sub-envs' seeds are Gymnasium's
    ``seed + i`` (SyncVectorEnv's ``np_random_seed`` tuple), and the native env's own is the
    seed, as Gymnasium's native ``CartPoleVectorEnv`` (``VectorEnv.reset(seed=seed)``)."""
    seed = 42
    vector_env = gym.make_vec(env_id, num_envs=3)
    vector_env.reset(seed=seed)
    assert vector_env.np_random_seed == seed
    assert tuple(e.np_random_seed for e in vector_env.envs) == tuple(
        seed + i for i in range(vector_env.num_envs))
    # resetting with seed=None means seed remains the same
    vector_env.reset(seed=None)
    assert vector_env.np_random_seed == seed
    assert tuple(e.np_random_seed for e in vector_env.envs) == tuple(
        seed + i for i in range(vector_env.num_envs))
    vector_env.close()


@pytest.mark.parametrize("env_id", NATIVE)
def test_partial_reset(env_id):
    envs = gym.make_vec(env_id, num_envs=3)
    reset_obs, _ = envs.reset(seed=[0, 1, 2])

    envs.action_space.seed(123)
    envs.step(envs.action_space.sample())
    envs.step(envs.action_space.sample())
    step_obs, *_ = envs.step(envs.action_space.sample())

    reset_mask_obs, _ = envs.reset(
        seed=[0, 1, 0], options={"reset_mask": np.array([True, True, False])})
    assert np.all(reset_mask_obs[:2] == reset_obs[:2])
    assert np.all(reset_mask_obs[2] == step_obs[2])

    envs.close()


@pytest.mark.parametrize("env_id", NATIVE)
def test_partial_reset_failure(env_id):
    envs = gym.make_vec(env_id, num_envs=3)

    # Reset with all trues
    envs.reset(options={"reset_mask": np.array([True, True, True])})

    # Reset with mask of an incorrect shape
    with pytest.raises(ValueError, match=re.escape(
            "`options['reset_mask']` must have shape `(3,)`, got (1,)")):
        envs.reset(options={"reset_mask": np.array([True])})

    with pytest.raises(ValueError, match=re.escape(
            "`options['reset_mask']` must have shape `(3,)`, got (4,)")):
        envs.reset(options={"reset_mask": np.array([True, True, False, False])})

    with pytest.raises(ValueError, match=re.escape(
            "`options['reset_mask']` must have shape `(3,)`, got (1, 3)")):
        envs.reset(options={"reset_mask": np.array([[True, True, True]])})

    with pytest.raises(ValueError, match=re.escape(
            "`options['reset_mask']` must contain a boolean array with at least one True "
            "value, got reset_mask=[False False False]")):
        envs.reset(options={"reset_mask": np.array([False, False, False])})

    with pytest.raises(TypeError, match=re.escape(
            "`options['reset_mask']` must have `dtype=np.bool_`, got int64")):
        envs.reset(options={"reset_mask": np.array([1, 1, 0])})

    with pytest.raises(TypeError, match=re.escape(
            "`options['reset_mask']` must have `dtype=np.bool_`, got float64")):
        envs.reset(options={"reset_mask": np.array([1.0, 1.0, 0.0])})
    envs.close()


@pytest.mark.parametrize("env_id", NATIVE)
def test_action_count_compatibility(env_id):
    """Test that the number of actions is compatible with the number of environments."""
    num_envs = 4
    envs = gym.make_vec(env_id, num_envs=num_envs)

    # Reset the environment
    envs.reset()

    # Test correct number of actions (should work)
    correct_actions = envs.action_space.sample()
    assert len(correct_actions) == num_envs

    # Test with actions that match the number of environments
    obs, rewards, terminations, truncations, infos = envs.step(correct_actions)
    assert len(obs) == num_envs
    assert len(rewards) == num_envs
    assert len(terminations) == num_envs
    assert len(truncations) == num_envs

    # Test with too few actions (should raise error)
    with pytest.raises(ValueError):
        envs.step(correct_actions[: num_envs - 1])

    # Test with too many actions (should raise error)
    with pytest.raises(ValueError):
        envs.step(np.concatenate([correct_actions, correct_actions[:1]]))

    # Test with scalar action (should raise error for vector env)
    with pytest.raises(TypeError):
        envs.step(0)

    envs.close()


# -- tests/vector/test_sync_vector_env.py, on the native env -------------------------------
@pytest.mark.parametrize("env_id", NATIVE)
def test_reset_and_step_vector_env(env_id):
    """The native env's ``reset`` and ``step`` return types (SyncVectorEnv's reset and step
    tests, on 8 sub-envs)."""
    env = gym.make_vec(env_id, num_envs=8)
    observations, infos = env.reset()

    assert isinstance(env.observation_space, gym.spaces.Box)
    assert isinstance(observations, np.ndarray)
    assert observations.dtype == env.observation_space.dtype
    assert observations.shape == (8,) + env.single_observation_space.shape
    assert observations.shape == env.observation_space.shape

    actions = [env.single_action_space.sample() for _ in range(8)]
    observations, rewards, terminations, truncations, _ = env.step(actions)
    env.close()

    assert isinstance(observations, np.ndarray)
    assert observations.dtype == env.observation_space.dtype
    assert observations.shape == (8,) + env.single_observation_space.shape
    assert observations.shape == env.observation_space.shape

    assert isinstance(rewards, np.ndarray)
    assert isinstance(rewards[0], (float, np.floating))
    assert rewards.ndim == 1
    assert rewards.size == 8

    assert isinstance(terminations, np.ndarray)
    assert terminations.dtype == np.bool_
    assert terminations.ndim == 1
    assert terminations.size == 8

    assert isinstance(truncations, np.ndarray)
    assert truncations.dtype == np.bool_
    assert truncations.ndim == 1
    assert truncations.size == 8


@pytest.mark.parametrize("env_id", ONE_PER_MODEL)
def test_render_vector(env_id):
    envs = _fast_render(gym.make_vec(env_id, num_envs=3, render_mode="rgb_array",
                                     **RENDER_SIZE))
    assert envs.render_mode == "rgb_array"

    envs.reset()
    rendered_frames = envs.render()
    assert isinstance(rendered_frames, tuple)
    assert len(rendered_frames) == envs.num_envs
    assert all(isinstance(frame, np.ndarray) for frame in rendered_frames)
    envs.close()

    envs = gym.make_vec(env_id, num_envs=3)
    assert envs.render_mode is None
    envs.close()


# -- tests/wrappers/vector/ -----------------------------------------------------------------
def _same_spaces_and_reset(wrapper_vector_env, vector_wrapper_env) -> None:
    """The opening checks of Gymnasium's vector-wrapper tests: the same spaces and count,
    and the same first observation and info from ``reset(seed=123)``."""
    assert wrapper_vector_env.action_space == vector_wrapper_env.action_space
    assert wrapper_vector_env.observation_space == vector_wrapper_env.observation_space
    assert (wrapper_vector_env.single_action_space
            == vector_wrapper_env.single_action_space)
    assert (wrapper_vector_env.single_observation_space
            == vector_wrapper_env.single_observation_space)
    assert wrapper_vector_env.num_envs == vector_wrapper_env.num_envs

    wrapper_vector_obs, wrapper_vector_info = wrapper_vector_env.reset(seed=123)
    vector_wrapper_obs, vector_wrapper_info = vector_wrapper_env.reset(seed=123)

    assert data_equivalence(wrapper_vector_obs, vector_wrapper_obs)
    assert data_equivalence(wrapper_vector_info, vector_wrapper_info)


@pytest.mark.parametrize("env_id", NATIVE)
@pytest.mark.parametrize("num_envs", (1, 3))
def test_record_episode_statistics(env_id, num_envs, num_steps=100):
    """The vector RecordEpisodeStatistics over the native env against SyncVectorEnv over
    gym.make envs in the single-env RecordEpisodeStatistics."""
    wrapper_vector_env: VectorEnv = gym.wrappers.vector.RecordEpisodeStatistics(
        gym.make_vec(env_id, num_envs=num_envs, max_episode_steps=SHORT_EPISODES))
    vector_wrapper_env = gym.make_vec(
        env_id, num_envs=num_envs, vectorization_mode="sync",
        wrappers=(gym.wrappers.RecordEpisodeStatistics,), max_episode_steps=SHORT_EPISODES)

    _same_spaces_and_reset(wrapper_vector_env, vector_wrapper_env)

    episodes = 0
    for _ in range(1, num_steps + 1):
        action = wrapper_vector_env.action_space.sample()
        (wrapper_vector_obs, wrapper_vector_reward, wrapper_vector_terminated,
         wrapper_vector_truncated, wrapper_vector_info) = wrapper_vector_env.step(action)
        (vector_wrapper_obs, vector_wrapper_reward, vector_wrapper_terminated,
         vector_wrapper_truncated, vector_wrapper_info) = vector_wrapper_env.step(action)

        assert data_equivalence(wrapper_vector_obs, vector_wrapper_obs)
        assert data_equivalence(wrapper_vector_reward, vector_wrapper_reward)
        assert data_equivalence(wrapper_vector_terminated, vector_wrapper_terminated)
        assert data_equivalence(wrapper_vector_truncated, vector_wrapper_truncated)

        if "episode" in wrapper_vector_info:
            episodes += 1
            wrapper_vector_time = wrapper_vector_info["episode"].pop("t")
            vector_wrapper_time = vector_wrapper_info["episode"].pop("t")
            assert wrapper_vector_time.shape == vector_wrapper_time.shape
            assert wrapper_vector_time.dtype == vector_wrapper_time.dtype

            vector_wrapper_info["episode"].pop("_l")
            vector_wrapper_info["episode"].pop("_r")
            vector_wrapper_info["episode"].pop("_t")

        assert data_equivalence(wrapper_vector_info, vector_wrapper_info)
    assert episodes >= 3  # the short time limit ended episodes

    wrapper_vector_env.close()
    vector_wrapper_env.close()


WRAPPERS = (
    ("ClipAction", {}),
    ("RescaleAction", {"min_action": 1, "max_action": 2}),
    ("ClipReward", {"min_reward": -0.25, "max_reward": 0.75}),
    ("DtypeObservation", {"dtype": np.float32}),
)
#: every wrapper on the first and the last native env (a tailed hopper and the perturbed
#: biped), and one wrapper, in turn, on each other one: test_vector_env_equal already shows
#: every native env's outputs equal to SyncVectorEnv's, which these wrappers only transform
WRAPPER_CASES = [*((e, *w) for e in (NATIVE[0], NATIVE[-1]) for w in WRAPPERS),
                 *((e, *WRAPPERS[i % len(WRAPPERS)]) for i, e in enumerate(NATIVE[1:-1]))]


@pytest.mark.filterwarnings("ignore:.*precision lowered by casting to float32")  # Dtype
@pytest.mark.parametrize("num_envs", (3,))  # (Gymnasium's 1 as well: see the test above)
@pytest.mark.parametrize("env_id, wrapper_name, kwargs", WRAPPER_CASES)
def test_vector_wrapper_equivalence(env_id, num_envs, wrapper_name, kwargs, num_steps=50):
    """A vector wrapper over the native env against SyncVectorEnv over gym.make envs in the
    single-env wrapper."""
    vector_wrapper = getattr(wrappers.vector, wrapper_name)
    wrapper_vector_env: VectorEnv = vector_wrapper(
        gym.make_vec(env_id, num_envs=num_envs, max_episode_steps=SHORT_EPISODES), **kwargs)
    env_wrapper = getattr(wrappers, wrapper_name)
    vector_wrapper_env = gym.make_vec(
        env_id, num_envs=num_envs, vectorization_mode="sync",
        wrappers=(lambda env: env_wrapper(env, **kwargs),), max_episode_steps=SHORT_EPISODES)

    _same_spaces_and_reset(wrapper_vector_env, vector_wrapper_env)

    for _ in range(num_steps):
        action = wrapper_vector_env.action_space.sample()
        wrapper_vector_step_returns = wrapper_vector_env.step(action)
        vector_wrapper_step_returns = vector_wrapper_env.step(action)

        for wrapper_vector_return, vector_wrapper_return in zip(
                wrapper_vector_step_returns, vector_wrapper_step_returns, strict=True):
            assert data_equivalence(wrapper_vector_return, vector_wrapper_return)

    wrapper_vector_env.close()
    vector_wrapper_env.close()


@pytest.mark.parametrize("env_id", NATIVE)
def test_dict_info_to_list(env_id, num_envs=3):
    """DictInfoToList: the per-sub-env info dicts of the native env are SyncVectorEnv's
    (Gymnasium tests the wrapper on CartPole's vector env; this compares its lists)."""
    native = wrappers.vector.DictInfoToList(
        gym.make_vec(env_id, num_envs=num_envs, max_episode_steps=SHORT_EPISODES))
    sync = wrappers.vector.DictInfoToList(
        gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="sync",
                     max_episode_steps=SHORT_EPISODES))
    assert data_equivalence(native.reset(seed=4)[1], sync.reset(seed=4)[1])
    native.action_space.seed(4)
    for _ in range(40):
        action = native.action_space.sample()
        assert data_equivalence(native.step(action)[4], sync.step(action)[4])
    native.close()
    sync.close()


# -- the project's own: where it follows Gymnasium with a choice, or differs ---------------
@pytest.mark.parametrize("env_id", NATIVE)
def test_string_infos_are_object_arrays_as_sync_gives_them(env_id):
    """Strings (``phase``, ``landing_state``) come as object arrays, as
    ``VectorEnv._add_info`` builds them (a fixed-width array would cut a longer string)."""
    venv = gym.make_vec(env_id, num_envs=2)
    _, info = venv.reset(seed=0)
    _, _, _, _, step_info = venv.step(np.zeros(venv.action_space.shape))
    for values in (info, step_info):
        strings = [k for k, v in values.items() if v.dtype.kind in "OU"
                   and any(isinstance(x, str) for x in v.tolist())]
        assert all(values[k].dtype == object for k in strings), strings
        assert values["physics_error"].dtype == object
    venv.close()


def test_the_task_state_refuses_a_string_longer_than_its_width():
    from hopper_envs.envs.batch_state import RowWriter, stack

    stacked = stack([{"phase": "flight"}, {"phase": "thrust"}])
    with pytest.raises(ValueError, match="longer than 16"):
        stack([{"phase": "x" * 17}])
    with pytest.raises(ValueError, match="longer than 16"):
        RowWriter(stacked)(stacked, [0], [{"phase": "a_phase_of_17_chr"}])
    assert stacked["phase"].tolist() == ["flight", "thrust"]


@pytest.mark.parametrize("env_id", NATIVE)
def test_bad_input_raises_and_leaves_the_state_untouched(env_id):
    """A scalar action (``TypeError``, as SyncVectorEnv) and each bad ``reset_mask`` leave
    the batch as it was: the next step is the one a vector env without them takes."""
    venv, fresh = gym.make_vec(env_id, num_envs=3), gym.make_vec(env_id, num_envs=3)
    venv.reset(seed=1)
    fresh.reset(seed=1)
    qpos = venv.unwrapped.batch.bind("qpos").copy()
    with pytest.raises(TypeError, match="actions"):
        venv.step(0.5)
    for mask, error in (([True] * 3, TypeError), (np.array([1, 0, 1]), TypeError),
                        (np.zeros(3, bool), ValueError), (np.ones(2, bool), ValueError)):
        with pytest.raises(error, match="reset_mask"):
            venv.reset(seed=9, options={"reset_mask": mask})
    assert np.array_equal(venv.unwrapped.batch.bind("qpos"), qpos)
    assert venv.np_random_seed == 1  # the refused reset(seed=9) did not reseed
    a = np.full(venv.action_space.shape, 0.2)
    assert data_equivalence(venv.step(a), fresh.step(a))
    venv.close()
    fresh.close()


@pytest.mark.parametrize("env_id", [NATIVE[0], "hopper_envs/BipedWalkHZDPerturbed-v0"])
def test_native_frames_are_the_sub_envs_current_states(env_id):
    """The native env draws each sub-env at its current state (``mj_forward`` on a copy);
    the single env draws the kinematics its last physics step computed before integrating,
    one physics step older (the documented difference). So each native frame is the single
    env's frame after an ``mj_forward``, and rendering changes no episode. (On the first
    task, and on the perturbed biped, whose sub-envs have models of their own.)"""
    kwargs = dict(num_envs=2, max_episode_steps=SHORT_EPISODES, **RENDER_SIZE)
    native = _fast_render(gym.make_vec(env_id, render_mode="rgbd_tuple", **kwargs))
    plain = gym.make_vec(env_id, **kwargs)
    sync = _fast_render(gym.make_vec(env_id, render_mode="rgbd_tuple",
                                     vectorization_mode="sync", **kwargs))
    rng = np.random.default_rng(2)
    for env in (native, plain, sync):
        env.reset(seed=3)
    for t in range(30):
        a = rng.uniform(-1, 1, native.action_space.shape)
        out = native.step(a)
        assert data_equivalence(out, plain.step(a))
        sync.step(a)
        if t in (9, SHORT_EPISODES - 1):  # mid-episode, and an episode's last step
            frames = native.render()
            for i, sub in enumerate(sync.envs):
                u = sub.unwrapped
                mujoco.mj_forward(u.model, u.data)
                u.mujoco_renderer.render("rgbd_tuple")  # (a GL context's first frame
                u.mujoco_renderer.viewer.make_context_current()  # differs from later ones)
                rgb, depth = u.mujoco_renderer.render("rgbd_tuple")
                assert np.array_equal(frames[i][0], rgb) and np.array_equal(frames[i][1], depth)
    for env in (native, plain, sync):
        env.close()
