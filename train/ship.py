"""``python -m train.ship RUN NAME``: copy a finished run into ``eval/policies/<Env>/<NAME>/``.

Copies what evaluation and reproduction need (final model and VecNormalize statistics,
run.json, config.yml, args.yml, command.txt, evaluations.npz, learning_curve.json) and nothing else.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

SHIPPED = Path(__file__).resolve().parents[1] / "eval" / "policies"
FILES = ("run.json", "config.yml", "args.yml", "command.txt", "evaluations.npz",
         "learning_curve.json",
         "final/model.zip", "final/vecnormalize.pkl")


def ship(run_dir: Path, name: str) -> Path:
    meta = json.loads((run_dir / "run.json").read_text())
    dest = SHIPPED / meta["env_id"].split("/")[-1] / name
    missing = [f for f in FILES if not (run_dir / f).is_file()]
    if missing:
        raise SystemExit(f"{run_dir}: missing {missing}; is the run finished?")
    shutil.rmtree(dest, ignore_errors=True)
    for f in FILES:
        (dest / f).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(run_dir / f, dest / f)
    return dest


def main(argv=None) -> None:
    p = argparse.ArgumentParser(prog="python -m train.ship", description=__doc__.split("\n")[0])
    p.add_argument("run", type=Path)
    p.add_argument("name")
    args = p.parse_args(argv)
    print(f"shipped to {ship(args.run, args.name)}")


if __name__ == "__main__":
    main()
