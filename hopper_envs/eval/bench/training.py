"""Training figures: PPO end to end, rollouts and updates, in env steps per second, with
the share of its time in PPO's update (``bench_ppo``), and SB3 against Ray RLlib
(``bench_rllib``)."""

from __future__ import annotations

import time

import numpy as np

from hopper_envs.eval.bench.shipped import shipped_residual_config
from hopper_envs.eval.bench.timing import TimedMethod, figures_of, time_rounds


def time_ppo(env_id: str, vec: str, steps: int, n_envs: int | None = None,
             config: dict | None = None, split: dict | None = None) -> float:
    """Seconds per env step of PPO learning ``steps`` env steps with the env's yml block
    (or ``config``, a run's ``config.yml``: with ``residual_scale``, a residual run, and
    with ``action_repeat``, each action held for that many env steps, each agent step then
    counting that many env steps) on ``--vec vec`` (``n_envs`` sub-envs with the same
    rollout size, when given), on one torch thread. A dict ``split`` gets ``"update"``: the
    share of that time in PPO's update (``PPO.train``), the rest being the rollouts."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    from hopper_envs.train.envs import EnvRecipe
    from hopper_envs.train.recipe import (algo_arguments, load_hyperparams, policy_arguments,
                                          zoo_expression)
    from hopper_envs.train.sb3 import build_model
    from hopper_envs.train.vec_env import make_venv

    torch.set_num_threads(1)
    config = dict(config or load_hyperparams("ppo", env_id))
    if n_envs is not None:
        rollout = config["n_envs"] * config["n_steps"]
        config["n_envs"], config["n_steps"] = n_envs, max(1, rollout // n_envs)
    recipe = EnvRecipe.from_config(env_id, config, residual="residual_scale" in config)
    repeat = recipe.action_repeat
    venv = make_venv(vec, recipe, config["n_envs"], 0)
    if config.get("normalize"):
        venv = VecNormalize(venv, **zoo_expression(config["normalize"]))
    model = build_model(PPO, config, venv, 0, policy_arguments(config, env_id),
                        algo_arguments(config))
    rollout = config["n_envs"] * config["n_steps"]  # agent steps
    total = max(rollout, steps // repeat // rollout * rollout)
    updating = TimedMethod(model, "train")
    t = time.perf_counter()
    model.learn(total_timesteps=total)
    elapsed = time.perf_counter() - t
    venv.close()
    if split is not None:
        split["update"] = updating.seconds / elapsed
    return elapsed / (total * repeat)


def bench_ppo(env_id: str, steps: int, repeats: int = 1) -> dict:
    """The vector table's PPO figures, each PPO end to end for ``steps`` env steps
    (``--ppo-steps``, ``time_ppo``):

    * ``ppo dummy``, ``ppo native``: with the env's yml block, on SB3's ``DummyVecEnv``
      (today's path) and on the native vector env;
    * ``ppo native 64``: the same on 64 native sub-envs with the block's rollout size
      (``n_steps`` = block ``n_envs * n_steps / 64``);
    * ``ppo residual``, where a PPO residual is shipped: with its recipe (its first seed's
      ``config.yml``: block, residual scale, action repeat) on the vector env that ``python
      -m train`` picks for it, and ``ppo residual 16``: the same on 16 native sub-envs with
      the recipe's rollout size. With an action repeat K, each agent step is K env steps
      and the figure counts env steps.

    In ``repeats`` rounds (``--ppo-repeats``) that time each in turn (``time_rounds``,
    ``figures_of``): each figure's best round; ``"<figure> update share"``, the share of
    its time in PPO's update (``PPO.train``), its rounds' median, which gives the env
    steps/s it would reach were its rollouts free (its rate over that share: how far a
    faster env could take that recipe); and its ratio to ``ppo dummy``, the median of the
    rounds' ratios, under ``"<figure>/ppo dummy"`` (each round's under ``"<figure>/ppo
    dummy rounds"``). In the vector table, the PPO figures' ratio to raw is against the
    best raw."""
    from hopper_envs.train.vec_env import default_vec

    shares: dict[str, list[float]] = {}

    def timer(name, *args, **kwargs):
        def run():
            split: dict = {}
            seconds = time_ppo(env_id, *args, split=split, **kwargs)
            shares.setdefault(name, []).append(split["update"])
            return seconds
        return run

    timers = {"ppo dummy": timer("ppo dummy", "dummy", steps),
              "ppo native": timer("ppo native", "native", steps),
              "ppo native 64": timer("ppo native 64", "native", steps, n_envs=64)}
    recipe = shipped_residual_config(env_id)
    if recipe is not None:
        timers["ppo residual"] = timer("ppo residual", default_vec(env_id, recipe["n_envs"]),
                                       steps, config=recipe)
        timers["ppo residual 16"] = timer("ppo residual 16", "native", steps, n_envs=16,
                                          config=recipe)
    out = figures_of(time_rounds(timers, repeats), base="ppo dummy")
    out.update({f"{name} update share": float(np.median(s)) for name, s in shares.items()})
    return out


def bench_rllib(env_ids, steps: int) -> dict:
    """``--rllib``: PPO env steps/s, by env id, each for ``steps`` steps in one local Ray
    cluster: ``sb3 native``, SB3 on the native vector env (the env's ppo.yml block,
    ``time_ppo``), and ``rllib 1``, ``rllib 2``, Ray RLlib (``train/rllib.py``, its
    rllib_ppo.yml block) with 1 and 2 env runners (needs the ``rllib`` extra)."""
    from hopper_envs.train import rllib

    out = {}
    for env_id in env_ids:
        out[env_id] = {"sb3 native": 1.0 / time_ppo(env_id, "native", steps)}
        for runners in (1, 2):
            out[env_id][f"rllib {runners}"] = 1.0 / rllib.time_ppo(env_id, runners, steps)
    return out
