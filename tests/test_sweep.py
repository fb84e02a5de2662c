"""``python -m eval sweep``: one record per (value, policy) on the same episodes, the
values reaching the env, and bad parameters refused by the parser."""

from __future__ import annotations

import json

import pytest

from hopper_envs.eval import sweep
from hopper_envs.eval.evaluate import evaluate
from hopper_envs.realism import Delay, Realism
from hopper_envs.train.policies import BaselinePolicy

ENV = "hopper_envs/VerticalHop-v0"


def test_a_sweep_plays_each_value_and_its_zero_is_the_plain_evaluation(tmp_path, capsys):
    out = tmp_path / "sweep.json"
    assert sweep.main(["--env", ENV, "--param", "action_latency_ms", "0", "8", "--policy",
                       "baseline", "--episodes", "2", "--json", str(out),
                       "--plot", str(tmp_path / "sweep.png"), "--no-progress-bar"]) == 0
    records = json.loads(out.read_text())
    assert [(r["value"], r["policy"]) for r in records] == [(0.0, "baseline"),
                                                            (8.0, "baseline")]
    _, plain, env = evaluate(ENV, BaselinePolicy(ENV), 2, records[0]["seed"], progress=False)
    env.close()
    assert records[0]["apex_error_m"] == plain["apex_error_m"]  # a zero delay is ideal
    assert records[1]["apex_error_m"] != plain["apex_error_m"]
    assert (tmp_path / "sweep.png").stat().st_size > 0
    assert "| 8 | baseline |" in capsys.readouterr().out


def test_each_parameter_sets_its_part_of_the_realism():
    base = Realism()
    assert sweep.realism_at(base, "tailed_hopper", "action_latency_ms", 5).action_delay \
        == Delay(0.005, 0.005)
    assert sweep.realism_at(base, "tailed_hopper", "motor_strength", 0.8).motor_strength \
        == (0.8, 0.8)
    noisy = sweep.realism_at(base, "tailed_hopper", "noise_level", 2.0)
    assert noisy.noise_level == 2.0 and noisy.sensors
    late = sweep.realism_at(base, "rabbit", "sensor_latency_ms", 4)
    assert {s.delay for s in late.sensors.values()} == {Delay(0.004, 0.004)}


@pytest.mark.parametrize("param", [["latency", "1"], ["noise_level"], ["noise_level", "x"],
                                   ["motor_strength", "-1"]])
def test_a_bad_parameter_is_refused(param):
    with pytest.raises(SystemExit):
        sweep.main(["--env", ENV, "--param", *param, "--episodes", "1"])
