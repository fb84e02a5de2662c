"""The evaluation protocol (``hopper_envs/protocol.py``): seed splits enforced by every
command, bootstrap intervals, model selection on validation seeds only, and shipping and
reporting several training seeds."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from hopper_envs import protocol
from hopper_envs.tasks import TASKS

ENV = "hopper_envs/VerticalHop-v0"
ROOT = Path(__file__).resolve().parents[1]


def _run(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True,
                          timeout=timeout, cwd=ROOT)


def test_splits_do_not_overlap_and_checks_name_the_argument():
    (a, b), (c, d), (e, _) = (protocol.SPLITS[k] for k in ("train", "validation", "test"))
    assert a == 0 and b == c == 5000 and d == e == 10_000
    protocol.check_seeds("train", 4996, 4)
    protocol.check_seeds("validation", 5000, 50)
    protocol.check_seeds("test", 10_000, 100)
    for split, first, count in (("train", 4997, 4), ("validation", 4999, 1),
                                ("validation", 9990, 20), ("test", 9999, 1)):
        with pytest.raises(ValueError, match=r"--seed=\d+: seeds .* leave the " + split):
            protocol.check_seeds(split, first, count, "--seed")
    with pytest.raises(ValueError, match="split='dev'"):
        protocol.first_seed("dev")


def test_bootstrap_interval():
    rng = np.random.default_rng(1)
    x = rng.normal(1.0, 0.5, size=100)
    lo, hi = protocol.bootstrap_ci(x)
    assert lo < x.mean() < hi
    assert protocol.bootstrap_ci(x) == (lo, hi)  # seeded: the same every time
    # about the normal interval 1.96 sigma / sqrt(n)
    assert hi - lo == pytest.approx(2 * 1.96 * x.std() / 10, rel=0.2)
    lo4, hi4 = protocol.bootstrap_ci(x[:25])
    assert hi4 - lo4 > 1.5 * (hi - lo)  # fewer episodes, a wider interval
    assert protocol.bootstrap_ci([0.3, 0.3, np.nan]) == (0.3, 0.3)
    assert all(np.isnan(protocol.bootstrap_ci([1.0])))


def test_rank_key_orders_success_then_falls_then_headline():
    lower = ("apex_error_m", "lower")
    a = {"success_rate": 1.0, "falls": 2, "apex_error_m": 0.001}
    b = {"success_rate": 1.0, "falls": 0, "apex_error_m": 0.01}
    c = {"success_rate": 0.9, "falls": 0, "apex_error_m": 0.0001}
    d = {"success_rate": 1.0, "falls": 0, "apex_error_m": 0.005}
    e = {"success_rate": 1.0, "falls": 0, "apex_error_m": float("nan")}
    order = sorted([a, b, c, d, e], key=lambda s: protocol.rank_key(s, lower))
    assert order == [d, b, e, a, c]
    higher = ("flip_angle_rad", "higher")
    assert protocol.rank_key({"success_rate": 1, "flip_angle_rad": 6.3}, higher) < \
        protocol.rank_key({"success_rate": 1, "flip_angle_rad": 6.1}, higher)


def test_train_refuses_seeds_outside_the_training_split(tmp_path):
    for extra, message in ((["--seed", "5000"], "--seed=5000: seeds 5000..5000 leave the train"),
                           (["--seed", "4998", "--n-envs", "4"], "4 sub-envs take seed + i")):
        done = _run("train", "--env", ENV, "--algo", "ppo", "--log-dir", str(tmp_path),
                    *extra, timeout=120)
        assert done.returncode != 0 and message in done.stderr, done.stderr[-1500:]
    assert not any(tmp_path.iterdir())  # nothing written


def test_eval_seeds_belong_to_the_split(tmp_path):
    done = _run("eval", "--env", ENV, "--policy", "zero", "--seed", "5000", "--episodes", "1")
    assert done.returncode != 0 and "leave the test seeds" in done.stderr
    out = tmp_path / "v.json"
    done = _run("eval", "--env", ENV, "--policy", "zero", "--split", "validation",
                "--episodes", "2", "--json", str(out))
    assert done.returncode == 0, done.stderr[-1500:]
    assert [e["seed"] for e in json.loads(out.read_text())[0]["episodes"]] == [5000, 5001]


def test_eval_table_gives_bootstrap_intervals():
    from hopper_envs.eval.evaluate import evaluate
    from hopper_envs.eval.results import format_table
    from hopper_envs.train.policies import BaselinePolicy

    episodes, summary, env = evaluate(ENV, BaselinePolicy(ENV), 4, 10_000, progress=False)
    env.close()
    values = [e.metrics["apex_error_m"] for e in episodes]
    assert summary["apex_error_m_ci95"] == protocol.bootstrap_ci(values)
    lo, hi = summary["apex_error_m_ci95"]
    assert lo <= summary["apex_error_m"] <= hi
    assert f"apex_error_m {summary['apex_error_m']:.4f} [{lo:.4f}, {hi:.4f}]" in \
        format_table([(ENV, "baseline", summary)])


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    """Two tiny PPO runs of VerticalHop, training seeds 1 and 2, with checkpoints."""
    folder = tmp_path_factory.mktemp("runs")
    for seed in (1, 2):
        done = _run("train", "--env", ENV, "--algo", "ppo", "--seed", str(seed),
                    "--log-dir", str(folder), "--run-name", f"s{seed}", "--n-envs", "1",
                    "--timesteps", "1024", "--checkpoint-freq", "512", "--eval-freq",
                    "1024", "--eval-episodes", "1", "--no-progress-bar")
        assert done.returncode == 0, done.stderr[-2000:]
    return [folder / "s1", folder / "s2"]


def test_selection_uses_validation_seeds_and_ranks_every_candidate(two_runs, monkeypatch):
    import hopper_envs.eval.evaluate as evaluate_module
    from hopper_envs.eval import select

    seen = []
    real = evaluate_module.evaluate

    def spy(env_id, policy, episodes, seed, *args, **kwargs):
        seen.append((seed, episodes))
        return real(env_id, policy, episodes, seed, *args, **kwargs)

    monkeypatch.setattr(evaluate_module, "evaluate", spy)
    record = select.select(ENV, two_runs, 2, progress=False)
    assert seen and all(s == 5000 and n == 2 for s, n in seen)  # validation, never test
    headline = TASKS[ENV].headline
    for run, seed in zip(record["runs"], (1, 2)):
        names = [c["model"] for c in run["candidates"]]
        assert {"final", "best"} <= set(names) and any(n.startswith("step_") for n in names)
        keys = [protocol.rank_key(c["summary"], headline) for c in run["candidates"]]
        assert keys == sorted(keys) and run["selected"] == names[0]
        assert run["training_seed"] == seed
        steps = {c["model"]: c["step"] for c in run["candidates"]}
        assert steps["final"] == 1024  # the newest checkpoint's
        assert steps["best"] == 1024  # the one evaluation's (evaluations.npz)
        assert all(steps[n] == int(n[5:]) for n in names if n.startswith("step_"))
    assert "| s1 | 1 | " in select.format_selection(record)


def test_selection_plot_draws_each_run_and_the_baseline(two_runs, tmp_path):
    out = tmp_path / "selection.png"
    done = _run("eval", "select", "--env", ENV, *map(str, two_runs), "--episodes", "1",
                "--plot", str(out), "--json", str(tmp_path / "s.json"), "--no-progress")
    assert done.returncode == 0, done.stderr[-2000:]
    assert out.stat().st_size > 10_000 and out.read_bytes()[:4] == b"\x89PNG"
    record = json.loads((tmp_path / "s.json").read_text())
    assert record["baseline"]["success_rate"] == 1.0  # the baseline on the same episode


def test_ship_seeds_and_report_the_median_seed(two_runs, tmp_path, monkeypatch):
    from hopper_envs.eval import select
    from hopper_envs.eval.evaluate import evaluate
    from hopper_envs.eval.results import format_table
    from hopper_envs.train import policies, ship

    monkeypatch.setattr(ship, "SHIPPED", tmp_path)
    monkeypatch.setattr(policies, "SHIPPED", tmp_path)
    record = select.select(ENV, two_runs, 1, progress=False)
    dest = ship.ship_seeds(record, "ppo_scratch")
    assert sorted(p.name for p in dest.iterdir()) == ["seed_1", "seed_2", "shipped.json"]
    shipped = json.loads((dest / "shipped.json").read_text())
    assert shipped["seeds"] == ["seed_1", "seed_2"]
    assert shipped["selection"]["split"] == "validation"
    assert json.loads((dest / "seed_2" / "shipped.json").read_text())["model"] == \
        record["runs"][1]["selected"]

    [group] = policies.resolve(ENV, "shipped")
    assert isinstance(group, policies.SeedGroup) and len(group.members) == 2
    _, summary, env = evaluate(ENV, group, 2, 10_000, progress=False)
    env.close()
    assert summary["training_seeds"] == 2 and set(summary["seeds"]) == {"seed_1", "seed_2"}
    each = {}
    for member in group.members:
        _, s, e = evaluate(ENV, member, 2, 10_000, progress=False)
        e.close()
        each[member.loaded.run_dir.name] = s
    # the median of two by rank_key is the second: the worse one (or either, in a tie)
    median = summary["median_seed"]
    [other] = set(each) - {median}
    key = lambda n: protocol.rank_key(each[n], TASKS[ENV].headline)  # noqa: E731
    assert key(median) >= key(other)
    assert summary["apex_error_m"] == each[median]["apex_error_m"]
    assert summary["seeds"][other]["apex_error_m"] == each[other]["apex_error_m"]
    assert "median of 2 training seeds" in format_table([(ENV, "ppo_scratch", summary)])


def test_same_model_compares_the_archives_files_not_their_timestamps(tmp_path):
    import zipfile

    from hopper_envs.train import runs

    def archive(name, when, data):
        with zipfile.ZipFile(tmp_path / name, "w") as out:
            for member, payload in data.items():
                out.writestr(zipfile.ZipInfo(member, date_time=when), payload)
        return tmp_path / name

    files = {"data": b'{"n_steps": 8}', "policy.pth": b"\x00\x01"}
    first = archive("a.zip", (2026, 1, 1, 0, 0, 0), files)
    later = archive("b.zip", (2026, 1, 1, 0, 0, 2), files)  # one save, two seconds on
    assert first.read_bytes() != later.read_bytes()
    assert runs.same_model(first, later)
    assert not runs.same_model(first, archive("c.zip", (2026, 1, 1, 0, 0, 0),
                                              {**files, "policy.pth": b"\x00\x02"}))
    assert not runs.same_model(first, archive("d.zip", (2026, 1, 1, 0, 0, 0),
                                              {"data": files["data"]}))
