"""``python -m train.ship RUN NAME [--model final|best]``: copy a finished run into
``eval/policies/<Env>/<NAME>/``; ``ship_seeds`` (``python -m eval select --ship``) ships one
selected model per training seed into ``eval/policies/<Env>/<NAME>/seed_<k>/``.

Copies what evaluation and reproduction need: the chosen model (``final``, or ``best``: the
EvalCallback's best on its fixed evaluation episodes, seeds 5000+) with its VecNormalize
statistics as ``model.zip`` and ``vecnormalize.pkl``, and run.json, config.yml, args.yml,
command.txt, evaluations.npz, learning_curve.json; ``shipped.json`` says which model it is.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

import numpy as np

from hopper_envs.tasks import task
from hopper_envs.train.policies import SHIPPED

FILES = ("run.json", "config.yml", "args.yml", "command.txt", "evaluations.npz",
         "learning_curve.json")
#: what an ``--imitate`` run has besides (``train/imitate.py``), copied where present
OPTIONAL_FILES = ("imitation.json",)
MODELS = {"final": ("final/model.zip", "final/vecnormalize.pkl"),
          "best": ("best/best_model.zip", "best/vecnormalize.pkl"),
          "clone": ("clone/model.zip", "clone/vecnormalize.pkl")}


def ship(run_dir: Path, name: str, model: str = "final") -> Path:
    meta = json.loads((run_dir / "run.json").read_text())
    dest = SHIPPED / task(meta["env_id"]).name / name
    zip_file, stats = MODELS[model]
    missing = [f for f in FILES + (zip_file, stats) if not (run_dir / f).is_file()]
    if missing:
        raise SystemExit(f"{run_dir}: missing {missing}; is the run finished?")
    shutil.rmtree(dest, ignore_errors=True)
    dest.mkdir(parents=True)
    info = {"model": model, "run": run_dir.name}
    if model == "best":
        curve = np.load(run_dir / "evaluations.npz")
        info["selected_at_timestep"] = int(curve["timesteps"][curve["results"].mean(1).argmax()])
    _copy_run([run_dir / f for f in FILES + OPTIONAL_FILES if (run_dir / f).is_file()],
              run_dir / zip_file, run_dir / stats, dest, info)
    return dest


def _copy_run(files: list[Path], zip_file: Path, stats: Path, dest: Path, info: dict) -> None:
    """Fill the empty folder ``dest`` as a shipped run folder: ``files``, the model as
    ``model.zip`` with its VecNormalize statistics (where it has them), ``shipped.json``."""
    for f in files:
        shutil.copy2(f, dest / f.name)
    shutil.copy2(zip_file, dest / "model.zip")
    if stats.is_file():
        shutil.copy2(stats, dest / "vecnormalize.pkl")
    (dest / "shipped.json").write_text(json.dumps(info, indent=2) + "\n")


def _model_files(run_dir: Path, model: str) -> tuple[Path, Path]:
    """The model zip and VecNormalize file of ``model``: ``final``, ``best``, a checkpoint
    ``step_N``, or ``shipped`` (a shipped run folder's own)."""
    if model in MODELS:
        return tuple(run_dir / f for f in MODELS[model])
    if model == "shipped":
        return run_dir / "model.zip", run_dir / "vecnormalize.pkl"
    return run_dir / "checkpoints" / model / "model.zip", \
        run_dir / "checkpoints" / model / "vecnormalize.pkl"


def ship_seeds(selection: dict, name: str) -> Path:
    """Ship the model that ``selection`` (``eval.select.select``'s record) chose in each of
    its runs, one training seed each, as ``eval/policies/<Env>/<name>/seed_<k>/`` (a run
    folder as ``ship`` writes it), with the whole selection in ``<name>/shipped.json``."""
    env_id = selection["env_id"]
    dest = SHIPPED / task(env_id).name / name
    plan = []
    for run in selection["runs"]:
        run_dir = Path(run["run"])
        meta = json.loads((run_dir / "run.json").read_text())
        if meta.get("engine", "sb3") != "sb3":
            raise SystemExit(f"{run_dir}: an --engine {meta['engine']} run; only SB3 runs "
                             "ship")
        files = [run_dir / f for f in FILES + OPTIONAL_FILES if (run_dir / f).is_file()]
        zip_file, stats = _model_files(run_dir, run["selected"])
        if not zip_file.is_file():
            raise SystemExit(f"{run_dir}: no {zip_file.name} for model {run['selected']}")
        plan.append((f"seed_{run['training_seed']}", files, zip_file, stats, run))
    if len({p[0] for p in plan}) != len(plan):
        raise SystemExit(f"the runs of {name} share a training seed: {[p[0] for p in plan]}")
    shutil.rmtree(dest, ignore_errors=True)
    dest.mkdir(parents=True)
    for folder, files, zip_file, stats, run in plan:
        (dest / folder).mkdir()
        _copy_run(files, zip_file, stats, dest / folder,
                  {"model": run["selected"], "run": Path(run["run"]).name,
                   "selected_on": "validation"})
    (dest / "shipped.json").write_text(json.dumps(
        {"seeds": [p[0] for p in plan], "selection": selection}, indent=2,
        default=float) + "\n")
    return dest


def main(argv=None) -> None:
    p = argparse.ArgumentParser(prog="python -m train.ship", description=__doc__.split("\n")[0])
    p.add_argument("run", type=Path)
    p.add_argument("name")
    p.add_argument("--model", choices=sorted(MODELS), default="final")
    args = p.parse_args(argv)
    print(f"shipped to {ship(args.run, args.name, args.model)}")


if __name__ == "__main__":
    main()
