"""The front flip's sizing (hopping-robot document, sec. 8-9), printed for this robot, and
the flip baseline's flips in simulation against the prediction of eq. (81)/(109).

``python -m baselines.flip_sizing [--episodes N] [--seed S]``
"""

from __future__ import annotations

import numpy as np

from hopper_envs.baselines.flip import FlipController
from hopper_envs.analytic.flip import FlipSizing


def main(argv=None) -> int:
    """``python -m baselines.flip_sizing``: the flip sizing of sec. 8-9 for this robot, and the
    baseline's flips in simulation against eq. (81)/(109)'s prediction."""
    import argparse

    import gymnasium as gym

    import hopper_envs  # noqa: F401

    parser = argparse.ArgumentParser(prog="python -m baselines.flip_sizing",
                                     description=main.__doc__)
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--seed", type=int, default=20_000, help="first seed (not eval's)")
    args = parser.parse_args(argv)

    env = gym.make("hopper_envs/FrontFlip-v0")
    controller = FlipController(env.unwrapped)
    g = controller.gains
    s = controller.plan(g.flip_height)
    print(f"Sizing (flip hop {s.hop_height:.3f} m, T_thrust {s.thrust_time * 1e3:.1f} ms):")
    rows = [("I_stance, tail extended", s.inertia_stance, "kg m^2"),
            ("I_flight, tail retracted", s.inertia_flight, "kg m^2"),
            ("T_flight, eq. (78)", s.flight_time, "s"),
            ("phi_dot*, eq. (79)", s.flight_rate, "rad/s"),
            ("phi_dot**, eq. (106) corrected", s.takeoff_rate, "rad/s"),
            ("take-off angular momentum", s.angular_momentum, "N m s"),
            ("hip torque with retraction, eq. (109) corrected", s.torque, "N m"),
            ("hip torque without retraction, eq. (81)", s.torque_without_retraction, "N m"),
            ("hip motor limit", env.unwrapped.physics.actuator_limit("hip"), "N m")]
    for name, value, unit in rows:
        print(f"  {name:50s} {value:8.4f} {unit}")
    print("\nTail travel (the same flip hop): retraction, I_flight / I_stance, hip torque (109)")
    for travel in (0.10, 0.15, controller.travel):
        inertia = env.unwrapped.physics.pitch_inertia_at(travel)
        sized = FlipSizing(s.hop_height, s.thrust_time, s.inertia_stance, inertia)
        print(f"  {travel:.2f} m   {inertia / s.inertia_stance:.3f}   {sized.torque:.1f} N m")

    flips, successes = [], 0
    for i in range(args.episodes):
        env.reset(seed=args.seed + i)
        controller.reset()
        while True:
            _, _, terminated, truncated, info = env.step(controller.act(env.unwrapped))
            if terminated or truncated:
                break
        successes += bool(info["success"])
        flips.extend(controller.log)
    print(f"\nSimulation ({args.episodes} episodes, seeds {args.seed}..): success rate "
          f"{successes / args.episodes:.2f}")
    if flips:
        impulse = np.array([f["applied_torque"] * f["torque_time"] for f in flips])
        momentum = np.array([f["takeoff_momentum"] for f in flips])
        predicted = np.array([f["predicted_torque"] for f in flips])
        thrust = np.array([f["thrust_time"] for f in flips])
        needed = impulse / thrust  # the constant torque over the measured thrust phase
        print(f"  take-off momentum {momentum.mean():.3f} ± {momentum.std():.3f} N m s "
              f"(target {g.rate_margin:.2f} x {s.angular_momentum:.3f})")
        print(f"  thrust phase {thrust.mean() * 1e3:.1f} ms "
              f"(pi / (2 omega): {controller.thrust_time * 1e3:.1f})")
        print(f"  hip torque needed (applied impulse / thrust time) {needed.mean():.1f} ± "
              f"{needed.std():.1f} N m against eq. (109)'s {predicted.mean():.1f} N m: "
              f"x{needed.mean() / predicted.mean():.2f}")
        print(f"  momentum per unit of hip impulse {np.mean(momentum / impulse):.2f} "
              "(1.0 if the ground reaction's moment were the hip torque alone)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
