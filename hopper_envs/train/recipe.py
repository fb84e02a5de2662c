"""A run's recipe: the hyperparameter block of ``hyperparams/<algo>.yml`` for an env id,
the command line's overrides of it, and the algorithm's and policy's arguments read from it.

The tables are rl-baselines3-zoo's format (``hopper_envs.train.zoo``); ``zoo_expression``
reads their ``dict(...)`` strings as zoo does. A run folder's ``config.yml`` is the block
this module assembles, so ``python -m train --resume`` and ``python -m eval`` read back
exactly what trained.
"""

from __future__ import annotations

import inspect

import yaml

from hopper_envs.tasks import task
from hopper_envs.train import zoo

#: keys of config.yml that are ours or rl-zoo's, not the algorithm's constructor's
#: (``residual_scale``: the scale of a residual run, recorded with its block)
#: (``residual_zero_init``, ``residual_warmup_steps``, ``critic_warmup_steps``: see
#: ``zero_residual_output`` and ``CriticWarmup``; ``imitate``: ``train.imitate``;
#: ``action_repeat``: ``hopper_envs.wrappers.ActionRepeat``; ``drop_observations``:
#: ``policy_arguments``)
NON_ALGO_KEYS = ("policy", "n_envs", "n_timesteps", "normalize", "residual_scale",
                  "env_kwargs", "policy_kwargs", "residual_zero_init",
                  "residual_warmup_steps", "critic_warmup_steps", "imitate",
                  "action_repeat", "action_cost", "drop_observations")

#: constructor arguments that rl-zoo lets a yml give as a schedule, ``lin_<value>``
SCHEDULE_KEYS = ("learning_rate", "clip_range", "clip_range_vf")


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


#: the flags that set a key of a run's ``config.yml``: flag -> (``Args`` field, key). The
#: layout flags go in before ``--hyperparams`` (which may override them), the others after.
LAYOUT_FLAGS = {"--n-envs": ("n_envs", "n_envs"), "--n-steps": ("n_steps", "n_steps"),
                 "--batch-size": ("batch_size", "batch_size")}

TRAINING_FLAGS = {"--residual-zero-init": ("residual_zero_init", "residual_zero_init"),
                   "--residual-warmup": ("residual_warmup", "residual_warmup_steps"),
                   "--critic-warmup": ("critic_warmup", "critic_warmup_steps"),
                   "--action-repeat": ("action_repeat", "action_repeat")}

#: a key's value in a config.yml that does not hold it
CONFIG_DEFAULTS = {"action_repeat": 1}


def flag_settings(args, flags: dict) -> dict[str, tuple[str, object]]:
    """``{flag: (config key, value)}`` of the ``flags`` given on the command line (an
    option left at None, or a switch left off, is not given)."""
    given = {}
    for flag, (field, key) in flags.items():
        value = getattr(args, field)
        if value is not None and value is not False:
            given[flag] = (key, value)
    return given

def resume_changes(args, config: dict, algo_cls) -> list[str]:
    """The flags of a ``--resume`` that ask for another recipe than the run's
    ``config.yml``: a flag that repeats the run's own value is no change."""
    given = {**flag_settings(args, LAYOUT_FLAGS), **flag_settings(args, TRAINING_FLAGS)}
    changed = [flag for flag, (key, value) in given.items()
               if value != config.get(key, CONFIG_DEFAULTS.get(key))]
    if args.imitate and config.get("imitate") is None:
        changed.append("--imitate")
    try:
        overrides = parse_overrides(args.hyperparams or [], config, algo_cls)
    except ValueError as error:
        raise SystemExit(f"python -m train: error: --hyperparams: {error}") from None
    changed += [f"--hyperparams {key}" for key, value in overrides.items()
                if config.get(key) != value]
    return changed

def algo_arguments(config: dict) -> dict:
    """The algorithm's constructor arguments in ``config`` (a run's ``config.yml``), with
    rl-zoo's schedules: ``lin_<value>`` for a key of ``SCHEDULE_KEYS`` decays linearly from
    ``value`` at the start to 0 at the end of the run's steps, as zoo reads it
    (SB3's ``LinearSchedule``). ``ValueError`` names a key whose string is not one."""
    from stable_baselines3.common.utils import LinearSchedule

    kwargs = {k: v for k, v in config.items() if k not in NON_ALGO_KEYS}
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

def zoo_expression(text) -> dict:
    """Evaluate an rl-zoo ``dict(...)`` expression (no builtins)."""
    if isinstance(text, dict):
        return text
    return eval(text, {"__builtins__": {}}, {"dict": dict})  # noqa: S307 (trusted yml)

def policy_arguments(config: dict, env_id: str) -> dict:
    """The policy's keyword arguments of a recipe: its ``policy_kwargs``, and for
    ``drop_observations`` (a list of the env's observation fields) a features extractor
    that leaves those fields out of the policy's input (``train.features``).
    ``ValueError`` names a field the env's observation does not have."""
    kwargs = zoo_expression(config.get("policy_kwargs", "dict()"))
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
