"""Train a PPO or SAC policy, alone or as a residual on the env's analytic baseline.

    hopper-envs train --env hopper_envs/VerticalHop-v0 --algo ppo --residual --seed 0
    hopper-envs train --env hopper_envs/ForwardHop-v0 --algo ppo --imitate --critic-warmup 100000

(``python -m hopper_envs.train``, or ``python -m train`` from a checkout, take the same
flags.) ``--imitate`` clones the baseline into a plain PPO policy before PPO starts
(``hopper_envs.train.imitate``); with ``--residual`` it fits the residual to the labels of
a corrector of the final error instead (``hopper_envs.train.corrector``, TailReorient3D).

Hyperparameters come from ``hyperparams/<algo>.yml`` keyed by env id (rl-zoo format;
``--residual`` takes the scale and overrides of its ``residual:`` table, see
``hopper_envs.train.zoo`` and ``hopper_envs.train.recipe``). Each run folder (layout in
``hopper_envs.train.runs``) records ``config.yml``, ``args.yml``, ``command.txt`` and
``run.json``, writes atomic checkpoints with the VecNormalize statistics (and SAC's replay
buffer), the best model and learning curve of the evaluations on validation seeds,
TensorBoard logs with every ``reward_*`` term, and the final model. ``--resume RUN``
continues from the newest complete checkpoint of RUN.

``Args`` is the one source of the flags: each field's default and documentation generate
the parser (``build_parser``). The engines (``--engine sb3|rllib``) run a parsed ``Args``:
``ENGINES`` names them by reference, so neither imports the other.
"""

from __future__ import annotations

import argparse
import dataclasses
from dataclasses import dataclass

from hopper_envs.protocol import check_seeds
from hopper_envs.tasks import load_reference
from hopper_envs.train.envs import VEC_KINDS

#: ``--engine`` -> ``"module:function"`` of its ``main(args, argv) -> run folder``
ENGINES = {"sb3": "hopper_envs.train.sb3:main", "rllib": "hopper_envs.train.rllib:main"}
#: the parser's group of a field (its title), where it has one
RLLIB_GROUP = "--engine rllib (hopper_envs.train.rllib; needs the rllib extra)"


def flag(default=None, help: str | None = None, **argparse_kwargs):
    """A field of ``Args``: its default and its flag's ``help`` (and any other argparse
    keyword: ``choices``, ``metavar``, ``required``, ``group``, ``switch``)."""
    return dataclasses.field(default=default, metadata={"help": help, **argparse_kwargs})


@dataclass
class Args:
    """The flags of ``python -m train``, in the order ``--help`` lists them."""

    env: str = flag(required=True, help="env id, e.g. hopper_envs/VerticalHop-v0")
    algo: str = flag(required=True, choices=["ppo", "sac"])
    residual: bool = flag(False, "learn a residual on the env's analytic baseline")
    seed: int = flag(0)
    timesteps: int | None = flag(None, "total environment steps (default: n_timesteps of "
                                       "the yml; with --resume, the run's new total)")
    n_envs: int | None = flag(None)
    n_steps: int | None = flag(None, "PPO rollout steps per env (default: the yml block's)")
    batch_size: int | None = flag(None, "minibatch size (default: the yml block's)")
    resume: str | None = flag(None, "run folder to continue")
    log_dir: str = flag("runs")
    run_name: str | None = flag(None)
    checkpoint_freq: int = flag(50_000, "env steps")
    eval_freq: int = flag(25_000, "env steps")
    eval_episodes: int = flag(4)
    keep_checkpoints: int = flag(2)
    progress_bar: bool = flag(True, switch="--no-progress-bar")
    verbose: int = flag(0)
    threads: int = flag(1, "torch CPU threads")
    vec: str | None = flag(None, "vector env: native (gym.make_vec on mujoco.batch), dummy "
                                 "or subproc (SB3's, of single envs); all give the same "
                                 "episodes and so the same run. Default: native from 16 "
                                 "envs, where it is faster, else dummy",
                           choices=list(VEC_KINDS))
    residual_zero_init: bool = flag(False, "start the residual at exactly 0 (the policy's "
                                           "mean action layer zeroed): the untrained "
                                           "policy is the baseline")
    residual_warmup: int | None = flag(None, "hold the residual at 0 for the first STEPS env "
                                             "steps while only the critic learns (the "
                                             "baseline's value), then train both",
                                       metavar="STEPS")
    imitate: bool = flag(False, "clone the baseline (DAgger, hopper_envs.train.imitate) into "
                                "the policy before PPO: a plain network that starts as the "
                                "controller; with --residual, fit the residual to a "
                                "corrector of the final error (hopper_envs.train.corrector);"
                                " settings with --hyperparams "
                                "'imitate={steps: 100000, rounds: 4}'")
    action_repeat: int | None = flag(None, "apply each action for K env steps (the agent "
                                           "acts at the env's rate / K; --timesteps and the "
                                           "block's counts are the agent's steps); "
                                           "evaluation holds each action for K steps",
                                     metavar="K")
    critic_warmup: int | None = flag(None, "with --imitate: freeze the actor for the first "
                                           "STEPS env steps while the critic learns the "
                                           "clone's value, then train both",
                                     metavar="STEPS")
    hyperparams: list[str] | None = flag(None, "override keys of the yml block (values in "
                                               "YAML, e.g. learning_rate=0.0001 n_epochs=5), "
                                               "as rl-zoo's --hyperparams does",
                                         metavar="KEY=VALUE", nargs="+")
    engine: str = flag("sb3", "sb3 (stable-baselines3, this machine) or rllib (Ray RLlib, a "
                              "Ray cluster: PPO only)", choices=["sb3", "rllib"])
    num_env_runners: int | None = flag(None, "RLlib env runners, one CPU each (default: the "
                                             "block's)", group=RLLIB_GROUP)
    num_envs_per_runner: int | None = flag(None, "sub-envs of each runner's native vector "
                                                 "env (default: the block's)",
                                           group=RLLIB_GROUP)
    address: str | None = flag(None, "Ray cluster to join: auto (the one `ray start` began "
                                     "here) or HOST:PORT; default: start a local one",
                               group=RLLIB_GROUP)


#: the ``Args`` fields that must be >= 1 where given
POSITIVE = ("timesteps", "n_envs", "n_steps", "batch_size", "checkpoint_freq", "eval_freq",
            "eval_episodes", "keep_checkpoints")


def build_parser(prog: str = "python -m train") -> argparse.ArgumentParser:
    """The parser of ``python -m train``, generated from ``Args``'s fields."""
    p = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n")[0])
    groups: dict[str, argparse._ArgumentGroup] = {}
    for field in dataclasses.fields(Args):
        meta = dict(field.metadata)
        group = meta.pop("group", None)
        target = p if group is None else groups.setdefault(group, p.add_argument_group(group))
        switch = meta.pop("switch", None)
        kwargs = {k: v for k, v in meta.items() if v is not None}
        name = "--" + field.name.replace("_", "-")
        if switch is not None:  # a flag that turns a True default off
            target.add_argument(switch, dest=field.name, action="store_false", **kwargs)
        elif field.type in ("bool", bool):
            target.add_argument(name, action="store_true", **kwargs)
        else:
            kind = int if "int" in str(field.type) else str
            target.add_argument(name, type=kind, **({} if kwargs.get("required") else
                                                    {"default": field.default}), **kwargs)
    return p


def parse_args(argv=None) -> Args:
    """``Args`` of a command line, checked: one ``python -m train: error:`` line names a
    flag out of range or two flags that do not go together."""
    p = build_parser()
    args = Args(**vars(p.parse_args(argv)))
    for name in POSITIVE:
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
        for name in ("num_env_runners", "num_envs_per_runner", "address"):
            if getattr(args, name) is not None:
                p.error(f"--{name.replace('_', '-')} is for --engine rllib")
    elif args.imitate:
        p.error("--imitate is for --engine sb3 (hopper_envs.train.imitate fits an SB3 policy)")
    return args


def main(argv=None):
    """``python -m train``: parse ``argv`` and run the engine it names; the run folder."""
    import torch

    args = parse_args(argv)
    torch.set_num_threads(args.threads)
    return load_reference(ENGINES[args.engine])(args, argv)
