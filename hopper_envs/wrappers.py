"""Wrappers: residual learning on top of an analytic controller."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np


class ResidualWrapper(gym.Wrapper):
    """``action = clip(baseline(env) + scale * learned, -1, 1)``.

    The baseline controller (``reset()``, ``act(unwrapped_env) -> action``) runs inside the
    wrapper, so a learner only supplies the correction. ``scale = 0`` reproduces the
    baseline exactly. The applied and baseline actions are in ``info["action_total"]`` and
    ``info["action_baseline"]``.

    Args:
        env: an environment of this suite.
        controller: the baseline controller, bound to ``env.unwrapped``.
        scale: residual scale, >= 0, in units of the normalised action.
    """

    def __init__(self, env: gym.Env, controller, scale: float = 0.3):
        super().__init__(env)
        if isinstance(scale, bool) or not isinstance(scale, (int, float, np.floating)) \
                or not math.isfinite(scale) or scale < 0:
            raise ValueError(f"scale must be a finite number >= 0, got {scale!r}")
        self.controller = controller
        self.scale = float(scale)

    def reset(self, **kwargs):
        observation, info = self.env.reset(**kwargs)
        self.controller.reset()
        return observation, info

    def step(self, action):
        learned = np.asarray(action, dtype=np.float32)
        if learned.shape != self.action_space.shape:
            raise ValueError(f"action has shape {learned.shape}, "
                             f"expected {self.action_space.shape}")
        if not np.isfinite(learned).all():
            raise ValueError(f"action must be finite, got {learned.tolist()}")
        baseline = self.controller.act(self.env.unwrapped)
        total = np.clip(baseline + np.float32(self.scale) * learned, -1.0, 1.0)
        observation, reward, terminated, truncated, info = self.env.step(total)
        info["action_baseline"] = baseline
        info["action_total"] = total
        return observation, reward, terminated, truncated, info
