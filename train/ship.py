"""``python -m train.ship RUN NAME [--model final|best]``: copy a finished run into
``eval/policies/<Env>/<NAME>/``.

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
from train.policies import SHIPPED

FILES = ("run.json", "config.yml", "args.yml", "command.txt", "evaluations.npz",
         "learning_curve.json")
MODELS = {"final": ("final/model.zip", "final/vecnormalize.pkl"),
          "best": ("best/best_model.zip", "best/vecnormalize.pkl")}


def ship(run_dir: Path, name: str, model: str = "final") -> Path:
    meta = json.loads((run_dir / "run.json").read_text())
    dest = SHIPPED / task(meta["env_id"]).name / name
    zip_file, stats = MODELS[model]
    missing = [f for f in FILES + (zip_file, stats) if not (run_dir / f).is_file()]
    if missing:
        raise SystemExit(f"{run_dir}: missing {missing}; is the run finished?")
    shutil.rmtree(dest, ignore_errors=True)
    dest.mkdir(parents=True)
    for f in FILES:
        shutil.copy2(run_dir / f, dest / f)
    shutil.copy2(run_dir / zip_file, dest / "model.zip")
    shutil.copy2(run_dir / stats, dest / "vecnormalize.pkl")
    info = {"model": model, "run": run_dir.name}
    if model == "best":
        curve = np.load(run_dir / "evaluations.npz")
        info["selected_at_timestep"] = int(curve["timesteps"][curve["results"].mean(1).argmax()])
    (dest / "shipped.json").write_text(json.dumps(info, indent=2) + "\n")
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
