"""The eval CLI, recordings and the benchmark command, on one short episode."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: envs evaluated with their baseline only, and why
UNSHIPPED = {"hopper_envs/BipedWalkHZD-v0": "the biped's learned policies are trained and "
             "shipped for BipedWalkHZDPerturbed-v0 (pushes and randomisation)"}


def _eval(*args, timeout=300):
    done = subprocess.run([sys.executable, "-m", "eval", *args], capture_output=True,
                          text=True, timeout=timeout, cwd=ROOT,
                          env={**__import__("os").environ, "MUJOCO_GL": "egl"})
    assert done.returncode == 0, done.stderr[-3000:]
    return done


@pytest.mark.parametrize("policy", ["baseline", "zero"])
def test_eval_cli_writes_json_with_summary(tmp_path, policy):
    out = tmp_path / "e.json"
    done = _eval("--env", "hopper_envs/VerticalHop-v0", "--policy", policy, "--episodes",
                 "1", "--json", str(out), "--plots", str(tmp_path / "plots"), "--no-progress")
    data = json.loads(out.read_text())
    summary = data["summary"]
    for key in ("return_mean", "return_std", "success_rate", "apex_error_m", "falls"):
        assert key in summary
    assert len(data["episodes"]) == 1 and data["episodes"][0]["length"] == 5000
    assert (tmp_path / "plots" / "apex_per_hop.png").stat().st_size > 1000
    assert "| VerticalHop-v0 |" in done.stdout
    if policy == "baseline":
        assert summary["success_rate"] == 1.0


def test_shipped_policies_load_and_run(tmp_path):
    from eval.policies import shipped_runs

    import hopper_envs

    for env_id in hopper_envs.ENV_IDS:
        if env_id in UNSHIPPED:
            assert not shipped_runs(env_id), (env_id, UNSHIPPED[env_id])
            continue
        assert shipped_runs(env_id), f"no shipped policy for {env_id}"
        for run in shipped_runs(env_id):
            for name in ("command.txt", "config.yml", "run.json", "model.zip",
                         "vecnormalize.pkl", "learning_curve.json", "shipped.json"):
                assert (run / name).is_file(), (run, name)
        done = _eval("--env", env_id, "--policy", "shipped", "--episodes", "1",
                     "--no-progress")
        for run in shipped_runs(env_id):
            assert f"| {run.name} |" in done.stdout


def test_eval_records_video_and_rerun(tmp_path):
    _eval("--env", "hopper_envs/VerticalHop-v0", "--policy", "baseline", "--episodes", "1",
          "--video", str(tmp_path / "run.mp4"), "--rerun", str(tmp_path / "run.rrd"),
          "--no-progress")
    assert (tmp_path / "run.mp4").stat().st_size > 10_000
    assert (tmp_path / "run.rrd").stat().st_size > 10_000


def test_default_policies_of_an_env_without_shipped_runs_are_the_baseline():
    done = _eval("--env", "hopper_envs/BipedWalkHZD-v0", "--episodes", "1", "--no-progress")
    assert "| BipedWalkHZD-v0 | baseline |" in done.stdout
    assert done.stdout.count("| BipedWalkHZD-v0 |") == 1


def test_eval_rejects_unknown_policy_and_env():
    for args in (["--policy", "nonsense"], ["--env", "hopper_envs/Nope-v0"]):
        done = subprocess.run([sys.executable, "-m", "eval", *args, "--episodes", "1"],
                              capture_output=True, text=True, cwd=ROOT, timeout=120)
        assert done.returncode == 2 and ("--policy" in done.stderr or "--env" in done.stderr)


def test_bench_prints_every_env_and_gymnasium_hopper():
    done = _eval("bench", "--steps", "200", "--repeats", "1", "--no-policy")
    assert "VerticalHop-v0" in done.stdout and "Hopper-v5" in done.stdout
