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
run's policy is ``train.policies.load_policy``.
"""

from __future__ import annotations

import json
import os
import shutil
import zipfile
from pathlib import Path
from typing import Callable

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
