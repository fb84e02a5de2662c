"""An open-loop bound on the final attitude error of ``TailReorient3D-v0``.

``python -m baselines.tail3d_oracle [--episodes N] [--seed S] [--maxiter K] [--knots M]``
prints, for each of ``N`` flights (seeds ``S``, ``S + 1`` ..., commands spread evenly over
the angle range as ``python -m eval`` spreads them), the commanded angle, the analytic
baseline's final attitude error and the *oracle's*, then the means, the ratio
oracle / baseline and the means split at a command of 80 degrees.

The oracle is not a policy. For one episode, fixed by its reset seed and options, the
flight is a deterministic function of the 50 x 3 actions: resetting with the same seed and
options and replaying the same actions gives the same trajectory bit for bit. The oracle
optimises that whole action sequence, knowing the episode in full (initial attitude,
command, the physics), to minimise the final attitude error ``info["attitude_error"]`` at
the flight's last step (truncation at 50 steps); nothing else counts (``reward_ctrl`` and
the other reward terms are ignored). It starts from the baseline's own action sequence
(``baselines.make_baseline``, as ``baselines.tail3d_split`` runs it) and adds per-joint
offsets, a clamped cubic B-spline of ``M`` coefficients per actuator (pitch, yaw,
extension) over the flight, clipped to the action box [-1, 1]. The offsets' coefficients
are fitted by ``scipy.optimize.least_squares`` (trust-region reflective, bounds, a
forward-difference Jacobian) on the final attitude error *vector*
``info["attitude_error_vec"]`` (body-frame rotation vector, degrees), whose norm is the
error: a Gauss-Newton fit of three residuals, which converges in far fewer rollouts than
a scalar minimiser of the norm. Zero offsets replay the baseline exactly, and the oracle
returns the best rollout it evaluated, so it never ends worse than the baseline.

What it shows: an action sequence reaching the oracle's error exists for that episode,
so that error bounds from above the least error the robot can physically reach in that
flight (servo bandwidth, joint range, the 0.5 s flight, the conserved zero momentum all
included). It says nothing of whether a policy that sees only the observation can find
such a sequence (the oracle knows the episode in full), and an error it leaves is no
lower bound (a local optimiser, a spline of few coefficients, a budget of iterations).
Seeds stay below the test split (10000 up, ``hopper_envs.protocol``); the default is the
validation range's first seed, 5000, and its 50 episodes are those of ``python -m eval
select --episodes 50``.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass

import numpy as np

from hopper_envs.baselines import make_baseline
from hopper_envs.protocol import SPLITS

ENV = "hopper_envs/TailReorient3D-v0"
#: default episodes, first seed, optimiser iterations and spline coefficients per actuator
EPISODES, SEED, MAXITER, KNOTS = 50, SPLITS["validation"][0], 20, 8
#: forward-difference step of the Jacobian, in action units (well above float32's
#: resolution of the actions, about 6e-8)
DIFF_STEP = 1e-4
#: bound on each spline coefficient, in action units (the action box is 2 wide)
COEFFICIENT_BOUND = 2.0
#: commands at or above this angle (degrees) are reported apart
LARGE_COMMAND_DEG = 80.0


@dataclass(frozen=True)
class OracleResult:
    """One episode's baseline and oracle.

    Attributes:
        seed: the reset seed.
        options: the reset options (the commanded ``target_angle``, rad).
        baseline_actions: ``(steps, 3)`` float32, the baseline's action sequence.
        baseline_error: the baseline's final attitude error, rad.
        actions: ``(steps, 3)`` float32, the oracle's action sequence.
        error: the oracle's final attitude error, rad (``actions`` replay to it bit for bit).
        rollouts: flights the optimiser simulated.
    """

    seed: int
    options: dict
    baseline_actions: np.ndarray
    baseline_error: float
    actions: np.ndarray
    error: float
    rollouts: int

    @property
    def target_angle_deg(self) -> float:
        """The commanded rotation angle, degrees."""
        return math.degrees(self.options["target_angle"])


def make_env():
    """A ``TailReorient3D-v0`` env from ``gymnasium.make`` (its time limit truncates the
    flight at 50 steps)."""
    import gymnasium as gym

    import hopper_envs  # noqa: F401 (registers the env)

    return gym.make(ENV)


def baseline_rollout(env, controller, seed: int, options: dict) -> tuple[np.ndarray, float]:
    """Run the baseline ``controller`` for one flight.

    Args:
        env: the (wrapped) env of ``make_env``.
        controller: ``make_baseline(ENV, env.unwrapped)``.
        seed, options: the episode's reset seed and options.

    Returns:
        ``(actions, error)``: the ``(steps, 3)`` float32 actions it took and the final
        attitude error (rad).
    """
    u = env.unwrapped
    env.reset(seed=seed, options=options)
    controller.reset()
    actions, terminated, truncated = [], False, False
    while not (terminated or truncated):
        action = controller.act(u)
        actions.append(action)
        _, _, terminated, truncated, info = env.step(action)
    return np.array(actions, dtype=np.float32), float(info["attitude_error"])


def replay(env, seed: int, options: dict, actions: np.ndarray) -> tuple[float, np.ndarray]:
    """Reset with ``seed`` and ``options`` and play ``actions`` open loop.

    Returns:
        ``(error, error_vec)`` at the flight's last step: the attitude error (rad) and its
        rotation vector (body frame, rad). A flight that ends early (a physics error) or
        does not end with the actions counts as the largest error, pi, along x_b.
    """
    env.reset(seed=seed, options=options)
    terminated = truncated = False
    for action in actions:
        _, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    if terminated or not truncated:
        return math.pi, np.array([math.pi, 0.0, 0.0])
    return float(info["attitude_error"]), np.asarray(info["attitude_error_vec"], dtype=float)


def offset_basis(steps: int, knots: int, degree: int = 3) -> np.ndarray:
    """The ``(steps, knots)`` design matrix of a clamped B-spline of ``degree`` with
    ``knots`` coefficients (uniform interior knots) on the flight's ``steps`` control steps:
    ``basis @ coefficients`` is the offset at each step."""
    from scipy.interpolate import BSpline

    if not degree + 1 <= knots <= steps:
        raise ValueError(f"knots={knots}: needs {degree + 1} <= knots <= steps={steps}")
    interior = np.linspace(0.0, 1.0, knots - degree + 1)
    t = np.concatenate([np.zeros(degree), interior, np.ones(degree)])
    return BSpline.design_matrix(np.linspace(0.0, 1.0, steps), t, degree).toarray()


def optimise_episode(env, controller, seed: int, options: dict, maxiter: int = MAXITER,
                     knots: int = KNOTS) -> OracleResult:
    """The oracle of one episode (see the module docstring).

    Args:
        env: the (wrapped) env of ``make_env``.
        controller: the baseline, ``make_baseline(ENV, env.unwrapped)``.
        seed, options: the episode's reset seed and options.
        maxiter: the optimiser's iterations (``least_squares``' ``max_nfev``; each also
            costs a forward-difference Jacobian of ``3 * knots`` rollouts).
        knots: spline coefficients per actuator.

    Returns:
        The ``OracleResult``: the best action sequence of every rollout evaluated, never
        worse than the baseline's (the first rollout is the baseline's sequence).
    """
    from scipy.optimize import least_squares

    if maxiter < 1:
        raise ValueError(f"maxiter={maxiter}: needs at least one iteration")
    base, base_error = baseline_rollout(env, controller, seed, options)
    basis = offset_basis(len(base), knots)
    best = {"error": math.inf, "actions": base, "rollouts": 0}

    def residual(coefficients: np.ndarray) -> np.ndarray:
        offsets = basis @ coefficients.reshape(knots, base.shape[1])
        actions = np.clip(base + offsets, -1.0, 1.0).astype(np.float32)
        error, vector = replay(env, seed, options, actions)
        best["rollouts"] += 1
        if error < best["error"]:
            best.update(error=error, actions=actions)
        return np.degrees(vector)

    least_squares(residual, np.zeros(knots * base.shape[1]), bounds=(-COEFFICIENT_BOUND,
                  COEFFICIENT_BOUND), diff_step=DIFF_STEP, max_nfev=maxiter, xtol=1e-15,
                  ftol=1e-15, gtol=1e-15)
    return OracleResult(seed=seed, options=options, baseline_actions=base,
                        baseline_error=base_error, actions=best["actions"],
                        error=best["error"], rollouts=best["rollouts"])


def episode_grid(env, episodes: int, seed: int) -> list[tuple[int, dict]]:
    """``(seed, options)`` of each episode: seeds ``seed`` .., commands spread evenly over
    the range (``hopper_envs.rollout.command_grid``, as ``python -m eval``). Raises
    ``ValueError`` for fewer than one episode or seeds outside 0 .. 9999 (the test split's
    seeds are never used)."""
    from hopper_envs.rollout import command_grid

    if episodes < 1:
        raise ValueError(f"episodes={episodes}: needs at least one episode")
    end = SPLITS["test"][0]
    if seed < 0 or seed + episodes > end:
        raise ValueError(f"seed={seed}: seeds {seed}..{seed + episodes - 1} leave 0..{end - 1}"
                         " (the test split, 10000 up, is never used)")
    return [(seed + i, options) for i, options in enumerate(command_grid(env, episodes))]


def oracle_report(episodes: int = EPISODES, seed: int = SEED, maxiter: int = MAXITER,
                  knots: int = KNOTS, progress: bool = True) -> list[OracleResult]:
    """The oracle on ``episodes`` flights from ``seed`` (``episode_grid``), with a tqdm bar
    where tqdm is importable and ``progress`` is set. Returns one ``OracleResult`` per
    episode."""
    env = make_env()
    grid = episode_grid(env, episodes, seed)
    controller = make_baseline(ENV, env.unwrapped)
    results, bar = [], _progress(len(grid), progress)
    for episode_seed, options in grid:
        results.append(optimise_episode(env, controller, episode_seed, options, maxiter, knots))
        if bar is not None:
            bar.set_postfix(oracle_deg=f"{math.degrees(results[-1].error):.2g}")
            bar.update()
    if bar is not None:
        bar.close()
    env.close()
    return results


def summary(results: list[OracleResult]) -> dict[str, dict[str, float]]:
    """Mean final errors (degrees) of baseline and oracle, and their ratio, over all
    episodes (``all``) and split at ``LARGE_COMMAND_DEG`` (``large``, ``small``; NaN where
    a group is empty)."""
    groups = {"all": results,
              "large": [r for r in results if r.target_angle_deg >= LARGE_COMMAND_DEG],
              "small": [r for r in results if r.target_angle_deg < LARGE_COMMAND_DEG]}
    table = {}
    for name, rows in groups.items():
        base = float(np.mean([math.degrees(r.baseline_error) for r in rows])) if rows \
            else math.nan
        oracle = float(np.mean([math.degrees(r.error) for r in rows])) if rows else math.nan
        table[name] = {"episodes": len(rows), "baseline_deg": base, "oracle_deg": oracle,
                       "ratio": oracle / base if rows and base > 0 else math.nan}
    return table


def _progress(total: int, enabled: bool):
    """A tqdm bar of ``total`` episodes, or None (disabled, or tqdm missing)."""
    if not enabled:
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm(total=total, desc="oracle", unit="episode")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m baselines.tail3d_oracle",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, default=EPISODES,
                        help=f"flights, commands spread over the range (default {EPISODES})")
    parser.add_argument("--seed", type=int, default=SEED,
                        help=f"first reset seed, below 10000 (default {SEED}, validation)")
    parser.add_argument("--maxiter", type=int, default=MAXITER,
                        help=f"optimiser iterations per episode (default {MAXITER})")
    parser.add_argument("--knots", type=int, default=KNOTS,
                        help=f"spline coefficients per actuator (default {KNOTS})")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    results = oracle_report(args.episodes, args.seed, args.maxiter, args.knots,
                            progress=not args.no_progress)
    print(f"{'seed':>5s} {'command_deg':>11s} {'baseline_deg':>12s} {'oracle_deg':>11s} "
          f"{'max_offset':>10s} {'rollouts':>8s}")
    for r in results:
        offset = float(np.abs(r.actions - r.baseline_actions).max())
        print(f"{r.seed:5d} {r.target_angle_deg:11.2f} {math.degrees(r.baseline_error):12.4f} "
              f"{math.degrees(r.error):11.2e} {offset:10.3f} {r.rollouts:8d}")
    for name, row in summary(results).items():
        label = {"all": "all", "large": f">= {LARGE_COMMAND_DEG:g} deg",
                 "small": f"< {LARGE_COMMAND_DEG:g} deg"}[name]
        print(f"{label:10s} ({row['episodes']:2d} episodes) baseline {row['baseline_deg']:.4f} "
              f"deg  oracle {row['oracle_deg']:.2e} deg  oracle/baseline {row['ratio']:.2e}")


if __name__ == "__main__":
    main()
