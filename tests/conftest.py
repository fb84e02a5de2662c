import os

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering
# one torch (and BLAS) thread per test worker: the workers already fill the cores, and
# oversubscribed intra-op threads slow small-batch inference many times over
os.environ.setdefault("OMP_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import pytest  # noqa: E402

import hopper_envs  # noqa: E402

ENV_IDS = list(hopper_envs.ENV_IDS)


@pytest.fixture(params=ENV_IDS)
def env_id(request):
    return request.param


@pytest.fixture
def env(env_id):
    e = gym.make(env_id)
    yield e
    e.close()
