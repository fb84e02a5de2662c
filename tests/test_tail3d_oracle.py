"""baselines.tail3d_oracle: the open-loop oracle never ends worse than the baseline, and
its actions replay to its reported error bit for bit."""

import numpy as np
import pytest

from hopper_envs.baselines import make_baseline
from hopper_envs.baselines import tail3d_oracle as oracle


def test_oracle_is_no_worse_than_the_baseline_and_replays_bit_for_bit():
    env = oracle.make_env()
    (seed, options), = oracle.episode_grid(env, 1, 5000)  # the middle of the range
    controller = make_baseline(oracle.ENV, env.unwrapped)
    result = oracle.optimise_episode(env, controller, seed, options, maxiter=2)
    assert result.actions.shape == result.baseline_actions.shape == (50, 3)
    assert result.actions.dtype == np.float32
    assert np.all(np.abs(result.actions) <= 1.0)
    assert 0.0 <= result.error <= result.baseline_error
    # replaying either sequence gives the reported errors, to the last bit
    assert oracle.replay(env, seed, options, result.actions)[0] == result.error
    assert oracle.replay(env, seed, options, result.baseline_actions)[0] \
        == result.baseline_error
    env.close()


@pytest.mark.parametrize("episodes, seed", [(0, 5000), (1, -1), (2, 9999)])
def test_episode_grid_rejects_bad_episodes_and_seeds(episodes, seed):
    env = oracle.make_env()
    with pytest.raises(ValueError):
        oracle.episode_grid(env, episodes, seed)
    env.close()
