"""Train a PPO or SAC policy, alone or as a residual on the env's analytic baseline.

    python -m train --env hopper_envs/VerticalHop-v0 --algo ppo --residual --seed 0
    python -m train --env hopper_envs/ForwardHop-v0 --algo ppo --imitate --critic-warmup 100000

``--imitate`` clones the baseline into a plain PPO policy before PPO starts
(``train/imitate.py``); with ``--residual`` it fits the residual to the labels of a
corrector of the final error instead (``train/corrector.py``, TailReorient3D).

Hyperparameters come from ``train/hyperparams/<algo>.yml`` keyed by env id (rl-zoo
format; ``--residual`` takes the scale and overrides of its ``residual:`` table, see
``train/zoo.py``). Each run folder (layout in ``train/runs.py``) records ``config.yml``,
``args.yml``, ``command.txt`` and ``run.json``, writes atomic checkpoints with the
VecNormalize statistics (and SAC's replay buffer), the EvalCallback's best model and
learning curve, TensorBoard logs with every ``reward_*`` term, and the final model.
``--resume RUN`` continues from the newest complete checkpoint of RUN.
"""

from __future__ import annotations

import argparse
import functools
import inspect
import json
import shlex
import sys
import time
from collections import defaultdict
from dataclasses import asdict, dataclass
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
import yaml
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.callbacks import (BaseCallback, CallbackList,
                                                EvalCallback)
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from hopper_envs._legacy import legacy_module_names
from hopper_envs.protocol import check_seeds, first_seed
from hopper_envs.rollout import command_grid, run_seeded, summarize
from hopper_envs.tasks import task
from hopper_envs.train.imitate import ImitationSettings, actor_parameters, clone
from hopper_envs.train.vec_env import VEC_KINDS, ActionCost, default_vec, has_native, make_venv
from hopper_envs.train import policies, runs, zoo

#: keys of config.yml that are ours or rl-zoo's, not the algorithm's constructor's
#: (``residual_scale``: the scale of a residual run, recorded with its block)
#: (``residual_zero_init``, ``residual_warmup_steps``, ``critic_warmup_steps``: see
#: ``zero_residual_output`` and ``CriticWarmup``; ``imitate``: ``train.imitate``;
#: ``action_repeat``: ``hopper_envs.wrappers.ActionRepeat``; ``drop_observations``:
#: ``policy_arguments``)
_NON_ALGO_KEYS = ("policy", "n_envs", "n_timesteps", "normalize", "residual_scale",
                  "env_kwargs", "policy_kwargs", "residual_zero_init",
                  "residual_warmup_steps", "critic_warmup_steps", "imitate",
                  "action_repeat", "action_cost", "drop_observations")
#: constructor arguments that rl-zoo lets a yml give as a schedule, ``lin_<value>``
SCHEDULE_KEYS = ("learning_rate", "clip_range", "clip_range_vf")
#: seed of the evaluations during training: the first validation seed (model selection's
#: split, hopper_envs/protocol.py); eval's test seeds start at 10000
EVAL_SEED = first_seed("validation")


@dataclass
class Args:
    env: str
    algo: str
    residual: bool = False
    seed: int = 0
    timesteps: int | None = None
    n_envs: int | None = None
    n_steps: int | None = None
    batch_size: int | None = None
    resume: str | None = None
    log_dir: str = "runs"
    run_name: str | None = None
    checkpoint_freq: int = 50_000
    eval_freq: int = 25_000
    eval_episodes: int = 4
    keep_checkpoints: int = 2
    progress_bar: bool = True
    verbose: int = 0
    threads: int = 1
    vec: str | None = None
    residual_zero_init: bool = False
    residual_warmup: int | None = None
    imitate: bool = False
    critic_warmup: int | None = None
    action_repeat: int | None = None
    hyperparams: list[str] | None = None
    engine: str = "sb3"
    num_env_runners: int | None = None
    num_envs_per_runner: int | None = None
    address: str | None = None


def parse_args(argv=None) -> Args:
    p = argparse.ArgumentParser(prog="python -m train", description=__doc__.split("\n")[0])
    p.add_argument("--env", required=True, help="env id, e.g. hopper_envs/VerticalHop-v0")
    p.add_argument("--algo", required=True, choices=["ppo", "sac"])
    p.add_argument("--residual", action="store_true",
                   help="learn a residual on the env's analytic baseline")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--timesteps", type=int, default=None,
                   help="total environment steps (default: n_timesteps of the yml; with "
                        "--resume, the run's new total)")
    p.add_argument("--n-envs", type=int, default=None)
    p.add_argument("--n-steps", type=int, default=None,
                   help="PPO rollout steps per env (default: the yml block's)")
    p.add_argument("--batch-size", type=int, default=None,
                   help="minibatch size (default: the yml block's)")
    p.add_argument("--resume", default=None, help="run folder to continue")
    p.add_argument("--log-dir", default="runs")
    p.add_argument("--run-name", default=None)
    p.add_argument("--checkpoint-freq", type=int, default=50_000, help="env steps")
    p.add_argument("--eval-freq", type=int, default=25_000, help="env steps")
    p.add_argument("--eval-episodes", type=int, default=4)
    p.add_argument("--keep-checkpoints", type=int, default=2)
    p.add_argument("--no-progress-bar", dest="progress_bar", action="store_false")
    p.add_argument("--verbose", type=int, default=0)
    p.add_argument("--threads", type=int, default=1, help="torch CPU threads")
    p.add_argument("--vec", choices=list(VEC_KINDS), default=None,
                   help="vector env: native (gym.make_vec on mujoco.batch), dummy or "
                        "subproc (SB3's, of single envs); all give the same episodes and "
                        "so the same run. Default: native from 16 envs, where it is "
                        "faster, else dummy")
    p.add_argument("--residual-zero-init", action="store_true",
                   help="start the residual at exactly 0 (the policy's mean action layer "
                        "zeroed): the untrained policy is the baseline")
    p.add_argument("--residual-warmup", type=int, default=None, metavar="STEPS",
                   help="hold the residual at 0 for the first STEPS env steps while only the "
                        "critic learns (the baseline's value), then train both")
    p.add_argument("--imitate", action="store_true",
                   help="clone the baseline (DAgger, train/imitate.py) into the policy "
                        "before PPO: a plain network that starts as the controller; "
                        "with --residual, fit the residual to a corrector of the final "
                        "error (train/corrector.py); settings with --hyperparams "
                        "'imitate={steps: 100000, rounds: 4}'")
    p.add_argument("--action-repeat", type=int, default=None, metavar="K",
                   help="apply each action for K env steps (the agent acts at the env's "
                        "rate / K; --timesteps and the block's counts are the agent's "
                        "steps); evaluation holds each action for K steps")
    p.add_argument("--critic-warmup", type=int, default=None, metavar="STEPS",
                   help="with --imitate: freeze the actor for the first STEPS env steps "
                        "while the critic learns the clone's value, then train both")
    p.add_argument("--hyperparams", nargs="+", default=None, metavar="KEY=VALUE",
                   help="override keys of the yml block (values in YAML, e.g. "
                        "learning_rate=0.0001 n_epochs=5), as rl-zoo's --hyperparams does")
    ray = p.add_argument_group("--engine rllib (train/rllib.py; needs the rllib extra)")
    p.add_argument("--engine", choices=["sb3", "rllib"], default="sb3",
                   help="sb3 (stable-baselines3, this machine) or rllib (Ray RLlib, a Ray "
                        "cluster: PPO only)")
    ray.add_argument("--num-env-runners", type=int, default=None,
                     help="RLlib env runners, one CPU each (default: the block's)")
    ray.add_argument("--num-envs-per-runner", type=int, default=None,
                     help="sub-envs of each runner's native vector env (default: the "
                          "block's)")
    ray.add_argument("--address", default=None,
                     help="Ray cluster to join: auto (the one `ray start` began here) or "
                          "HOST:PORT; default: start a local one")
    ns = p.parse_args(argv)
    args = Args(**vars(ns))
    for name in ("timesteps", "n_envs", "n_steps", "batch_size", "checkpoint_freq",
                 "eval_freq", "eval_episodes", "keep_checkpoints"):
        value = getattr(args, name)
        if value is not None and value < 1:
            p.error(f"--{name.replace('_', '-')} must be >= 1, got {value}")
    if args.n_steps is not None and args.algo != "ppo":
        p.error("--n-steps is PPO's (SAC has no rollouts)")
    if (args.residual_zero_init or args.residual_warmup is not None) and not args.residual:
        p.error("--residual-zero-init and --residual-warmup need --residual")
    if args.residual_warmup is not None and (args.residual_warmup < 0 or args.algo != "ppo"):
        p.error(f"--residual-warmup is PPO's and must be >= 0, got {args.residual_warmup}")
    if args.imitate and args.algo != "ppo":
        p.error(f"--imitate fits a PPO policy: not with --algo {args.algo}")
    if args.imitate and args.residual:
        from hopper_envs.train.corrector import terminal_error_key

        try:
            terminal_error_key(args.env)
        except ValueError as error:
            p.error(f"--residual --imitate: {error}")
    if args.critic_warmup is not None and not args.imitate:
        p.error("--critic-warmup needs --imitate (a residual run's is --residual-warmup)")
    if args.action_repeat is not None and args.action_repeat < 1:
        p.error(f"--action-repeat must be >= 1, got {args.action_repeat}")
    if (args.action_repeat or 1) > 1 and (args.imitate or args.engine != "sb3"):
        p.error("--action-repeat is not for "
                + ("--imitate" if args.imitate else f"--engine {args.engine}"))
    if args.critic_warmup is not None and args.critic_warmup < 0:
        p.error(f"--critic-warmup must be >= 0, got {args.critic_warmup}")
    try:  # a run's seed (its sub-envs': seed + i, checked with n_envs) is a training seed
        check_seeds("train", args.seed, 1, "--seed")
    except ValueError as error:
        p.error(str(error))
    if args.engine == "sb3":
        for flag in ("num_env_runners", "num_envs_per_runner", "address"):
            if getattr(args, flag) is not None:
                p.error(f"--{flag.replace('_', '-')} is for --engine rllib")
    elif args.imitate:
        p.error("--imitate is for --engine sb3 (train/imitate.py fits an SB3 policy)")
    return args


def load_hyperparams(algo: str, env_id: str, residual: bool = False) -> dict:
    """The yml block for ``env_id`` (YAML anchors resolved); for ``residual``, with the
    overrides of its ``residual:`` entry and its scale as ``residual_scale``."""
    table = zoo.read_table(algo)
    if env_id not in zoo.env_ids(table):
        raise SystemExit(f"--env {env_id!r}: no entry in {algo}.yml; "
                         f"known: {sorted(zoo.env_ids(table))}")
    if not residual:
        return dict(table[env_id])
    try:
        block, scale = zoo.residual_block(table, env_id)
    except ValueError as error:
        raise SystemExit(f"--residual: {error} of {algo}.yml") from None
    return {**block, "residual_scale": scale}


def parse_overrides(items: list[str], block: dict, algo_cls=None) -> dict:
    """``KEY=VALUE`` strings as a mapping (each value read as YAML); ``ValueError`` naming
    an item without ``=`` or a key that is neither the block's, nor ``action_cost``
    (``train.vec_env.ActionCost``) or ``drop_observations`` (``policy_arguments``), nor
    (with ``algo_cls``) a constructor argument of the algorithm (``target_kl`` of PPO,
    say)."""
    known = set(block) | {"action_cost", "drop_observations"}  # (training's own keys)
    if algo_cls is not None:
        known |= set(inspect.signature(algo_cls).parameters) - {"self", "env", "policy"}
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise ValueError(f"{item!r}: not KEY=VALUE")
        if key not in known:
            raise ValueError(f"{key!r}: not a key of the block"
                             + (f" nor an argument of {algo_cls.__name__}"
                                if algo_cls is not None else "")
                             + f"; keys: {sorted(known)}")
        parsed = yaml.safe_load(value)
        if isinstance(parsed, str):  # YAML 1.1 reads 1e-4 (no dot) as a string
            try:
                parsed = float(parsed)
            except ValueError:
                pass
        out[key] = parsed
    return out


def new_run_folder(args, argv, config: dict, tag: str, saved_args: dict,
                   engine: str | None = None) -> Path:
    """Create the folder of a new run, ``--run-name`` or
    ``{Env}__{tag}[_residual]__{seed}__{time}`` in ``--log-dir``, with its ``config.yml``
    (``config``), ``args.yml`` (``saved_args``), ``command.txt`` and ``run.json`` (with
    ``engine`` when given); exits if it exists."""
    name = args.run_name or "{}__{}{}__{}__{}".format(
        args.env.split("/")[-1], tag, "_residual" if args.residual else "", args.seed,
        time.strftime("%Y%m%d-%H%M%S"))
    run_dir = Path(args.log_dir) / name
    run_dir.mkdir(parents=True, exist_ok=False)
    (run_dir / "config.yml").write_text(yaml.safe_dump(config, sort_keys=False))
    (run_dir / "args.yml").write_text(yaml.safe_dump(saved_args, sort_keys=False))
    (run_dir / "command.txt").write_text(command_line(argv))
    (run_dir / "run.json").write_text(json.dumps({
        "env_id": args.env, "algo": args.algo, **({"engine": engine} if engine else {}),
        "residual": args.residual,
        "residual_scale": config["residual_scale"] if args.residual else 0.0,
        "env_kwargs": config.get("env_kwargs") or {}, "seed": args.seed,
        **({"action_repeat": config["action_repeat"]} if config.get("action_repeat", 1) > 1
           else {}),
        "n_timesteps": config["n_timesteps"],
    }, indent=2) + "\n")
    return run_dir


def command_line(argv) -> str:
    """The command of this training run (``argv``, or the process's own), one line."""
    return "python -m train " + shlex.join(sys.argv[1:] if argv is None else argv) + "\n"


def record_resume(run_dir: Path, argv) -> None:
    """Add a resumed segment's command line to the run's ``command.txt`` (any engine's)."""
    with open(run_dir / "command.txt", "a") as commands:
        commands.write(command_line(argv))


#: the flags that set a key of a run's ``config.yml``: flag -> (``Args`` field, key). The
#: layout flags go in before ``--hyperparams`` (which may override them), the others after.
_LAYOUT_FLAGS = {"--n-envs": ("n_envs", "n_envs"), "--n-steps": ("n_steps", "n_steps"),
                 "--batch-size": ("batch_size", "batch_size")}
_TRAINING_FLAGS = {"--residual-zero-init": ("residual_zero_init", "residual_zero_init"),
                   "--residual-warmup": ("residual_warmup", "residual_warmup_steps"),
                   "--critic-warmup": ("critic_warmup", "critic_warmup_steps"),
                   "--action-repeat": ("action_repeat", "action_repeat")}
#: a key's value in a config.yml that does not hold it
_CONFIG_DEFAULTS = {"action_repeat": 1}


def _flag_settings(args, flags: dict) -> dict[str, tuple[str, object]]:
    """``{flag: (config key, value)}`` of the ``flags`` given on the command line (an
    option left at None, or a switch left off, is not given)."""
    given = {}
    for flag, (field, key) in flags.items():
        value = getattr(args, field)
        if value is not None and value is not False:
            given[flag] = (key, value)
    return given


def _resume_changes(args, config: dict, algo_cls) -> list[str]:
    """The flags of a ``--resume`` that ask for another recipe than the run's
    ``config.yml``: a flag that repeats the run's own value is no change."""
    given = {**_flag_settings(args, _LAYOUT_FLAGS), **_flag_settings(args, _TRAINING_FLAGS)}
    changed = [flag for flag, (key, value) in given.items()
               if value != config.get(key, _CONFIG_DEFAULTS.get(key))]
    if args.imitate and config.get("imitate") is None:
        changed.append("--imitate")
    try:
        overrides = parse_overrides(args.hyperparams or [], config, algo_cls)
    except ValueError as error:
        raise SystemExit(f"python -m train: error: --hyperparams: {error}") from None
    changed += [f"--hyperparams {key}" for key, value in overrides.items()
                if config.get(key) != value]
    return changed


def _set_total_steps(run_dir: Path, config: dict) -> None:
    """Record a resumed run's new total (``--timesteps``) in its ``config.yml`` and
    ``run.json``, so that the run's files say what it was trained for."""
    (run_dir / "config.yml").write_text(yaml.safe_dump(config, sort_keys=False))
    path = run_dir / "run.json"
    meta = json.loads(path.read_text())
    meta["n_timesteps"] = config["n_timesteps"]
    path.write_text(json.dumps(meta, indent=2) + "\n")


def record_wall_time(run_dir: Path, start: int, end: int, seconds: float, vec: str) -> None:
    """Append one training segment (``--resume`` adds another) to ``run.json``'s
    ``training_time``: its env steps, wall-clock seconds of ``learn`` (evaluations and
    checkpoints included) and vector env, so that a run's cost is on record with it."""
    path = run_dir / "run.json"
    meta = json.loads(path.read_text())
    meta.setdefault("training_time", []).append(
        {"steps": [int(start), int(end)], "wall_s": round(float(seconds), 1), "vec": vec})
    path.write_text(json.dumps(meta, indent=2) + "\n")


def algo_arguments(config: dict) -> dict:
    """The algorithm's constructor arguments in ``config`` (a run's ``config.yml``), with
    rl-zoo's schedules: ``lin_<value>`` for a key of ``SCHEDULE_KEYS`` decays linearly from
    ``value`` at the start to 0 at the end of the run's steps, as zoo reads it
    (SB3's ``LinearSchedule``). ``ValueError`` names a key whose string is not one."""
    from stable_baselines3.common.utils import LinearSchedule

    kwargs = {k: v for k, v in config.items() if k not in _NON_ALGO_KEYS}
    for key in SCHEDULE_KEYS:
        value = kwargs.get(key)
        if isinstance(value, str):
            kind, _, start = value.partition("_")
            try:
                if kind != "lin":
                    raise ValueError
                kwargs[key] = LinearSchedule(float(start), 0.0, 1.0)
            except ValueError:
                raise ValueError(f"{key}={value!r}: a number, or lin_<value> for a linear "
                                 "decay to 0") from None
    return kwargs


def _expression(text) -> dict:
    """Evaluate an rl-zoo ``dict(...)`` expression (no builtins)."""
    if isinstance(text, dict):
        return text
    return eval(text, {"__builtins__": {}}, {"dict": dict})  # noqa: S307 (trusted yml)


def policy_arguments(config: dict, env_id: str) -> dict:
    """The policy's keyword arguments of a recipe: its ``policy_kwargs``, and for
    ``drop_observations`` (a list of the env's observation fields) a features extractor
    that leaves those fields out of the policy's input (``train.features``).
    ``ValueError`` names a field the env's observation does not have."""
    kwargs = _expression(config.get("policy_kwargs", "dict()"))
    fields = config.get("drop_observations")
    if not fields:
        return kwargs
    from hopper_envs.train.features import ObservationSubset

    fields = [fields] if isinstance(fields, str) else list(fields)
    if "features_extractor_class" in kwargs:
        raise ValueError(f"drop_observations={fields}: policy_kwargs names its own "
                         "features_extractor_class")
    try:
        drop = task(env_id).observation_layout.indices(*fields)
    except ValueError as error:
        raise ValueError(f"drop_observations={fields}: {error} ({env_id})") from None
    return {**kwargs, "features_extractor_class": ObservationSubset,
            "features_extractor_kwargs": {"drop": list(drop)}}


def _resume_error(run_dir: Path, what: str) -> SystemExit:
    """The one-line exit of a ``--resume RUN`` that cannot be resumed."""
    return SystemExit(f"python -m train: error: --resume {run_dir}: {what}")


def _check_run_folder(run_dir: Path) -> None:
    """Exit with one line naming ``--resume`` unless ``run_dir`` is a run folder."""
    if not run_dir.is_dir():
        raise _resume_error(run_dir, "no such run folder")
    missing = [n for n in ("args.yml", "config.yml", "run.json") if not (run_dir / n).is_file()]
    if missing:
        raise _resume_error(run_dir, f"not a run folder of python -m train "
                                     f"(no {', '.join(missing)})")


def _load_newest_checkpoint(run_dir: Path, algo_cls, venv, normalize: dict | None,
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
        raise _resume_error(run_dir, "no complete checkpoint to resume from")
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
    raise _resume_error(run_dir, f"none of its {len(checkpoints)} complete checkpoints "
                                 "loads")


def main(argv=None) -> Path:
    args = parse_args(argv)
    torch.set_num_threads(args.threads)
    if args.engine == "rllib":
        from hopper_envs.train import rllib

        return rllib.main(args, argv)
    algo_cls = {"ppo": PPO, "sac": SAC}[args.algo]
    try:  # checked before a run folder is written
        native = has_native(args.env)
    except ValueError as error:
        raise SystemExit(f"python -m train: error: --env: {error}") from None
    if args.vec == "native" and not native:
        raise SystemExit(f"python -m train: error: --vec native: {args.env} has no native "
                         "vector env; use --vec dummy or subproc")
    if args.resume:
        run_dir = Path(args.resume)
        _check_run_folder(run_dir)
        saved = yaml.safe_load((run_dir / "args.yml").read_text())
        if saved.get("engine", "sb3") != "sb3":
            raise _resume_error(run_dir, f"a run of --engine {saved['engine']}; resume it "
                                         f"with --engine {saved['engine']}")
        if (saved["env"], saved["algo"], saved["residual"]) != (args.env, args.algo,
                                                                args.residual):
            raise SystemExit(f"--resume {run_dir}: run was {saved['env']} {saved['algo']} "
                             f"residual={saved['residual']}, not what the arguments ask")
        config = yaml.safe_load((run_dir / "config.yml").read_text())
        changed = _resume_changes(args, config, algo_cls)
        if changed:
            raise _resume_error(run_dir, f"{', '.join(changed)} would change the run's "
                                         "recipe (its config.yml); start a new run for it")
        if args.timesteps is not None:  # a new total: the run goes on to it
            config["n_timesteps"] = int(args.timesteps)
    else:
        config = load_hyperparams(args.algo, args.env, args.residual)
        if args.imitate:
            config["imitate"] = {}
        if args.timesteps is not None:
            config["n_timesteps"] = args.timesteps
        config.update(_flag_settings(args, _LAYOUT_FLAGS).values())
        try:
            config.update(parse_overrides(args.hyperparams or [], config, algo_cls))
        except ValueError as error:
            raise SystemExit(f"python -m train: error: --hyperparams: {error}") from None
        config.update(_flag_settings(args, _TRAINING_FLAGS).values())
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
        run_dir = new_run_folder(args, argv, config, args.algo, asdict(args))

    env_kwargs = config.get("env_kwargs") or {}
    scale = config["residual_scale"] if args.residual else 0.0

    repeat = int(config.get("action_repeat", 1))
    env_fn = functools.partial(policies.make_env, args.env, env_kwargs, args.residual, scale,
                               repeat)

    normalize = _expression(config.get("normalize", "dict()")) if config.get("normalize") \
        else None
    vec = args.vec or default_vec(args.env, config["n_envs"])
    try:
        venv = make_venv(vec, args.env, config["n_envs"], args.seed, env_fn, env_kwargs,
                         args.residual, scale, repeat)
    except ValueError as error:
        raise SystemExit(f"python -m train: error: --vec {vec}: {error}") from None
    # the evaluations play their own episodes (training_episodes); SB3's EvalCallback
    # only wants an env of the same spaces
    eval_venv = DummyVecEnv([env_fn])
    if config.get("action_cost"):  # (wrapped alike: VecNormalize's synchronisation)
        try:
            venv = ActionCost(venv, config["action_cost"])
        except ValueError as error:
            raise SystemExit(f"python -m train: error: --hyperparams: {error}") from None
        eval_venv = ActionCost(eval_venv, config["action_cost"])

    if args.resume:
        model, venv = _load_newest_checkpoint(run_dir, algo_cls, venv, normalize,
                                              replay_buffer=args.algo == "sac")
        done = model.num_timesteps
        if args.timesteps is not None:
            if args.timesteps <= done:
                raise _resume_error(run_dir, f"--timesteps {args.timesteps}: its newest "
                                             f"checkpoint has {done} steps already")
            _set_total_steps(run_dir, config)
        record_resume(run_dir, argv)
    else:
        if normalize is not None:
            venv = VecNormalize(venv, **normalize)
        model = algo_cls(config["policy"], venv, seed=args.seed, device="cpu",
                         verbose=args.verbose, tensorboard_log=str(run_dir / "tb"),
                         policy_kwargs=policy_kwargs,
                         **algo_kwargs)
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
        CheckpointCallback(run_dir, args.checkpoint_freq, args.keep_checkpoints,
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
    record_wall_time(run_dir, done, model.num_timesteps, time.perf_counter() - started, vec)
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


# -- callbacks ------------------------------------------------------------------------------


class TaskMetricEvalCallback(EvalCallback):
    """EvalCallback on the same episodes every time, also logging the env's task metrics.

    Every evaluation scores the current model (deterministic, with the training
    VecNormalize's current observation statistics) on the episodes of
    ``training_episodes``: seeds ``EVAL_SEED + i`` with commands spread over the range,
    the episodes ``python -m eval --split validation --episodes N`` plays, in batch where
    it batches them (``hopper_envs.rollout.run_seeded``). The task metrics of the task's
    ``TaskSpec`` (e.g. ``apex_error_m``) are logged as ``eval/<metric>`` and written to
    ``learning_curve.json`` together with the analytic baseline's score on the same
    episodes; the returns and lengths go to ``evaluations.npz`` and the best mean return's
    model to ``best/``, as SB3's EvalCallback writes them.
    """

    def __init__(self, env_id: str, env_kwargs: dict, curve_path: Path, run_dir: Path,
                 meta: dict, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.env_id, self.env_kwargs = env_id, env_kwargs
        self.run_dir, self.meta = run_dir, meta
        self.curve = LearningCurve(curve_path, env_id)

    def current_policy(self) -> policies.LearnedPolicy:
        """The model as it is now, with the observation statistics it trains on."""
        normalizer = self.model.get_vec_normalize_env()
        mean = var = None
        clip_obs, epsilon = 10.0, 1e-8
        if normalizer is not None:
            if normalizer.norm_obs:
                mean, var = normalizer.obs_rms.mean.copy(), normalizer.obs_rms.var.copy()
            clip_obs, epsilon = float(normalizer.clip_obs), float(normalizer.epsilon)
        loaded = policies.LoadedPolicy(self.model, mean, var, clip_obs, epsilon, self.meta,
                                       self.run_dir, self.run_dir)
        return policies.LearnedPolicy(self.env_id, self.run_dir, loaded=loaded)

    def _on_step(self) -> bool:
        if not (self.eval_freq > 0 and self.n_calls % self.eval_freq == 0):
            return True
        if self.curve.baseline is None:
            self.curve.baseline = baseline_reference(self.env_id, self.env_kwargs,
                                                     self.n_eval_episodes)
        episodes = training_episodes(self.current_policy(), self.env_id,
                                     self.n_eval_episodes)
        returns = [e.episode_return for e in episodes]
        lengths = [len(e.steps) for e in episodes]
        self.evaluations_timesteps.append(self.num_timesteps)
        self.evaluations_results.append(returns)
        self.evaluations_length.append(lengths)
        if self.log_path is not None:
            np.savez(self.log_path, timesteps=self.evaluations_timesteps,
                     results=self.evaluations_results, ep_lengths=self.evaluations_length)
        mean_reward = float(np.mean(returns))
        self.last_mean_reward = mean_reward
        metrics = {k: float(np.mean([e.metrics[k] for e in episodes]))
                   for k in episodes[0].metrics}
        if self.verbose >= 1:
            print(f"Eval num_timesteps={self.num_timesteps}, "
                  f"episode_reward={mean_reward:.2f} +/- {np.std(returns):.2f}")
        self.logger.record("eval/mean_reward", mean_reward)
        self.logger.record("eval/mean_ep_length", float(np.mean(lengths)))
        for key, value in metrics.items():
            self.logger.record(f"eval/{key}", value)
        self.logger.record("time/total_timesteps", self.num_timesteps, exclude="tensorboard")
        self.logger.dump(self.num_timesteps)
        self.curve.add(self.num_timesteps, mean_reward, metrics)
        if mean_reward > self.best_mean_reward:
            if self.best_model_save_path is not None:
                self.model.save(str(Path(self.best_model_save_path) / "best_model"))
            self.best_mean_reward = mean_reward
            if self.callback_on_new_best is not None:
                return self.callback_on_new_best.on_step()
        return True


class LearningCurve:
    """``learning_curve.json`` of a run: the evaluations' return and task metrics by env
    step, and the analytic baseline's on the same episodes (``baseline``); every ``add``
    rewrites the file atomically. A resumed run continues the file it finds."""

    def __init__(self, path: Path, env_id: str):
        self.path = Path(path)
        self.data = (json.loads(self.path.read_text()) if self.path.is_file()
                     else {"env_id": env_id, "timesteps": [], "return": [], "metrics": [],
                           "baseline": None})

    @property
    def baseline(self) -> dict | None:
        return self.data["baseline"]

    @baseline.setter
    def baseline(self, value: dict) -> None:
        self.data["baseline"] = value

    def add(self, timesteps: int, episode_return: float, metrics: dict) -> None:
        self.data["timesteps"].append(int(timesteps))
        self.data["return"].append(float(episode_return))
        self.data["metrics"].append({k: float(v) for k, v in metrics.items()})
        tmp = self.path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(self.data, indent=1))
        tmp.replace(self.path)


def training_episodes(policy, env_id: str, episodes: int, env: gym.Env | None = None):
    """The episodes the evaluations during training score: seeds ``EVAL_SEED + i`` (the
    validation split's first) with commands spread evenly over the range
    (``command_grid``), as ``python -m eval --split validation`` plays them; in batch where
    eval batches them. ``env`` plays them one by one (else ``policy.make_env()``)."""
    own = env is None
    env = policy.make_env() if own else env
    grid = command_grid(env, episodes)
    runs_ = run_seeded(policy, env_id, [EVAL_SEED + i for i in range(episodes)], grid, env)
    if own:
        env.close()
    return runs_


def score_episodes(env: gym.Env, policy, env_id: str, episodes: int) -> dict:
    """Mean return and task metrics of ``policy`` on ``training_episodes``."""
    runs_ = training_episodes(policy, env_id, episodes, env)
    env.close()
    summary = summarize(runs_, env_id)
    return {"return": summary["return_mean"],
            **{k: summary[k] for k in runs_[0].metrics if k in summary}}


def baseline_reference(env_id: str, env_kwargs: dict, episodes: int) -> dict:
    """The analytic baseline on the episodes the training evaluations score."""
    return score_episodes(gym.make(env_id, **env_kwargs), policies.BaselinePolicy(env_id),
                          env_id, episodes)


def zero_residual_output(model) -> None:
    """Zero the layer of the policy's mean action (PPO's ``action_net``, SAC's actor
    ``mu``): the deterministic residual is then exactly 0, the untrained policy acts as
    the baseline does, and exploration noise is what the first updates see."""
    import torch

    layer = model.policy.action_net if hasattr(model.policy, "action_net") \
        else model.policy.actor.mu
    with torch.no_grad():
        layer.weight.zero_()
        layer.bias.zero_()


class ZeroResidualInit(BaseCallback):
    """``zero_residual_output`` when a fresh run starts to learn: ``--residual-zero-init``
    as a callback, which is how rl-baselines3-zoo runs a recipe with ``residual_zero_init``
    (``train/zoo.py``). Nothing draws from the model's random generators between its
    construction and this, so the run is the one that zeroing after construction gives."""

    def _on_training_start(self) -> None:
        if self.model.num_timesteps == 0:
            zero_residual_output(self.model)

    def _on_step(self) -> bool:
        return True


class CriticWarmup(BaseCallback):
    """Critic warm-up of a PPO run: for the first ``steps`` env steps the actor's
    parameters are frozen, so the updates fit the value function (and VecNormalize its
    statistics) to the returns of the policy as it starts; then the actor learns too. In a
    residual run (``scale`` given) the residual scale is also held at 0, so every env acts
    as its baseline whatever the policy samples, and goes back to ``scale`` afterwards; an
    ``--imitate`` run (``scale`` None) warms the critic up on its clone. A resumed run past
    ``steps`` is unaffected."""

    def __init__(self, steps: int, scale: float | None):
        super().__init__()
        self.steps, self.holding = int(steps), False
        self.scale = None if scale is None else float(scale)

    def _actor_parameters(self):
        policy = self.model.policy
        yield from actor_parameters(policy)
        if isinstance(getattr(policy, "log_std", None), torch.nn.Parameter):
            yield policy.log_std

    def _hold(self, hold: bool) -> None:
        if self.scale is not None:
            self.training_env.env_method("set_scale", 0.0 if hold else self.scale)
        for parameter in self._actor_parameters():
            parameter.requires_grad_(not hold)
        self.holding = hold

    def _on_training_start(self) -> None:
        if self.steps and self.model.num_timesteps < self.steps:
            self._hold(True)

    def _on_rollout_start(self) -> None:
        if self.holding and self.model.num_timesteps >= self.steps:
            self._hold(False)

    def _on_step(self) -> bool:
        return True


class RewardTermLogger(BaseCallback):
    """Log the mean of every ``info["reward_<term>"]`` as ``reward/<term>``."""

    def __init__(self):
        super().__init__()
        self._sums: dict[str, float] = defaultdict(float)
        self._count = 0

    def _on_step(self) -> bool:
        for info in self.locals.get("infos", ()):
            for key, value in info.items():
                if key.startswith("reward_"):
                    self._sums[key[len("reward_"):]] += float(value)
            self._count += 1
        return True

    def _on_rollout_end(self) -> None:
        if self._count:
            for term, total in self._sums.items():
                self.logger.record(f"reward/{term}", total / self._count)
        self._sums.clear()
        self._count = 0


class CheckpointCallback(BaseCallback):
    """Atomic checkpoints (model, VecNormalize, replay buffer) every ``freq`` env steps."""

    def __init__(self, run_dir: Path, freq: int, keep: int, replay_buffer: bool):
        super().__init__()
        self.run_dir, self.freq, self.keep = Path(run_dir), int(freq), int(keep)
        self.replay_buffer = replay_buffer
        self._next = None

    def _on_step(self) -> bool:
        if self._next is None:
            self._next = (self.num_timesteps // self.freq + 1) * self.freq
        if self.num_timesteps >= self._next:
            runs.write_checkpoint(self.run_dir / "checkpoints", self.num_timesteps, self.model,
                                  self.model.get_vec_normalize_env(), self.replay_buffer)
            runs.prune_checkpoints(self.run_dir, self.keep)
            self._next += self.freq
        return True


class SaveVecNormalize(BaseCallback):
    """Save the training VecNormalize statistics next to EvalCallback's best model."""

    def __init__(self, folder: Path):
        super().__init__()
        self.folder = Path(folder)

    def _on_step(self) -> bool:
        vec = self.model.get_vec_normalize_env()
        if vec is not None:
            self.folder.mkdir(parents=True, exist_ok=True)
            tmp = self.folder / ".vecnormalize.pkl.tmp"
            vec.save(str(tmp))
            tmp.replace(self.folder / "vecnormalize.pkl")
        return True
