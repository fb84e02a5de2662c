"""The stable-baselines3 engine of ``python -m train`` (``--engine sb3``, the default):
build a run's vector env and model from its recipe, or load its newest checkpoint to
resume, and train it with the suite's callbacks.

``build_model`` is the one place a run's SB3 model is made; the benchmark's training
figures (``python -m eval bench``) call it too, so they time the model that training
trains.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import asdict
from pathlib import Path

import yaml
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.callbacks import CallbackList
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from hopper_envs._legacy import legacy_module_names
from hopper_envs.protocol import check_seeds
from hopper_envs.train import runs
from hopper_envs.train.actor import zero_residual_output
from hopper_envs.train.callbacks import (CriticWarmup, RewardTermLogger, RunCheckpointCallback,
                                         SaveVecNormalize, TaskMetricEvalCallback)
from hopper_envs.train.envs import EnvRecipe
from hopper_envs.train.imitate import ImitationSettings, clone
from hopper_envs.train.recipe import (LAYOUT_FLAGS, TRAINING_FLAGS, algo_arguments,
                                      flag_settings, load_hyperparams, parse_overrides,
                                      policy_arguments, resume_changes, zoo_expression)
from hopper_envs.train.vec_env import ActionCost, default_vec, has_native, make_venv

#: ``--algo`` -> the SB3 class
ALGOS = {"ppo": PPO, "sac": SAC}


#: PPO's Adam as SB3 makes it (``eps=1e-5``), with torch's multi-tensor (``foreach``)
#: kernels, which torch uses on CUDA only unless asked: on the CPU they update every
#: parameter in a few calls instead of one loop step each, with the same weights bit for
#: bit (``tests/test_sb3.py``)
PPO_OPTIMIZER = {"eps": 1e-5, "foreach": True}


def build_model(algo_cls, config: dict, venv, seed: int, policy_kwargs: dict,
                algo_kwargs: dict, verbose: int = 0, tensorboard_log: str | None = None,
                foreach: bool = True):
    """A new SB3 model of a run's recipe: ``algo_cls`` with the recipe's policy
    (``config["policy"]``) and arguments (``recipe.policy_arguments``,
    ``recipe.algo_arguments``) on ``venv``, seeded with ``seed``, on the CPU. A PPO
    policy whose recipe leaves the optimizer alone gets ``PPO_OPTIMIZER`` (``foreach``
    False: SB3's own, the for-loop kernels)."""
    policy_kwargs = dict(policy_kwargs)
    if foreach and algo_cls is PPO and "optimizer_kwargs" not in policy_kwargs \
            and "optimizer_class" not in policy_kwargs:
        policy_kwargs["optimizer_kwargs"] = dict(PPO_OPTIMIZER)
    return algo_cls(config["policy"], venv, seed=seed, device="cpu", verbose=verbose,
                    tensorboard_log=tensorboard_log, policy_kwargs=policy_kwargs,
                    **algo_kwargs)


def load_newest_checkpoint(run_dir: Path, algo_cls, venv, normalize: dict | None,
                            replay_buffer: bool):
    """The model of the newest complete checkpoint of ``run_dir`` that loads, and its env:
    ``venv`` wrapped, when ``normalize`` is given, in the checkpoint's VecNormalize (a new
    one made with ``normalize`` where the checkpoint has none).

    A checkpoint marked complete can still be unreadable (a disk that filled up while it
    was copied, a file truncated by hand): it is named on stderr, kept on disk, and the one
    before it is tried. Exits with one line when no checkpoint loads.
    """
    checkpoints = runs.complete_checkpoints(run_dir)
    if not checkpoints:
        raise runs.resume_error(run_dir, "no complete checkpoint to resume from")
    for checkpoint in checkpoints:
        try:
            env = venv
            stats = checkpoint / "vecnormalize.pkl"
            if normalize is not None and stats.is_file():
                env = VecNormalize.load(str(stats), venv)
                env.training = True
            elif normalize is not None:
                env = VecNormalize(venv, **normalize)
            with legacy_module_names():  # files from before 0.2 name train.features
                model = algo_cls.load(checkpoint / "model.zip", env=env, device="cpu",
                                      tensorboard_log=str(run_dir / "tb"))
            if replay_buffer and (checkpoint / "replay_buffer.pkl").is_file():
                model.load_replay_buffer(checkpoint / "replay_buffer.pkl")
        except Exception as exc:  # zipfile, pickle, torch and SB3 each raise their own
            print(f"python -m train: --resume {run_dir}: checkpoint {checkpoint.name} does "
                  f"not load ({type(exc).__name__}: {exc}); trying the one before",
                  file=sys.stderr)
            continue
        if checkpoint != checkpoints[0]:
            print(f"python -m train: resuming from {checkpoint.name}", file=sys.stderr)
        return model, env
    raise runs.resume_error(run_dir, f"none of its {len(checkpoints)} complete checkpoints "
                                 "loads")


def main(args, argv=None) -> Path:
    """``python -m train`` with ``--engine sb3``: ``args`` are ``hopper_envs.train.cli.Args``
    (``argv`` the command line, recorded in the run's ``command.txt``); the run folder."""
    algo_cls = ALGOS[args.algo]
    try:  # checked before a run folder is written
        native = has_native(args.env)
    except ValueError as error:
        raise SystemExit(f"python -m train: error: --env: {error}") from None
    if args.vec == "native" and not native:
        raise SystemExit(f"python -m train: error: --vec native: {args.env} has no native "
                         "vector env; use --vec dummy or subproc")
    if args.resume:
        run_dir = Path(args.resume)
        runs.check_run_folder(run_dir)
        saved = yaml.safe_load((run_dir / "args.yml").read_text())
        if saved.get("engine", "sb3") != "sb3":
            raise runs.resume_error(run_dir, f"a run of --engine {saved['engine']}; resume "
                                             f"it with --engine {saved['engine']}")
        if (saved["env"], saved["algo"], saved["residual"]) != (args.env, args.algo,
                                                                args.residual):
            raise SystemExit(f"--resume {run_dir}: run was {saved['env']} {saved['algo']} "
                             f"residual={saved['residual']}, not what the arguments ask")
        config = yaml.safe_load((run_dir / "config.yml").read_text())
        changed = resume_changes(args, config, algo_cls)
        if changed:
            raise runs.resume_error(run_dir, f"{', '.join(changed)} would change the run's "
                                             "recipe (its config.yml); start a new run for it")
        if args.timesteps is not None:  # a new total: the run goes on to it
            config["n_timesteps"] = int(args.timesteps)
    else:
        config = load_hyperparams(args.algo, args.env, args.residual)
        if args.imitate:
            config["imitate"] = {}
        if args.timesteps is not None:
            config["n_timesteps"] = args.timesteps
        config.update(flag_settings(args, LAYOUT_FLAGS).values())
        try:
            config.update(parse_overrides(args.hyperparams or [], config, algo_cls))
        except ValueError as error:
            raise SystemExit(f"python -m train: error: --hyperparams: {error}") from None
        config.update(flag_settings(args, TRAINING_FLAGS).values())
        if args.imitate:
            try:
                config["imitate"] = asdict(ImitationSettings.from_config(config["imitate"]))
            except (TypeError, ValueError) as error:
                raise SystemExit(f"python -m train: error: --hyperparams: {error}") from None
        try:  # (read before the run folder exists: a bad schedule writes nothing)
            algo_kwargs = algo_arguments(config)
            policy_kwargs = policy_arguments(config, args.env)
        except ValueError as error:
            raise SystemExit(f"python -m train: error: {error}") from None
        try:
            check_seeds("train", args.seed, config["n_envs"], "--seed")
        except ValueError as error:
            raise SystemExit(f"python -m train: error: {error} (its {config['n_envs']} "
                             "sub-envs take seed + i)") from None
        run_dir = runs.new_run_folder(args, argv, config, args.algo, asdict(args))

    recipe = EnvRecipe.from_config(args.env, config, args.residual)
    env_kwargs, scale = recipe.env_kwargs, recipe.residual_scale
    normalize = zoo_expression(config.get("normalize", "dict()")) if config.get("normalize") \
        else None
    vec = args.vec or default_vec(args.env, config["n_envs"])
    try:
        venv = make_venv(vec, recipe, config["n_envs"], args.seed)
    except ValueError as error:
        raise SystemExit(f"python -m train: error: --vec {vec}: {error}") from None
    # the evaluations play their own episodes (training_episodes); SB3's EvalCallback
    # only wants an env of the same spaces
    eval_venv = DummyVecEnv([recipe.make_env])
    if config.get("action_cost"):  # (wrapped alike: VecNormalize's synchronisation)
        try:
            venv = ActionCost(venv, config["action_cost"])
        except ValueError as error:
            raise SystemExit(f"python -m train: error: --hyperparams: {error}") from None
        eval_venv = ActionCost(eval_venv, config["action_cost"])

    if args.resume:
        model, venv = load_newest_checkpoint(run_dir, algo_cls, venv, normalize,
                                             replay_buffer=args.algo == "sac")
        done = model.num_timesteps
        if args.timesteps is not None:
            if args.timesteps <= done:
                raise runs.resume_error(run_dir, f"--timesteps {args.timesteps}: its "
                                                 f"newest checkpoint has {done} steps already")
            runs.set_total_steps(run_dir, config)
        runs.record_resume(run_dir, argv)
    else:
        if normalize is not None:
            venv = VecNormalize(venv, **normalize)
        model = build_model(algo_cls, config, venv, args.seed, policy_kwargs, algo_kwargs,
                            verbose=args.verbose, tensorboard_log=str(run_dir / "tb"))
        if config.get("residual_zero_init"):
            zero_residual_output(model)
        if config.get("imitate") is not None:
            clone(model, venv if normalize is not None else None, args.env, env_kwargs,
                  config["n_envs"], args.seed, ImitationSettings(**config["imitate"]),
                  run_dir, progress=args.progress_bar,
                  residual_scale=scale if args.residual else None)
        done = 0
    if normalize is not None:  # (EvalCallback checks that the two are wrapped alike)
        eval_venv = VecNormalize(eval_venv, training=False, norm_obs=venv.norm_obs,
                                 norm_reward=False)
    remaining = max(0, int(config["n_timesteps"]) - done)
    callbacks = CallbackList([
        CriticWarmup(int(config.get("residual_warmup_steps")
                         or config.get("critic_warmup_steps") or 0),
                     scale if args.residual else None),
        RewardTermLogger(),
        RunCheckpointCallback(run_dir, args.checkpoint_freq, args.keep_checkpoints,
                              replay_buffer=args.algo == "sac"),
        TaskMetricEvalCallback(
            args.env, env_kwargs, run_dir / "learning_curve.json", run_dir,
            json.loads((run_dir / "run.json").read_text()), eval_venv,
            n_eval_episodes=args.eval_episodes,
            eval_freq=max(1, args.eval_freq // config["n_envs"]),
            log_path=str(run_dir), best_model_save_path=str(run_dir / "best"),
            deterministic=True, verbose=args.verbose,
            callback_on_new_best=SaveVecNormalize(run_dir / "best")),
    ])
    started = time.perf_counter()
    model.learn(total_timesteps=remaining, callback=callbacks, reset_num_timesteps=False,
                progress_bar=args.progress_bar, tb_log_name="run")
    runs.record_wall_time(run_dir, done, model.num_timesteps, time.perf_counter() - started,
                          vec)
    final = run_dir / "final"
    final.mkdir(exist_ok=True)
    model.save(final / "model.zip")
    if isinstance(venv, VecNormalize):
        venv.save(str(final / "vecnormalize.pkl"))
    runs.write_checkpoint(run_dir / "checkpoints", model.num_timesteps, model,
                          venv if isinstance(venv, VecNormalize) else None,
                          replay_buffer=args.algo == "sac")
    runs.prune_checkpoints(run_dir, args.keep_checkpoints)
    print(f"run folder: {run_dir}  ({model.num_timesteps} steps)")
    venv.close()
    eval_venv.close()
    return run_dir
