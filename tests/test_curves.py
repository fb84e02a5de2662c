"""``python -m eval curves``: learning curves of run folders, the seeds of each recipe
grouped, with their median and spread against env steps and wall-clock seconds."""

import json
from pathlib import Path

import numpy as np
import pytest

from hopper_envs.eval.curves import main
from hopper_envs.eval.learning import load_curve, steps_to_reach, summarize, wall_clock

ROOT = Path(__file__).resolve().parents[1]
ENV = "hopper_envs/ForwardHop-v0"


def _run(folder: Path, errors, successes, repeat=1, segments=None, steps=(1000, 2000, 3000)):
    folder.mkdir(parents=True)
    (folder / "learning_curve.json").write_text(json.dumps({
        "env_id": ENV, "timesteps": list(steps), "return": [0.0] * len(steps),
        "metrics": [{"speed_error_mps": e, "success": s} for e, s in zip(errors, successes)],
        "baseline": {"return": 1.0, "speed_error_mps": 0.2}}))
    (folder / "run.json").write_text(json.dumps({
        "env_id": ENV, "action_repeat": repeat, "training_time": segments or []}))
    return folder


def test_the_seeds_of_a_recipe_give_its_median_and_spread(tmp_path):
    segments = [{"steps": [0, 2000], "wall_s": 10.0, "vec": "native"},
                {"steps": [2000, 3000], "wall_s": 20.0, "vec": "native"}]
    _run(tmp_path / "FH__0", [0.5, 0.3, 0.1], [0.0, 0.5, 1.0], 10, segments)
    _run(tmp_path / "FH__1", [0.6, 0.2, 0.3], [0.0, 0.9, 0.8], 10, segments)
    _run(tmp_path / "FH__2", [0.4, 0.4, 0.2], [0.1, 0.7, 0.9], 10, segments)
    _run(tmp_path / "other", [0.9, 0.9, 0.9], [0.0, 0.0, 0.0])
    out = tmp_path / "curves.json"
    assert main([str(tmp_path / "FH__*"), str(tmp_path / "other"), "--json", str(out),
                 "--plot", str(tmp_path / "curves.png")]) == 0
    fh, other = json.loads(out.read_text())
    assert (fh["variant"], len(fh["runs"]), other["variant"]) == ("FH", 3, "other")
    assert fh["env_steps"] == [10_000, 20_000, 30_000]  # agent steps x the action repeat
    assert fh["headline_metric"] == "speed_error_mps"
    assert np.allclose(fh["success"]["median"], [0.0, 0.7, 0.9])
    assert np.allclose(fh["success"]["low"], [0.0, 0.5, 0.8])
    assert np.allclose(fh["success"]["high"], [0.1, 0.9, 1.0])
    assert np.allclose(fh["headline"]["median"], [0.5, 0.3, 0.2])
    assert np.allclose(fh["headline"]["high"], [0.6, 0.4, 0.3])
    assert np.allclose(fh["wall_s"], [5.0, 10.0, 30.0])
    assert "wall_s" not in other  # no training_time recorded
    assert steps_to_reach(fh) == 30_000 and steps_to_reach(other) is None
    assert (tmp_path / "curves.png").stat().st_size > 5000


def test_a_pattern_without_runs_and_a_folder_without_a_curve_are_named(tmp_path, capsys):
    with pytest.raises(SystemExit):
        main([str(tmp_path / "nothing*"), "--json", str(tmp_path / "x.json")])
    assert "nothing*: no run folder matches" in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    with pytest.raises(SystemExit):
        main([str(tmp_path / "empty"), "--json", str(tmp_path / "x.json")])
    assert "no learning_curve.json" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main([str(tmp_path / "empty")])
    assert "nothing to write" in capsys.readouterr().err


def test_wall_clock_is_read_off_the_training_segments():
    segments = [{"steps": [0, 100], "wall_s": 4.0}, {"steps": [100, 300], "wall_s": 2.0}]
    assert np.allclose(wall_clock(np.array([50, 100, 200, 300]), segments),
                       [2.0, 4.0, 5.0, 6.0])
    assert wall_clock(np.array([50, 400]), segments) is None
    assert wall_clock(np.array([50]), []) is None


def test_the_shipped_seeds_of_a_policy_are_one_recipe():
    folders = sorted((ROOT / "hopper_envs/eval/policies/FrontFlip-v0/ppo_residual")
                     .glob("seed_*"))
    summary = summarize([load_curve(f) for f in folders])
    assert summary["variant"] == "ppo_residual" and len(summary["runs"]) == len(folders) >= 3
    assert summary["env_steps"] and "success" in summary and "wall_s" in summary


def test_metric_draws_another_task_metric_and_names_one_not_logged(tmp_path, capsys):
    _run(tmp_path / "FH__0", [0.5, 0.3, 0.1], [0.0, 0.5, 1.0])
    out = tmp_path / "c.json"
    assert main([str(tmp_path / "FH__0"), "--metric", "success", "--json", str(out)]) == 0
    summary, = json.loads(out.read_text())
    assert summary["headline_metric"] == "success"
    assert summary["headline"]["median"] == summary["success"]["median"] == [0.0, 0.5, 1.0]
    with pytest.raises(SystemExit):
        main([str(tmp_path / "FH__0"), "--metric", "apex_error_m", "--json", str(out)])
    assert "--metric 'apex_error_m'" in capsys.readouterr().err
