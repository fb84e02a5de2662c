"""``train.policies.deterministic_actions``: SB3's ``predict`` without its per-call costs,
bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from hopper_envs.train.loading import deterministic_actions, load_policy  # noqa: E402
from hopper_envs.train.policies import SHIPPED  # noqa: E402


@pytest.mark.parametrize("run", ["VerticalHop-v0/ppo_clone/seed_0",
                                 "TailReorient3D-v0/sac_residual/seed_0"])
def test_deterministic_actions_are_predict_bit_for_bit(run):
    loaded = load_policy(SHIPPED / run)
    model = loaded.model
    rng = np.random.default_rng(0)
    shape = model.observation_space.shape
    for rows in (1, 16):
        obs = rng.normal(scale=2.0, size=(rows, *shape))
        expected = model.predict(obs, deterministic=True)[0]
        fast = deterministic_actions(model, obs)
        assert fast.dtype == expected.dtype and fast.shape == expected.shape
        assert np.array_equal(fast, expected)
        # out of range for the clip (PPO) or the squashing (SAC)
        assert np.array_equal(deterministic_actions(model, 50 * obs),
                              model.predict(50 * obs, deterministic=True)[0])
