"""The quick default ``python -m eval``: each policy shipped with several training seeds
plays the median seed that ``MEDIAN_SEEDS`` records, and its row's figures are those of the
full run's; ``--all-seeds`` and any other run play every seed."""

import json

import pytest

from hopper_envs.eval import evaluate, results
from hopper_envs.tasks import TASKS
from hopper_envs.train import policies as policy_lib

ENV = "hopper_envs/TailReorient3D-v0"  # 50-step episodes: the cheapest shipped seeds


def test_the_record_names_a_median_seed_of_every_shipped_seed_group():
    """A policy (re)shipped without its median in the record would play every seed in the
    quick run (correct, but slow): rerun ``python -m eval --all-seeds`` to record it."""
    record = json.loads(results.MEDIAN_SEEDS.read_text())
    assert (record["split"], record["seed"]) == ("test", evaluate.DEFAULT_SEED)
    for env_id, spec in TASKS.items():
        groups = [run for run in policy_lib.shipped_runs(env_id)
                  if policy_lib.is_seed_group(run)]
        medians = results.median_seeds(env_id, spec.eval_episodes, "test",
                                        evaluate.DEFAULT_SEED)
        assert sorted(medians) == sorted(run.name for run in groups), env_id


def test_the_results_page_names_its_own_median_seeds():
    """The 100-episode table (every seed played) names each row's median seed; the quick
    run's record is of its own 20 episodes and may name another (it does for two rows)."""
    text = results.RESULTS_PAGE.read_text()
    block = text[text.index(results.TABLE_BEGIN):text.index(results.TABLE_END)]
    rows = [line for line in block.splitlines() if "training seeds" in line]
    assert rows and all("over seeds:" in row for row in rows)


def test_the_median_seed_alone_gives_the_full_runs_row(tmp_path):
    group = next(p for p in policy_lib.resolve(ENV, "shipped")
                 if isinstance(p, policy_lib.SeedGroup))
    full, summary, env = evaluate.evaluate(ENV, group, 3, evaluate.DEFAULT_SEED,
                                           progress=False)
    env.close()
    quick, quick_summary, env = evaluate.evaluate(ENV, group, 3, evaluate.DEFAULT_SEED,
                                                  progress=False,
                                                  median_seed=summary["median_seed"])
    env.close()
    assert [e.record() for e in quick] == [e.record() for e in full]
    assert {k: v for k, v in summary.items() if k != "seeds"} == quick_summary
    row_full = results.format_table([(ENV, group.name, summary)]).splitlines()[-1]
    row_quick = results.format_table([(ENV, group.name, quick_summary)]).splitlines()[-1]
    assert row_full.split("; median of")[0] == row_quick.split("; median of")[0]
    assert row_quick.endswith(f"({summary['median_seed']}; the spread: --all-seeds) |")


def test_a_record_of_other_seeds_or_episodes_is_not_used(tmp_path):
    group = next(run for run in policy_lib.shipped_runs(ENV)
                 if policy_lib.is_seed_group(run))
    seeds = [f.name for f in policy_lib.seed_folders(group)]
    path = tmp_path / "median_seeds.json"

    def write(entry, split="test"):
        path.write_text(json.dumps({"split": split, "seed": 10000,
                                    "policies": {ENV: {group.name: entry}}}))
        return results.median_seeds(ENV, 20, "test", 10000, path)

    good = {"episodes": 20, "median_seed": seeds[0], "seeds": seeds}
    assert write(good) == {group.name: seeds[0]}
    assert write({**good, "episodes": 100}) == {}
    assert write({**good, "seeds": seeds + ["seed_9"]}) == {}  # reshipped since
    assert write(good, split="validation") == {}
    assert results.median_seeds(ENV, 20, "test", 10000, tmp_path / "missing.json") == {}


@pytest.mark.parametrize("argv, quick", [([], True), (["--all-seeds"], False),
                                         (["--episodes", "20"], False)])
def test_only_the_plain_default_run_plays_the_median_seed_alone(monkeypatch, tmp_path, argv,
                                                                 quick):
    played = []

    def fake(env_id, policy, episodes, seed, video=None, rerun=None, progress=True,
             gif=None, median_seed=None):
        played.append((env_id, policy.name, median_seed))
        raise SystemExit(0)

    resolve = policy_lib.resolve
    monkeypatch.setattr(evaluate, "evaluate", fake)
    monkeypatch.setattr(evaluate.hopper_envs, "ENV_IDS", (ENV,))
    monkeypatch.setattr(evaluate.policy_lib, "resolve",
                        lambda env_id, name: [p for p in resolve(env_id, name)
                                              if isinstance(p, policy_lib.SeedGroup)][:1]
                        if name == "shipped" else [])
    with pytest.raises(SystemExit):
        evaluate.main([*argv, "--out", str(tmp_path), "--no-progress"])
    ((env_id, _, median),) = played
    assert (median is not None) == quick
