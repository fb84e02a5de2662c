"""``python -m eval benchmark``: the learning benchmark page, generated from the shipped run
folders and the results record of ``python -m eval --episodes 100``."""

import json

from hopper_envs.cli import parse_command
from hopper_envs.eval.benchmark import main, render, rows
from hopper_envs.tasks import TASKS
from hopper_envs.train.policies import shipped_runs

SHIPPED = [(env_id, folder.name) for env_id in TASKS for folder in shipped_runs(env_id)]


def test_a_row_for_every_shipped_variant_with_its_budget_and_command():
    table = rows([])
    assert [(r["env_id"], r["variant"]) for r in table] == SHIPPED
    for row in table:
        assert row["budget"] > 0 and row["command"].startswith("python -m train ")
        assert row["success"] == "-" and row["headline"] == "-"  # no results record
        if row["wall_s"] is not None:
            assert abs(row["steps_per_s"] - row["budget"] / row["wall_s"]) < 1e-9


def test_the_test_figures_come_from_the_results_record(tmp_path):
    env_id, variant = SHIPPED[0]
    key = TASKS[env_id].headline[0]
    summary = {"success_rate": 0.97, "success_rate_ci95": [0.93, 1.0], key: 0.0123,
               f"{key}_ci95": [0.011, 0.0135], "median_seed": "seed_1", "training_seeds": 3}
    results = tmp_path / "results.json"
    results.write_text(json.dumps([{"env_id": env_id, "policy": variant,
                                    "summary": summary}]))
    row = next(r for r in rows(json.loads(results.read_text())) if r["variant"] == variant)
    assert row["success"] == "0.97 [0.93, 1.00]"
    assert row["headline"] == f"{key} 0.0123 [0.0110, 0.0135]"
    assert row["seeds"].endswith("(seed_1)")
    page = tmp_path / "learning.md"
    assert main(["--results", str(results), "--out", str(page)]) == 0
    text = page.read_text()
    assert text == render(json.loads(results.read_text()))
    assert "0.97 [0.93, 1.00]" in text and "## Learning curves" in text
    anchor = f"reproduce.md#{env_id.split('/')[1].lower()}-{variant}"
    assert anchor in text, anchor
    assert parse_command(["eval", "benchmark", "--out", str(page)]).out == page
