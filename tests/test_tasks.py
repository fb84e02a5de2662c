"""The task registry: one ``TaskSpec`` row per env id, read by registration, baselines,
training, evaluation and the benchmark; and the packages' import directions."""

import ast
import dataclasses
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import hopper_envs
from hopper_envs.tasks import TASKS, TaskSpec, load_reference, task

ROOT = Path(__file__).resolve().parents[1]


def test_every_row_is_registered_as_it_says():
    assert hopper_envs.ENV_IDS == tuple(TASKS)
    for env_id, spec in TASKS.items():
        assert spec.env_id == env_id and env_id.startswith("hopper_envs/")
        registered = gym.spec(env_id)
        assert registered.entry_point == spec.entry_point
        assert registered.max_episode_steps == spec.max_episode_steps


@pytest.mark.parametrize("env_id", list(TASKS))
def test_a_row_names_code_that_exists_and_fits_together(env_id):
    spec = TASKS[env_id]
    env = gym.make(env_id)
    obs, info = env.reset(seed=0)
    controller = spec.make_baseline(env.unwrapped) if spec.baseline else None
    if controller is not None:
        controller.reset()
    steps = []
    for _ in range(40):
        action = controller.act(env.unwrapped) if controller is not None \
            else np.zeros(env.action_space.shape, dtype=np.float32)
        assert env.action_space.contains(np.asarray(action, dtype=np.float32))
        obs, reward, terminated, truncated, info = env.step(action)
        steps.append({k: info[k] for k in spec.metric_info_keys})  # KeyError: a key is off
    metrics = spec.episode_metrics(steps, True)
    assert {"success", "falls"} <= set(metrics)
    assert set(spec.table_metrics) <= set(metrics)
    key, direction = spec.headline
    assert key == "success_rate" or key in metrics
    assert spec.better(0.0, 1.0) == (direction == "lower")
    assert spec.plots is None or callable(load_reference(spec.plots))
    if spec.gif is not None:
        from hopper_envs.eval.record import GifShot

        GifShot(**spec.gif)
    env.close()


def test_unknown_ids_and_directions_are_named():
    with pytest.raises(ValueError, match="hopper_envs/Nope-v0"):
        task("hopper_envs/Nope-v0")
    row = TASKS["hopper_envs/VerticalHop-v0"]
    with pytest.raises(ValueError, match="direction"):
        dataclasses.replace(row, headline=("apex_error_m", "smaller"))
    with pytest.raises(ValueError, match="no baseline"):
        dataclasses.replace(row, baseline=None).make_baseline(None)


def test_bench_takes_a_task_without_a_baseline(monkeypatch):
    from hopper_envs.eval import bench

    row = dataclasses.replace(TASKS["hopper_envs/TailReorient3D-v0"],
                              env_id="hopper_envs/TailReorient3DNoBaseline-v0",
                              baseline=None)
    monkeypatch.setitem(TASKS, row.env_id, row)
    gym.register(row.env_id, entry_point=row.entry_point,
                 max_episode_steps=row.max_episode_steps)
    try:
        figures = bench.bench_env(row.env_id, steps=20, repeats=1, with_policy=True)
    finally:
        del gym.registry[row.env_id]
    assert figures["env"] > 0 and figures["raw"] > 0
    assert "baseline" not in figures and "residual" not in figures


def test_eval_refuses_the_baseline_of_a_task_without_one(monkeypatch):
    from hopper_envs.train.policies import resolve

    row = dataclasses.replace(TASKS["hopper_envs/TailReorient3D-v0"], baseline=None)
    monkeypatch.setitem(TASKS, row.env_id, row)
    with pytest.raises(ValueError, match="--policy baseline: .* has no baseline"):
        resolve(row.env_id, "baseline")
    from hopper_envs.eval.evaluate import _has

    assert not _has(row.env_id, "baseline") and _has(row.env_id, "shipped")


def _imported_packages(folder: Path, exclude=()) -> set[str]:
    """The packages that the modules of ``folder`` import, anywhere in the module: the
    top-level name, or ``hopper_envs.<sub>`` for this suite's own subpackages. Subfolders
    named in ``exclude`` are left out."""
    found = set()
    for path in folder.rglob("*.py"):
        if path.relative_to(folder).parts[0] in exclude:
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module] + ([f"{node.module}.{a.name}" for a in node.names]
                                         if node.module == "hopper_envs" else [])
            for name in names:
                parts = name.split(".")
                found.add(".".join(parts[:2]) if parts[0] == "hopper_envs" and len(parts) > 1
                          else parts[0])
    return found


def test_imports_go_one_way():
    """env core <- baselines <- train <- eval: no package imports one to its right, so
    there is no cycle (and the env core needs no training or evaluation code). The
    ``hopper-envs`` command (``hopper_envs/cli.py``) sits on top of them all."""
    layers = ["baselines", "train", "eval"]
    core = set(_imported_packages(ROOT / "hopper_envs", exclude=(*layers, "cli.py")))
    assert not core & {f"hopper_envs.{p}" for p in layers}, core
    for i, package in enumerate(layers):
        imported = _imported_packages(ROOT / "hopper_envs" / package)
        later = {f"hopper_envs.{p}" for p in layers[i + 1:]}
        assert not imported & later, (package, imported & later)
    assert not {"torch", "stable_baselines3"} & core
    assert not {"torch", "stable_baselines3"} & _imported_packages(ROOT / "hopper_envs" / "baselines")


def test_spec_references_are_strings_imported_on_first_use():
    for spec in TASKS.values():
        for reference in (spec.entry_point, spec.baseline, spec.metrics, spec.plots):
            assert reference is None or (isinstance(reference, str) and ":" in reference)
    assert all(isinstance(f.name, str) for f in dataclasses.fields(TaskSpec))


def test_results_page_table_is_the_one_eval_writes(tmp_path):
    from hopper_envs.eval.results import (RESULTS_PAGE, TABLE_BEGIN, TABLE_END,
                                          write_results_table)
    from hopper_envs.train.policies import shipped_runs

    assert RESULTS_PAGE == ROOT / "docs" / "results.md"
    text = RESULTS_PAGE.read_text()
    block = text[text.index(TABLE_BEGIN) + len(TABLE_BEGIN):text.index(TABLE_END)]
    rows = [line.split("|")[1:3] for line in block.strip().splitlines()[2:]]
    expected = [(spec.name, policy) for spec in TASKS.values()
                for policy in ["baseline"] * bool(spec.baseline)
                + [r.name for r in shipped_runs(spec.env_id)]]
    assert [(e.strip(), p.strip()) for e, p in rows] == expected

    page = tmp_path / "results.md"
    page.write_text(f"intro\n{TABLE_BEGIN}\nold\n{TABLE_END}\nafter\n")
    assert write_results_table(page, "| new |")
    assert page.read_text() == f"intro\n{TABLE_BEGIN}\n| new |\n{TABLE_END}\nafter\n"
    page.write_text("no table here\n")
    assert not write_results_table(page, "| new |")
    assert page.read_text() == "no table here\n"
