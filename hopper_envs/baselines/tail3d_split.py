"""The baseline's success split by command axis class for ``TailReorient3D-v0``.

``python -m baselines.tail3d_split`` prints, for commands about the directly driven axes
(``driven``: axes in the x_b-y_b plane), about the tail axis (``twist``: z_b) and about any
axis (``sphere``, the env's default), the mean final attitude error and the success rate on
the evaluation seeds of ``python -m eval`` (10000-10019, commands spread over the range).
"""

from __future__ import annotations

import math

import numpy as np

from hopper_envs.baselines import make_baseline

ENV = "hopper_envs/TailReorient3D-v0"
def split_report(episodes: int = 20, seed: int = 10_000) -> dict[str, dict[str, float]]:
    """The baseline on ``episodes`` flights per axis class (``driven``: axes in the x_b-y_b
    plane; ``twist``: z_b; ``sphere``: any axis), commands spread over the angle range, seeds
    ``seed``.. as in ``python -m eval``. Returns mean final error (deg) and success rate."""
    import gymnasium as gym

    import hopper_envs  # noqa: F401 (registers the env)

    report = {}
    for distribution in ("driven", "twist", "sphere"):
        env = gym.make(ENV, axis_distribution=distribution)
        u = env.unwrapped
        controller = make_baseline(ENV, u)
        errors = []
        for i in range(episodes):
            fraction = i / max(1, episodes - 1)
            env.reset(seed=seed + i, options=u.command_options(fraction))
            controller.reset()
            terminated = truncated = False
            while not (terminated or truncated):
                _, _, terminated, truncated, info = env.step(controller.act(u))
            errors.append(math.degrees(info["attitude_error"]))
        errors = np.array(errors)
        report[distribution] = {"attitude_error_deg": float(errors.mean()),
                                "attitude_error_deg_max": float(errors.max()),
                                "success_rate": float(np.mean(errors <= 5.0))}
        env.close()
    return report


if __name__ == "__main__":
    for name, row in split_report().items():
        print(f"{name:7s} attitude_error_deg {row['attitude_error_deg']:.3f} "
              f"(max {row['attitude_error_deg_max']:.2f})  success_rate "
              f"{row['success_rate']:.2f}")
