"""Gymnasium's own env and vector tests, adapted to every id and every native vector env.

Adapted from Gymnasium 1.4's ``tests/envs/test_envs.py``, ``tests/envs/mujoco/
test_mujoco_v5.py`` and ``test_mujoco_rendering.py``, ``tests/envs/registration/
test_make_vec.py``, ``tests/vector/test_vector_env.py`` and ``test_sync_vector_env.py``,
and ``tests/wrappers/vector/`` (the vector half in ``tests/test_gymnasium_vector_suite.py``).
Each test keeps Gymnasium's assertions; what changes is:

* the parametrisation: this suite's ids (``ENV_IDS``) and native vector envs (``NATIVE``);
* the reference of a vector test: ``SyncVectorEnv`` over ``gym.make`` (what Gymnasium's
  vector tests compare ``AsyncVectorEnv`` against) for the native env;
* setup that keeps the suite fast: renders of 64 x 48 pixels with a 1024-texel shadow map
  (``_fast_render``: MuJoCo's default 4096 one costs about a second per GL context on a CPU
  renderer) on one id per robot model (``ONE_PER_MODEL``), and short time limits where a
  test needs episode ends within its steps;
* a skip, with its reason, where a test cannot apply.

Not adapted: Gymnasium's tests of particular envs (Ant's COM, Humanoid's sensors, v4/v5
equality), of its test-only envs (``GenericTestEnv`` spaces, ``_add_info`` itself) and of
``SAME_STEP``/``DISABLED`` autoreset, which the native env does not offer (it declares
``NEXT_STEP`` in its metadata, as Gymnasium's ``CartPoleVectorEnv`` does).

Where the project differs from Gymnasium on purpose, the test below the marker "the
project's own" says why.
"""

from __future__ import annotations

import pickle
import re
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.envs.mujoco.mujoco_env import MujocoEnv
from gymnasium.envs.mujoco.utils import check_mujoco_reset_state
from gymnasium.error import Error
from gymnasium.utils.env_checker import check_env, data_equivalence
from gymnasium.vector import SyncVectorEnv

import hopper_envs
from hopper_envs.envs.vector import BatchedVectorEnv
from hopper_envs.tasks import TASKS, load_reference

ENV_IDS = list(hopper_envs.ENV_IDS)
NATIVE = [spec.env_id for spec in TASKS.values() if spec.vector_entry_point]
#: per id, the arguments under which ``reset_noise_scale=0`` gives a deterministic start:
#: TailReorient3D draws its start attitude (``random_initial_attitude``), a draw of the
#: task rather than reset noise (its own test below)
DETERMINISTIC_START = {"hopper_envs/TailReorient3D-v0": {"random_initial_attitude": False}}
#: a time limit that ends episodes within the vector tests' 100 steps (NEXT_STEP autoresets)
SHORT_EPISODES = 25
RENDER_SIZE = {"width": 64, "height": 48}
#: the rendering tests' ids: one per robot model (the ids of one model draw the same scene
#: through the same cameras, and each GL context costs a second of CPU rendering)
ONE_PER_MODEL = ["hopper_envs/VerticalHop-v0", "hopper_envs/TailReorient3D-v0",
                 "hopper_envs/BipedWalkHZDPerturbed-v0"]

CHECK_ENV_IGNORE_WARNINGS = [
    f"\x1b[33mWARN: {message}\x1b[0m"
    for message in [
        "A Box observation space minimum value is -infinity. This is probably too low.",
        "A Box observation space maximum value is infinity. This is probably too high.",
        "For Box action spaces, we recommend using a symmetric and normalized space "
        "(range=[-1, 1] or [0, 1]). See https://stable-baselines3.readthedocs.io/en/master/"
        "guide/rl_tips.html for more information.",
    ]
]
PASSIVE_CHECK_IGNORE_WARNING = [
    r"\x1b\[33mWARN: The environment (.*?) is out of date\. You should consider upgrading to "
    r"version `v(\d)`\.\x1b\[0m",
]


def _fast_render(env):
    """``env`` (a single env, or a native or sync vector env) with a 1024-texel shadow map,
    set before its first render (see the module docstring)."""
    if isinstance(env, SyncVectorEnv):
        models = [e.unwrapped.model for e in env.envs]
    elif isinstance(env, BatchedVectorEnv):
        models = [e.model for e in env.envs]
    else:
        models = [env.unwrapped.model]
    for model in models:
        model.vis.quality.shadowsize = 1024
    return env


# -- tests/envs/test_envs.py ---------------------------------------------------------------
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_all_env_api(env_id):
    """Check that all environments pass the environment checker with no warnings other than
    the expected."""
    with warnings.catch_warnings(record=True) as caught_warnings:
        env = gym.make(env_id).unwrapped
        check_env(env, skip_render_check=True)
        env.close()

    for warning in caught_warnings:
        if warning.message.args[0] not in CHECK_ENV_IGNORE_WARNINGS:
            raise gym.error.Error(f"Unexpected warning: {warning.message}")


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_all_env_passive_env_checker(env_id):
    with warnings.catch_warnings(record=True) as caught_warnings:
        env = gym.make(env_id)
        env.reset()
        env.step(env.action_space.sample())
        env.close()

    passive_check_pattern = re.compile("|".join(PASSIVE_CHECK_IGNORE_WARNING))
    for warning in caught_warnings:
        if not passive_check_pattern.search(str(warning.message)):
            raise ValueError(f"Unexpected warning: {warning.message}")


SEED = 0
NUM_STEPS = 50


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_env_determinism_rollout(env_id):
    """Run a rollout with two environments and assert equality: the first observations,
    the sampled actions, observations in the space, and obs, reward, done and info equal
    between the two envs."""
    env_spec = gym.spec(env_id)
    if env_spec.nondeterministic is True:
        pytest.skip(f"Skipping {env_spec.id} as it is non-deterministic")

    env_1 = env_spec.make(disable_env_checker=True)
    env_2 = env_spec.make(disable_env_checker=True)

    initial_obs_1, initial_info_1 = env_1.reset(seed=SEED)
    initial_obs_2, initial_info_2 = env_2.reset(seed=SEED)
    assert data_equivalence(initial_obs_1, initial_obs_2, exact=True)

    env_1.action_space.seed(SEED)

    for time_step in range(NUM_STEPS):
        action = env_1.action_space.sample()

        obs_1, rew_1, terminated_1, truncated_1, info_1 = env_1.step(action)
        obs_2, rew_2, terminated_2, truncated_2, info_2 = env_2.step(action)

        assert data_equivalence(obs_1, obs_2, exact=True), (
            f"[{time_step}] obs_1={obs_1}, obs_2={obs_2}")
        assert env_1.observation_space.contains(obs_1)
        assert rew_1 == rew_2, f"[{time_step}] reward 1={rew_1}, reward 2={rew_2}"
        assert terminated_1 == terminated_2, (
            f"[{time_step}] done 1={terminated_1}, done 2={terminated_2}")
        assert truncated_1 == truncated_2, (
            f"[{time_step}] done 1={truncated_1}, done 2={truncated_2}")
        assert data_equivalence(info_1, info_2, exact=True), (
            f"[{time_step}] info_1={info_1}, info_2={info_2}")

        if terminated_1 or truncated_1:
            env_1.reset(seed=SEED)
            env_2.reset(seed=SEED)

    env_1.close()
    env_2.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_pickle_env(env_id):
    env = gym.make(env_id)
    action = env.action_space.sample()

    env_reset = env.reset(seed=123)
    env_step = env.step(action)

    pickled_env = pickle.loads(pickle.dumps(env))
    pickle_reset = pickled_env.reset(seed=123)
    pickle_step = pickled_env.step(action)

    assert data_equivalence(env_reset, pickle_reset)
    assert data_equivalence(env_step, pickle_step)


# -- tests/envs/mujoco/test_mujoco_v5.py ---------------------------------------------------
@pytest.mark.parametrize("env_id", ENV_IDS)
@pytest.mark.parametrize("frame_skip", [1, 2, 3, 4, 5])
def test_frame_skip(env_id: str, frame_skip: int):
    """Verify that all envs work with different ``frame_skip`` values."""
    env = gym.make(env_id, frame_skip=frame_skip)

    with warnings.catch_warnings(record=True) as w:
        check_env(env.unwrapped, skip_render_check=True)
        env.close()
    for warning in w:
        if warning.message.args[0] not in CHECK_ENV_IGNORE_WARNINGS:
            raise Error(f"Unexpected warning: {warning.message}")


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_set_state(env_id: str):
    """``MujocoEnv.set_state()`` works (Gymnasium's Hopper values become small offsets from
    this env's ``init_qpos``/``init_qvel``, whose sizes differ)."""
    env = gym.make(env_id).unwrapped
    assert isinstance(env, MujocoEnv)
    env.reset()
    new_qpos = env.init_qpos + 1e-3 * np.arange(1, env.model.nq + 1)
    new_qvel = env.init_qvel - 1e-3 * np.arange(1, env.model.nv + 1)
    env.set_state(new_qpos, new_qvel)
    assert np.all(env.data.qpos == new_qpos)
    assert np.all(env.data.qvel == new_qvel)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_observation_structure(env_id: str):
    """Verify that the ``env.observation_structure`` is properly defined."""
    env = gym.make(env_id).unwrapped
    assert isinstance(env, MujocoEnv)
    if not hasattr(env, "observation_structure"):
        pytest.skip("Environment doesn't have an `observation_structure` attribute")
    obs_struct = env.observation_structure
    if "qpos" not in obs_struct:
        pytest.skip(
            "the observation is task features (heights, rates, phases, the command), not "
            "qpos and qvel: its observation_structure groups are those fields (their sizes "
            "add up to the observation's, tests/test_observation.py), so Gymnasium's "
            "nq == skipped_qpos + qpos and nv == qvel do not apply")
    assert env.model.nq == obs_struct.get("skipped_qpos", 0) + obs_struct["qpos"]
    assert env.model.nv == obs_struct["qvel"]


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_reset_info(env_id: str):
    """Verify that the environment returns info with ``reset()``."""
    env = gym.make(env_id)
    _, reset_info = env.reset()
    assert len(reset_info) > 0


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_reset_noise_scale(env_id):
    """Checks that when ``reset_noise_scale=0`` we have deterministic initialization."""
    env = gym.make(env_id, reset_noise_scale=0, **DETERMINISTIC_START.get(env_id, {})).unwrapped
    env.reset()

    assert np.all(env.data.qpos == env.init_qpos)
    assert np.all(env.data.qvel == env.init_qvel)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_reset_state(env_id: str):
    """Asserts that ``reset()`` properly resets the internal state."""
    env = gym.make(env_id)
    check_mujoco_reset_state(env)


# -- tests/envs/mujoco/test_mujoco_rendering.py --------------------------------------------
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_mujoco_metadata_render_modes(env_id):
    env = gym.make(env_id)
    assert env.metadata["render_modes"] == [
        "human",
        "rgb_array",
        "depth_array",
        "rgbd_tuple",
    ]
    env.close()


@pytest.mark.parametrize("env_id", ONE_PER_MODEL)
@pytest.mark.parametrize("render_mode", ["human", "rgbd_tuple"])
def test_camera_id(env_id: str, render_mode: str):
    """Assert that the camera_id parameter works correctly. (Gymnasium's ``rgb_array`` and
    ``depth_array`` cases are the two images of ``rgbd_tuple``, which ``test_rgbd_tuple``
    shows equal to theirs.)"""
    if render_mode == "human":
        pytest.skip("render_mode='human' opens a window: the tests run headless "
                    "(MUJOCO_GL=egl), without a display")
    env_a = _fast_render(gym.make(env_id, camera_id=0, render_mode=render_mode,
                                  **RENDER_SIZE).unwrapped)
    env_b = _fast_render(gym.make(env_id, camera_id=0, render_mode=render_mode,
                                  **RENDER_SIZE).unwrapped)
    env_c = _fast_render(gym.make(env_id, camera_id=-1, render_mode=render_mode,
                                  **RENDER_SIZE).unwrapped)
    try:
        assert env_a.mujoco_renderer.camera_id == env_b.mujoco_renderer.camera_id
        assert env_a.mujoco_renderer.camera_id != env_c.mujoco_renderer.camera_id

        if render_mode == "rgbd_tuple":
            rgb_a, depth_a = env_a.render()
            rgb_b, depth_b = env_b.render()
            rgb_c, depth_c = env_c.render()
            assert (rgb_a == rgb_b).all()
            assert (depth_a == depth_b).all()
            assert (rgb_a != rgb_c).any()
            assert (depth_a != depth_c).any()

        elif render_mode != "human":
            assert (env_a.render() == env_b.render()).all()
            assert (env_a.render() != env_c.render()).any()
    finally:
        for env in (env_a, env_b, env_c):
            env.close()


@pytest.mark.parametrize("env_id", ONE_PER_MODEL)
def test_rgbd_tuple(env_id):
    """Assert that rgbd_tuple is the proper combination of rgb and depth images as tuple"""
    env_a = _fast_render(gym.make(env_id, render_mode="rgbd_tuple", **RENDER_SIZE).unwrapped)
    env_b = _fast_render(gym.make(env_id, render_mode="rgb_array", **RENDER_SIZE).unwrapped)
    env_c = _fast_render(gym.make(env_id, render_mode="depth_array", **RENDER_SIZE).unwrapped)
    try:
        rgb_a, depth_a = env_a.render()
        rgb_b = env_b.render()
        depth_c = env_c.render()

        assert isinstance(rgb_a, np.ndarray)
        assert isinstance(depth_c, np.ndarray)
        assert rgb_a.dtype == np.uint8
        assert depth_a.dtype == np.float32
        assert rgb_a.ndim == 3
        assert depth_a.ndim == 2

        assert (rgb_a == rgb_b).all()
        assert (depth_a == depth_c).all()
    finally:
        for env in (env_a, env_b, env_c):
            env.close()


# -- tests/envs/registration/test_make_vec.py ----------------------------------------------
@pytest.mark.parametrize("env_id", NATIVE)
def test_make_vec_env_id(env_id):
    """Ensure that the ``gym.make_vec`` creates the right environment."""
    env = gym.make_vec(env_id)
    assert isinstance(env, load_reference(TASKS[env_id].vector_entry_point))
    assert env.num_envs == 1
    env.close()


@pytest.mark.parametrize("env_id", NATIVE)
@pytest.mark.parametrize("num_envs", [1, 3])
@pytest.mark.parametrize("vectorization_mode", ["vector_entry_point", "async", "sync"])
def test_make_vec_num_envs(env_id, num_envs, vectorization_mode):
    """Test that the ``gym.make_vec`` num_envs parameter works."""
    if vectorization_mode == "async":
        pytest.skip("AsyncVectorEnv runs Gymnasium's own code on gym.make envs (as "
                    "SyncVectorEnv does, which Gymnasium's tests check it against); its "
                    "worker processes would cost seconds here and test nothing of this suite")
    env = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode=vectorization_mode)
    assert env.num_envs == num_envs
    env.close()


@pytest.mark.parametrize("env_id", NATIVE)
def test_make_vec_render_mode(env_id):
    envs = gym.make_vec(env_id, vectorization_mode="vector_entry_point")
    assert envs.render_mode is None
    envs.close()

    envs = gym.make_vec(env_id, render_mode="rgb_array",
                        vectorization_mode="vector_entry_point")
    assert envs.render_mode == "rgb_array"
    envs.close()



# -- the project's own: where it follows Gymnasium with a choice, or differs ---------------
def test_random_initial_attitude_is_a_draw_not_reset_noise():
    """TailReorient3D's documented exception to ``test_reset_noise_scale``: with its default
    ``random_initial_attitude`` the start attitude is drawn whatever ``reset_noise_scale``,
    and everything else starts at ``init_qpos``/``init_qvel``."""
    env = gym.make("hopper_envs/TailReorient3D-v0", reset_noise_scale=0).unwrapped
    env.reset(seed=0)
    quat = slice(3, 7)  # the free joint's attitude
    assert not np.array_equal(env.data.qpos[quat], env.init_qpos[quat])
    assert np.array_equal(np.delete(env.data.qpos, quat), np.delete(env.init_qpos, quat))
    assert np.array_equal(env.data.qvel, env.init_qvel)


@pytest.mark.parametrize("kwargs, match", [
    (dict(camera_id=0, camera_name="side"), "camera_id=0 and camera_name='side'"),
    (dict(camera_id=2), "camera_id=2: the model has 2 cameras"),
    (dict(camera_id=1.0), "camera_id must be an int"),
    (dict(camera_name="top"), "camera_name='top'"),
])
def test_bad_camera_arguments_name_the_argument(kwargs, match):
    with pytest.raises(ValueError, match=re.escape(match)):
        gym.make("hopper_envs/VerticalHop-v0", **kwargs)
