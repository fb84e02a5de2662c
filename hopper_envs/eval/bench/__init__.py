"""``python -m eval bench``: control steps per second of every env, against MuJoCo itself.

It prints, as Markdown tables on stdout:

* the single-env table: every env's ``raw`` MuJoCo limit, bare ``env``, ``gym.make``,
  ``baseline`` and ``residual`` steps/s, each with its ratio to raw, and Gymnasium's
  ``Hopper-v5`` in the same run (``single.bench_env``, ``single.bench_gymnasium_hopper``);
* for the tasks with a native vector env, the vector table: the native env at N = 1, 16
  and 64, its paired timing, physics, Python and bound, the bare batch, ``native 64 /
  batch 64``, Gymnasium's vector envs and the residual vector env
  (``vector.bench_vector``), and PPO end to end (``training.bench_ppo``); under it, the
  lowest and highest round's ratio, PPO's update share and PPO against ``ppo dummy``;
* the seconds of ``python -m eval``'s episodes of each shipped policy against the
  baseline's (``single.time_eval``);
* with ``--rllib``, SB3's PPO against Ray RLlib's (``training.bench_rllib``);

and, with ``--json``, every figure and every round's ratio (``report``). Each figure is
defined in the docstring of the function that computes it; the rounds that time a row's
figures in turn, and the ratios drawn from them, are in ``timing``.
"""

from hopper_envs.eval.bench.cli import main
from hopper_envs.eval.bench.report import spread, to_dummy, update_share
from hopper_envs.eval.bench.single import (bench_env, bench_gymnasium_hopper, per_step_ratio,
                                           time_eval, time_residual)
from hopper_envs.eval.bench.timing import (TimedMethod, figures_of, time_in_turn, time_raw,
                                           time_rounds, time_steps)
from hopper_envs.eval.bench.training import bench_ppo, bench_rllib, time_ppo
from hopper_envs.eval.bench.vector import (bench_vector, native_to_batch, python_and_bound,
                                           time_batch, time_paired, time_vector)

__all__ = ["TimedMethod", "bench_env", "bench_gymnasium_hopper", "bench_ppo", "bench_rllib",
           "bench_vector", "figures_of", "main", "native_to_batch", "per_step_ratio",
           "python_and_bound", "spread", "time_batch", "time_eval", "time_in_turn",
           "time_paired", "time_ppo", "time_raw", "time_residual", "time_rounds", "time_steps",
           "time_vector", "to_dummy", "update_share"]
