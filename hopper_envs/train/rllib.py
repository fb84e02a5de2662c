"""PPO with Ray RLlib: every task on a Ray cluster, one machine or many.

    python -m train --engine rllib --algo ppo --env hopper_envs/VerticalHop-v0 \\
        --num-env-runners 2 --num-envs-per-runner 8 [--residual] [--address auto]

RLlib's env runners build the suite's native vector envs (``gym.make_vec`` through the
env's ``vector_entry_point``; a residual run's has the analytic baseline of each sub-env
inside the runner). Hyperparameters come from ``train/hyperparams/rllib_ppo.yml``, keyed by
env id beside the SB3 tables, with the same ``residual:`` table. The run folder is the
SB3 runs' (``train/runs.py``): ``config.yml``, ``args.yml``, ``command.txt``, ``run.json``
(with ``"engine": "rllib"``) and ``learning_curve.json``, scored on the same evaluation
episodes as an SB3 run's; its checkpoints and ``final/`` are RLlib's own
(``Algorithm.save_to_path``), and ``--resume RUN`` restores the newest complete one.
``python -m eval --policy RUN`` loads the RLModule and its observation filter without
starting Ray (``load_policy``).

Needs the ``rllib`` extra (``ray[rllib]``, which pins its own gymnasium): see the README's
"Training on a Ray cluster".
"""

from __future__ import annotations

import json
import pickle
import socket
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np
import yaml

from hopper_envs.protocol import check_seeds
from hopper_envs.train import runs, zoo
from hopper_envs.train.envs import EnvRecipe
from hopper_envs.train.loading import LoadedPolicy
from hopper_envs.train.policies import LearnedPolicy
from hopper_envs.train.scoring import LearningCurve, baseline_reference, score_episodes

#: the name the env creator is registered under with Ray (``ray.tune.register_env``)
ENV_NAME = "hopper_envs"
#: the hyperparameter table of ``--engine rllib`` (``train/hyperparams/rllib_ppo.yml``)
TABLE = "rllib_ppo"
#: keys of an env block that are ours, not ``PPOConfig.training()``'s
_BLOCK_KEYS = ("n_timesteps", "num_env_runners", "num_envs_per_env_runner", "normalize_obs",
               "model", "training", "env_kwargs", "residual_scale")
#: where an RLlib checkpoint keeps the policy's RLModule and the observation filter
_MODULE = Path("learner_group", "learner", "rl_module", "default_policy")
_FILTER = Path("env_runner", "env_to_module_connector", "MeanStdFilter", "state.pkl")
INSTALL = 'python -m pip install -c constraints.txt -e ".[rllib,dev]"'


def _fail(what: str) -> SystemExit:
    return SystemExit(f"python -m train: error: {what}")


def import_ray():
    """``ray`` with RLlib, or one line naming the missing extra."""
    try:
        import ray
        import ray.rllib  # noqa: F401
    except ImportError as error:
        raise _fail(f"--engine rllib needs the rllib extra ({error.name} is not installed): "
                    f"{INSTALL}, in a virtual environment of its own (ray pins gymnasium)"
                    ) from None
    return ray


# -- the env runners' envs --------------------------------------------------------------------


def env_creator(config) -> object:
    """The env of a run, for RLlib's env runners: the native vector env of ``num_envs``
    sub-envs when RLlib asks for one (its ``vector_entry_point`` path), else one env; the
    residual on the env's baseline for a residual run. ``config`` is the run's
    ``env_config`` (an RLlib ``EnvContext``)."""
    import hopper_envs  # noqa: F401  (registers the envs in this worker)

    recipe = EnvRecipe(config["env_id"], dict(config.get("env_kwargs") or {}),
                       bool(config["residual"]), float(config["residual_scale"]))
    if config.get("num_envs") is not None:
        return recipe.make_vector_env(int(config["num_envs"]), nthread=config.get("nthread"))
    return recipe.make_env()


def _mean_std_filter(env=None, spaces=None, device=None):
    """The env-to-module connector of runs with ``normalize_obs``: RLlib's running
    observation filter (the counterpart of SB3's VecNormalize observations)."""
    from ray.rllib.connectors.env_to_module import MeanStdFilter

    return MeanStdFilter()


def build_config(block: dict, env_id: str, residual: bool, seed: int, runners: int,
                 envs_per_runner: int):
    """The ``PPOConfig`` of a run's hyperparameter block."""
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig

    env_config = {"env_id": env_id, "env_kwargs": block.get("env_kwargs") or {},
                  "residual": residual, "residual_scale": block.get("residual_scale", 0.0),
                  "nthread": 1}  # one CPU per env runner (RLlib's default)
    return (PPOConfig()
            .environment(ENV_NAME, env_config=env_config)
            .env_runners(num_env_runners=runners, num_envs_per_env_runner=envs_per_runner,
                         gym_env_vectorize_mode="vector_entry_point",
                         env_to_module_connector=_mean_std_filter
                         if block.get("normalize_obs", True) else None)
            .training(**block.get("training") or {})
            .rl_module(model_config=DefaultModelConfig(**block.get("model") or {}))
            .debugging(seed=seed))


# -- the command --------------------------------------------------------------------------------


def load_block(env_id: str, residual: bool) -> dict:
    """The env's block of ``rllib_ppo.yml``; for ``residual``, with the residual scale of
    ``ppo.yml`` (one scale per env, whichever engine trains it) as ``residual_scale``."""
    table = zoo.read_table(TABLE)
    if env_id not in zoo.env_ids(table):
        raise _fail(f"--env {env_id!r}: no entry in {TABLE}.yml; "
                    f"known: {sorted(zoo.env_ids(table))}")
    block = dict(table[env_id])
    if residual:
        try:
            block["residual_scale"] = zoo.residual_block(zoo.read_table("ppo"), env_id)[1]
        except ValueError as error:
            raise _fail(f"--residual: {error} of ppo.yml") from None
    return block


def check_args(args) -> None:
    """Exit with one line for a flag that ``--engine rllib`` does not take."""
    if args.algo != "ppo":
        raise _fail(f"--engine rllib --algo {args.algo}: only ppo is wired to RLlib here")
    for flag, value in (("--vec", args.vec), ("--n-envs", args.n_envs),
                        ("--n-steps", args.n_steps), ("--batch-size", args.batch_size)):
        if value is not None:
            raise _fail(f"{flag} is for --engine sb3; with --engine rllib use "
                        "--num-env-runners and --num-envs-per-runner, and the block's "
                        f"training: in train/hyperparams/{TABLE}.yml")
    for flag, least in (("num_env_runners", 0), ("num_envs_per_runner", 1)):
        value = getattr(args, flag)
        if value is not None and value < least:
            raise _fail(f"--{flag.replace('_', '-')} must be >= {least}, got {value}")


def _check_address(address: str | None) -> None:
    """Exit with one line unless ``address`` (``HOST:PORT``) answers: Ray itself retries an
    unreachable address for minutes. ``auto`` and ``None`` are Ray's to resolve."""
    if address in (None, "auto", "local") or address.startswith("ray://"):
        return
    host, _, port = address.rpartition(":")
    if not host or not port.isdigit():
        raise _fail(f"--address {address!r}: not auto nor HOST:PORT")
    try:
        socket.create_connection((host, int(port)), timeout=5).close()
    except OSError as error:
        raise _fail(f"--address {address}: no Ray cluster answers there "
                    f"({error.strerror or error})") from None


def connect(ray, address: str | None) -> None:
    """``ray.init``: the cluster at ``address``, or a local one (``None``); one line when
    there is no cluster to join."""
    _check_address(address)
    try:
        if address is None:
            ray.init(include_dashboard=False, logging_level="warning", log_to_driver=False)
        else:
            ray.init(address=address, logging_level="warning", log_to_driver=False)
    except (ConnectionError, RuntimeError, ValueError) as error:
        raise _fail(f"--address {address}: {str(error).splitlines()[0]}") from None


def main(args, argv) -> Path:
    """``python -m train --engine rllib``: ``args`` are ``hopper_envs.train.cli.Args``."""
    check_args(args)
    ray = import_ray()
    if args.resume:
        run_dir = Path(args.resume)
        saved = _saved_run(run_dir, args)
        block = yaml.safe_load((run_dir / "config.yml").read_text())
        seed, runners, per_runner = saved["seed"], saved["num_env_runners"], \
            saved["num_envs_per_runner"]
        if args.timesteps is not None:  # a new total: the run goes on to it
            newest = runs.newest_checkpoint(run_dir)
            have = runs.checkpoint_step(newest) if newest is not None else 0
            if args.timesteps <= have:
                raise _fail(f"--resume {run_dir}: --timesteps {args.timesteps}: its newest "
                            f"checkpoint has {have} steps already")
            block["n_timesteps"] = int(args.timesteps)
    else:
        block = load_block(args.env, args.residual)
        if args.timesteps is not None:
            block["n_timesteps"] = args.timesteps
        unknown = sorted(set(block) - set(_BLOCK_KEYS))
        if unknown:
            raise _fail(f"--env {args.env}: unknown keys {unknown} in {TABLE}.yml "
                        f"(known: {list(_BLOCK_KEYS)})")
        seed = args.seed
        runners = block.get("num_env_runners", 2) if args.num_env_runners is None \
            else args.num_env_runners
        per_runner = block.get("num_envs_per_env_runner", 8) \
            if args.num_envs_per_runner is None else args.num_envs_per_runner
    try:  # RLlib seeds runner w (1..R) with seed + w, and its sub-env i then with + i
        check_seeds("train", seed, runners + per_runner, "--seed")
    except ValueError as error:
        raise _fail(str(error)) from None
    connect(ray, args.address)  # before the run folder: a failed connection writes nothing
    from ray.tune.registry import register_env

    register_env(ENV_NAME, env_creator)
    config = build_config(block, args.env, args.residual, seed, runners, per_runner)
    if not args.resume:
        run_dir = runs.new_run_folder(args, argv, block, "rllib_ppo",
                                 {**asdict(args), "num_env_runners": runners,
                                  "num_envs_per_runner": per_runner}, engine="rllib")
    if args.resume and args.timesteps is not None:
        runs.set_total_steps(run_dir, block)
    algo = config.build_algo()
    done = 0
    if args.resume:
        checkpoint = runs.newest_checkpoint(run_dir)
        if checkpoint is None:
            raise _fail(f"--resume {run_dir}: no complete checkpoint to resume from")
        algo.restore_from_path(str(checkpoint.resolve()))
        done = runs.checkpoint_step(checkpoint)
        runs.record_resume(run_dir, argv)

    curve = LearningCurve(run_dir / "learning_curve.json", args.env)
    env_kwargs = block.get("env_kwargs") or {}
    if curve.baseline is None:
        curve.baseline = baseline_reference(args.env, env_kwargs, args.eval_episodes)

    def checkpoint_now(step: int) -> Path:
        path = runs.write_checkpoint_with(run_dir / "checkpoints", step,
                                          lambda tmp: algo.save_to_path(str(tmp.resolve())))
        runs.prune_checkpoints(run_dir, args.keep_checkpoints)
        return path

    def evaluate(step: int, checkpoint: Path) -> None:
        policy = LearnedPolicy(args.env, checkpoint)
        scores = score_episodes(policy.make_env(), policy, args.env, args.eval_episodes)
        curve.add(step, scores.pop("return"), scores)

    total = int(block["n_timesteps"])
    next_checkpoint = (done // args.checkpoint_freq + 1) * args.checkpoint_freq
    next_eval = (done // args.eval_freq + 1) * args.eval_freq
    bar = _progress(total, done, args.progress_bar)
    started = time.perf_counter()
    while done < total:
        result = algo.train()
        step = int(result["env_runners"]["num_env_steps_sampled"])
        done += step
        bar.update(step)
        if done >= next_checkpoint or done >= next_eval or done >= total:
            checkpoint = checkpoint_now(done)
            next_checkpoint = (done // args.checkpoint_freq + 1) * args.checkpoint_freq
            if done >= next_eval or done >= total:
                evaluate(done, checkpoint)
                next_eval = (done // args.eval_freq + 1) * args.eval_freq
    bar.close()
    final = run_dir / "final"
    final.mkdir(exist_ok=True)
    algo.save_to_path(str(final.resolve()))
    seconds = time.perf_counter() - started
    algo.stop()
    ray.shutdown()
    print(f"run folder: {run_dir}  ({done} steps, {seconds:.0f} s)")
    return run_dir


def _progress(total: int, done: int, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, initial=done, unit="step", desc="rllib ppo", disable=not enabled)


def _saved_run(run_dir: Path, args) -> dict:
    """The ``args.yml`` of the RLlib run ``run_dir`` that ``args`` resume, or one line."""
    runs.check_run_folder(run_dir)
    saved = yaml.safe_load((run_dir / "args.yml").read_text())
    if json.loads((run_dir / "run.json").read_text()).get("engine", "sb3") != "rllib":
        raise _fail(f"--resume {run_dir}: an SB3 run; resume it without --engine rllib")
    if (saved["env"], saved["residual"]) != (args.env, args.residual):
        raise _fail(f"--resume {run_dir}: run was {saved['env']} residual="
                    f"{saved['residual']}, not what the arguments ask")
    return saved


# -- loading a run's policy (no Ray started) ------------------------------------------------


class RLlibModel:
    """An RLlib checkpoint's RLModule with its observation filter, acting as an SB3 model
    does for ``LoadedPolicy``: ``predict(observations, deterministic=True)`` gives the
    deterministic actions (the action distribution's mode), mapped into the action space
    as RLlib's env runners map them (``normalize_actions``: from [-1, 1] to the bounds,
    then clipped)."""

    def __init__(self, module, obs_filter, action_space):
        self.module, self.obs_filter, self.space = module, obs_filter, action_space
        self.dist_cls = module.get_inference_action_dist_cls()

    def predict(self, observations: np.ndarray, deterministic: bool = True):
        import torch

        z = np.asarray(observations)
        if self.obs_filter is not None:
            z = self.obs_filter(z, update=False)
        with torch.no_grad():
            out = self.module.forward_inference(
                {"obs": torch.as_tensor(z, dtype=torch.float32)})
            dist = self.dist_cls.from_logits(out["action_dist_inputs"])
            action = (dist.to_deterministic() if deterministic else dist).sample().numpy()
        low, high = self.space.low, self.space.high
        action = low + (action + 1.0) * (high - low) / 2.0
        return np.clip(action, low, high).astype(self.space.dtype), None


def is_checkpoint(folder: Path) -> bool:
    return (Path(folder) / "rllib_checkpoint.json").is_file()


def load_policy(path: Path, run_dir: Path, meta: dict, subdir: str = "final"):
    """A ``train.policies.LoadedPolicy`` of an RLlib run: ``path`` is the run folder (its
    ``subdir`` model), ``final/`` or a ``checkpoints/step_N`` folder of it."""

    path = Path(path)
    folder = path / subdir if path.resolve() == run_dir.resolve() else path
    if not is_checkpoint(folder):
        raise FileNotFoundError(f"policy={str(path)!r}: no RLlib checkpoint in {folder}")
    try:
        from ray.rllib.core.rl_module.rl_module import RLModule
    except ImportError as error:
        raise ValueError(f"policy={str(path)!r}: an RLlib run, and {error.name} is not "
                         f"installed: {INSTALL}") from None
    try:
        module = RLModule.from_checkpoint(str((folder / _MODULE).resolve()))
        obs_filter = _load_filter(folder / _FILTER)
    except Exception as exc:  # RLlib raises what pickle, torch or json raise
        raise ValueError(f"policy={str(path)!r}: {folder} does not load "
                         f"({type(exc).__name__}: {exc})") from exc
    model = RLlibModel(module, obs_filter, module.action_space)
    return LoadedPolicy(model, None, None, 0.0, 0.0, meta, run_dir, folder)


def _load_filter(path: Path):
    """RLlib's ``MeanStdFilter`` as the checkpoint left it (None when the run had none)."""
    if not path.is_file():
        return None
    from ray.rllib.utils.filter import MeanStdFilter, RunningStat

    with open(path, "rb") as f:
        state = next(iter(pickle.load(f).values()))
    obs_filter = MeanStdFilter(tuple(state["shape"]), demean=state["de_mean_to_zero"],
                               destd=state["de_std_to_one"], clip=state["clip_by_value"])
    obs_filter.running_stats = RunningStat.from_state(state["running_stats"][0])
    return obs_filter


# -- benchmark ------------------------------------------------------------------------------


def time_ppo(env_id: str, runners: int, steps: int, envs_per_runner: int | None = None) -> float:
    """Seconds per env step of RLlib PPO training (sampling on ``runners`` env runners and
    the learner's updates) with the env's block, after one warm-up iteration; Ray is
    started here (a local cluster) unless it runs already."""
    ray = import_ray()
    from ray.tune.registry import register_env

    if not ray.is_initialized():
        connect(ray, None)
    register_env(ENV_NAME, env_creator)
    block = load_block(env_id, residual=False)
    per_runner = envs_per_runner or block.get("num_envs_per_env_runner", 8)
    algo = build_config(block, env_id, False, 0, runners, per_runner).build_algo()
    algo.train()  # warm-up: the runners' first sampling and the learner's first update
    done, t = 0, time.perf_counter()
    while done < steps:
        done += int(algo.train()["env_runners"]["num_env_steps_sampled"])
    seconds = (time.perf_counter() - t) / done
    algo.stop()
    return seconds
