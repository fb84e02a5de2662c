"""Run folders of ``python -m train``: layout and atomic checkpoints.

A run folder holds::

    run.json            what eval needs: env id, env kwargs, algo, residual and scale
    config.yml          the hyperparameters used;  args.yml  the CLI arguments
    command.txt         the exact command line (each --resume adds its own line)
    checkpoints/step_<N>/{model.zip, vecnormalize.pkl[, replay_buffer.pkl], COMPLETE}
    best/{model.zip, vecnormalize.pkl}   final/{model.zip, vecnormalize.pkl}
    learning_curve.json task metrics on the same evaluation episodes through training
    evaluations.npz     EvalCallback learning curve;  tb/  TensorBoard logs

A run of ``--engine rllib`` (``run.json``'s ``engine``) has the same files but for the
models: its ``checkpoints/step_<N>/`` (with ``COMPLETE``) and ``final/`` are RLlib's own
checkpoints (``Algorithm.save_to_path``), and it has no ``best/``, ``evaluations.npz`` or
``tb/``.

A checkpoint is written into a hidden temporary folder and renamed into place once
complete, and only folders with a ``COMPLETE`` marker are ever resumed from. Loading a
run's policy is ``hopper_envs.train.loading.load_policy``; writing a new run's records
(``new_run_folder``, ``record_resume``, ``record_wall_time``) is here too, for both engines.
"""

from __future__ import annotations

import json
import os
import shlex
import shutil
import sys
import time
import zipfile
from pathlib import Path
from typing import Callable

import yaml

from hopper_envs.train.envs import EnvRecipe

COMPLETE = "COMPLETE"


def write_checkpoint(folder: Path, step: int, model, vec_normalize, replay_buffer: bool) -> Path:
    """Write a complete SB3 checkpoint atomically; return its folder."""
    def save(tmp: Path) -> None:
        model.save(tmp / "model.zip")
        if vec_normalize is not None:
            vec_normalize.save(str(tmp / "vecnormalize.pkl"))
        if replay_buffer:
            model.save_replay_buffer(tmp / "replay_buffer.pkl")

    return write_checkpoint_with(folder, step, save)


def write_checkpoint_with(folder: Path, step: int, save: Callable[[Path], None]) -> Path:
    """``save(tmp)`` writes the checkpoint of step ``step`` into an empty temporary folder,
    which becomes ``folder/step_<step>`` with its ``COMPLETE`` marker once ``save`` returns
    (any engine's checkpoint: SB3's files, RLlib's ``save_to_path``)."""
    folder.mkdir(parents=True, exist_ok=True)
    final = folder / f"step_{step:010d}"
    tmp = folder / f".tmp_step_{step:010d}"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    save(tmp)
    (tmp / COMPLETE).write_text(json.dumps({"num_timesteps": int(step)}))
    shutil.rmtree(final, ignore_errors=True)
    os.replace(tmp, final)
    return final


def same_model(a: Path, b: Path) -> bool:
    """Whether the model archives ``a`` and ``b`` hold the same files, byte for byte.

    Two saves of one model differ in the archive's own bytes: a zip entry keeps the time it
    was written (to 2 s), so the final model and the checkpoint written beside it compare
    unequal as files whenever the clock crosses such a boundary between the two saves."""
    with zipfile.ZipFile(a) as first, zipfile.ZipFile(b) as second:
        names = sorted(first.namelist())
        return names == sorted(second.namelist()) and all(
            first.read(name) == second.read(name) for name in names)


def checkpoint_step(checkpoint: Path) -> int:
    """The env steps of a complete checkpoint folder (its ``COMPLETE`` marker)."""
    return int(json.loads((Path(checkpoint) / COMPLETE).read_text())["num_timesteps"])


def complete_checkpoints(run_dir: Path) -> list[Path]:
    """The complete checkpoint folders of ``run_dir``, newest first."""
    folder = Path(run_dir) / "checkpoints"
    done = [p for p in folder.glob("step_*") if (p / COMPLETE).is_file()] \
        if folder.is_dir() else []
    return sorted(done, key=lambda p: int(p.name.split("_")[1]), reverse=True)


def newest_checkpoint(run_dir: Path) -> Path | None:
    """The newest complete checkpoint folder of ``run_dir``, or None."""
    done = complete_checkpoints(run_dir)
    return done[0] if done else None


def run_folder_of(path: Path) -> Path | None:
    """The run folder (the one with ``run.json``) that holds ``path``: the path itself, or
    the folder of a model inside it (``final/``, ``best/``, ``checkpoints/step_N/``)."""
    path = Path(path).resolve()
    folders = [path, *path.parents] if path.is_dir() else list(path.parents)
    return next((folder for folder in folders[:3] if (folder / "run.json").is_file()), None)


def prune_checkpoints(run_dir: Path, keep: int) -> None:
    """Delete all but the newest ``keep`` (>= 1) complete checkpoints."""
    for old in complete_checkpoints(run_dir)[keep:]:
        shutil.rmtree(old, ignore_errors=True)


# -- a run's records ------------------------------------------------------------------------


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
        "env_recipe": EnvRecipe.from_config(args.env, config, args.residual).as_json(),
    }, indent=2) + "\n")
    return run_dir

def command_line(argv) -> str:
    """The command of this training run (``argv``, or the process's own), one line."""
    return "python -m train " + shlex.join(sys.argv[1:] if argv is None else argv) + "\n"

def record_resume(run_dir: Path, argv) -> None:
    """Add a resumed segment's command line to the run's ``command.txt`` (any engine's)."""
    with open(run_dir / "command.txt", "a") as commands:
        commands.write(command_line(argv))

def set_total_steps(run_dir: Path, config: dict) -> None:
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

def resume_error(run_dir: Path, what: str) -> SystemExit:
    """The one-line exit of a ``--resume RUN`` that cannot be resumed."""
    return SystemExit(f"python -m train: error: --resume {run_dir}: {what}")

def check_run_folder(run_dir: Path) -> None:
    """Exit with one line naming ``--resume`` unless ``run_dir`` is a run folder."""
    if not run_dir.is_dir():
        raise resume_error(run_dir, "no such run folder")
    missing = [n for n in ("args.yml", "config.yml", "run.json") if not (run_dir / n).is_file()]
    if missing:
        raise resume_error(run_dir, f"not a run folder of python -m train "
                                    f"(no {', '.join(missing)})")
