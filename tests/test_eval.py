"""The eval CLI, recordings and the benchmark command, on one short episode."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from hopper_envs.tasks import TASKS

ROOT = Path(__file__).resolve().parents[1]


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
    (data,) = json.loads(out.read_text())
    assert (data["env_id"], data["policy"]) == ("hopper_envs/VerticalHop-v0", policy)
    summary = data["summary"]
    for key in ("return_mean", "return_std", "success_rate", "apex_error_m", "falls"):
        assert key in summary
    assert len(data["episodes"]) == 1 and data["episodes"][0]["length"] == 5000
    assert (tmp_path / "plots" / "apex_per_hop.png").stat().st_size > 1000
    assert "| VerticalHop-v0 |" in done.stdout
    if policy == "baseline":
        assert summary["success_rate"] == 1.0


def test_shipped_policies_load_and_run(tmp_path):
    from hopper_envs.train.policies import run_folders, shipped_runs

    import hopper_envs

    for env_id in hopper_envs.ENV_IDS:
        if TASKS[env_id].unshipped:
            assert not shipped_runs(env_id), (env_id, TASKS[env_id].unshipped)
            continue
        assert shipped_runs(env_id), f"no shipped policy for {env_id}"
        for folder in shipped_runs(env_id):  # a run folder, or one per training seed
            assert (folder / "shipped.json").is_file(), folder
            for run in run_folders(folder):
                shipped = json.loads((run / "shipped.json").read_text())
                # a clone shipped from a run too short to be evaluated during training
                # has no learning curve; it has its cloning record instead
                clone_only = shipped["model"] == "clone" and \
                    not (run / "learning_curve.json").is_file()
                for name in ("command.txt", "config.yml", "run.json", "model.zip",
                             "vecnormalize.pkl", "shipped.json",
                             "imitation.json" if clone_only else "learning_curve.json"):
                    assert (run / name).is_file(), (run, name)
            if run_folders(folder) != [folder]:
                assert len(run_folders(folder)) >= 3, folder  # the protocol's 3 seeds
        done = _eval("--env", env_id, "--policy", "shipped", "--episodes", "1",
                     "--no-progress")
        for run in shipped_runs(env_id):
            assert f"| {run.name} |" in done.stdout


def test_eval_records_video_and_rerun(tmp_path):
    # TailReorient3D's 50-step episode: software rendering of a 5000-step one took a minute
    _eval("--env", "hopper_envs/TailReorient3D-v0", "--policy", "baseline", "--episodes", "1",
          "--video", str(tmp_path / "run.mp4"), "--rerun", str(tmp_path / "run.rrd"),
          "--no-progress")
    assert (tmp_path / "run.mp4").stat().st_size > 10_000
    assert (tmp_path / "run.rrd").stat().st_size > 10_000
    import imageio.v3 as iio

    frames = iio.imread(tmp_path / "run.mp4")  # every 10th of the 50 steps, and the reset
    assert frames.shape[0] == 6 and frames.std() > 1.0


def test_eval_json_holds_a_record_per_env_and_policy(tmp_path):
    """``--policy shipped`` means several policies: one JSON file takes them all, as the
    default run writes them one file each."""
    out = tmp_path / "all.json"
    _eval("--env", "hopper_envs/ForwardHop-v0", "--policy", "shipped", "--policy", "baseline",
          "--episodes", "1", "--json", str(out), "--no-progress")
    records = json.loads(out.read_text())
    from hopper_envs.train.policies import shipped_runs

    expected = [run.name for run in shipped_runs("hopper_envs/ForwardHop-v0")] + ["baseline"]
    assert [r["policy"] for r in records] == expected and len(expected) >= 3
    for r in records:
        assert r["env_id"] == "hopper_envs/ForwardHop-v0"
        assert len(r["episodes"]) == 1 and r["episodes"][0]["seed"] == 10_000
        assert set(r["summary"]) >= {"return_mean", "success_rate", "speed_error_mps", "falls"}
    # the records are those of single runs
    _eval("--env", "hopper_envs/ForwardHop-v0", "--policy", "baseline", "--episodes", "1",
          "--json", str(tmp_path / "one.json"), "--no-progress")
    assert json.loads((tmp_path / "one.json").read_text()) == records[-1:]


def test_eval_records_one_file_per_policy(tmp_path):
    _eval("--env", "hopper_envs/TailReorient3D-v0", "--env", "hopper_envs/FrontFlip-v0",
          "--policy", "baseline", "--policy", "zero", "--episodes", "1",
          "--rerun", str(tmp_path / "run.rrd"), "--no-progress")
    written = sorted(p.name for p in tmp_path.iterdir())
    assert written == sorted(f"run_{env}_{policy}.rrd"
                             for env in ("TailReorient3D-v0", "FrontFlip-v0")
                             for policy in ("baseline", "zero"))
    assert all((tmp_path / name).stat().st_size > 1000 for name in written)


def test_eval_takes_a_checkpoint_of_a_run(tmp_path):
    """An intermediate checkpoint (``RUN/checkpoints/step_N/model.zip``, or its folder) is
    evaluated with its own normalisation statistics and the run's recipe."""
    import shutil

    from hopper_envs.train.policies import run_folders, shipped_runs

    shipped = run_folders(shipped_runs("hopper_envs/VerticalHop-v0")[0])[0]
    run = tmp_path / "run"
    step = run / "checkpoints" / "step_0000004096"
    step.mkdir(parents=True)
    shutil.copy(shipped / "run.json", run)
    for name in ("model.zip", "vecnormalize.pkl"):
        shutil.copy(shipped / name, step)
    (step / "COMPLETE").write_text("{}")
    out = {}
    for name, policy in (("zip", step / "model.zip"), ("folder", step), ("shipped", shipped)):
        _eval("--env", "hopper_envs/VerticalHop-v0", "--policy", str(policy), "--episodes",
              "1", "--json", str(tmp_path / f"{name}.json"), "--no-progress")
        (out[name],) = json.loads((tmp_path / f"{name}.json").read_text())
    assert out["zip"]["policy"] == out["folder"]["policy"] == "run@step_0000004096"
    assert out["zip"]["episodes"] == out["folder"]["episodes"] == out["shipped"]["episodes"]


def test_eval_names_a_bad_policy_in_one_line(tmp_path):
    (tmp_path / "stray.zip").write_bytes(b"")
    broken = tmp_path / "run" / "final"
    broken.mkdir(parents=True)
    (tmp_path / "run" / "run.json").write_text(json.dumps(
        {"env_id": "hopper_envs/VerticalHop-v0", "algo": "ppo", "residual": False}))
    (broken / "model.zip").write_bytes(b"PK truncated")
    for spec, says in ((tmp_path / "stray.zip", "no run.json"),
                       (tmp_path / "run", "does not load")):
        done = subprocess.run([sys.executable, "-m", "eval", "--env",
                               "hopper_envs/VerticalHop-v0", "--policy", str(spec),
                               "--episodes", "1", "--no-progress"],
                              capture_output=True, text=True, cwd=ROOT, timeout=120)
        assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr[-2000:]
        assert str(spec) in done.stderr and says in done.stderr


def test_default_policies_of_an_env_without_shipped_runs_are_the_baseline(monkeypatch,
                                                                         tmp_path, capsys):
    from hopper_envs.eval import evaluate
    from hopper_envs.train import policies

    monkeypatch.setattr(policies, "shipped_runs", lambda env_id: [])  # none shipped
    monkeypatch.chdir(tmp_path)  # results/ goes here
    evaluate.main(["--env", "hopper_envs/BipedWalkHZD-v0", "--episodes", "1",
                   "--no-progress"])
    out = capsys.readouterr().out
    assert "| BipedWalkHZD-v0 | baseline |" in out
    assert out.count("| BipedWalkHZD-v0 |") == 1


def test_eval_rejects_unknown_policy_and_env():
    for args in (["--policy", "nonsense"], ["--env", "hopper_envs/Nope-v0"]):
        done = subprocess.run([sys.executable, "-m", "eval", *args, "--episodes", "1"],
                              capture_output=True, text=True, cwd=ROOT, timeout=120)
        assert done.returncode == 2 and ("--policy" in done.stderr or "--env" in done.stderr)


def test_bench_prints_every_env_and_gymnasium_hopper():
    done = _eval("bench", "--steps", "200", "--repeats", "1", "--no-policy")
    assert "VerticalHop-v0" in done.stdout and "Hopper-v5" in done.stdout
    assert "| env (vector) |" in done.stdout and "native 64" in done.stdout
    header = next(line for line in done.stdout.splitlines() if line.startswith("| env (vector)"))
    assert "native 64 python" in header and "native 64 bound" in header


def test_bench_times_ppo_the_residual_batch_and_evaluation(tmp_path):
    out = tmp_path / "bench.json"
    _eval("bench", "--env", "hopper_envs/VerticalHop-v0", "--steps", "100", "--repeats",
          "1", "--ppo-steps", "64", "--eval-episodes", "1", "--json", str(out))
    results = json.loads(out.read_text())
    vector = results["vector"]["hopper_envs/VerticalHop-v0"]
    for key in ("raw", "raw single env table", "native 64", "native 64 paired",
                "native 64 physics", "native 64 python", "native 64 bound",
                "batch 64", "async 16",
                "residual 64", "ppo dummy",
                "ppo native", "ppo native 64", "ppo residual", "ppo residual 16"):
        assert vector[key] > 0, key
    for key in ("ppo dummy", "ppo native", "ppo native 64", "ppo residual", "ppo residual 16"):
        assert 0 < vector[f"{key} update share"] < 1, key
    for key in ("ppo native", "ppo native 64", "ppo residual", "ppo residual 16"):
        # one round (--ppo-repeats 1): its ratio is the two figures' own
        assert vector[f"{key}/ppo dummy rounds"] == [vector[f"{key}/ppo dummy"]]
        assert vector[f"{key}/ppo dummy"] == pytest.approx(vector[key] / vector["ppo dummy"])
    timed = results["eval_seconds"]["hopper_envs/VerticalHop-v0"]
    assert set(timed) == {"baseline", "ppo_clone", "ppo_residual", "ppo_scratch"}
    assert all(seconds > 0 for seconds in timed.values())
    steps = results["eval_env_steps"]["hopper_envs/VerticalHop-v0"]
    assert set(steps) == set(timed) and all(n >= 1 for n in steps.values())


def test_bench_eval_per_step_ratio_divides_out_the_episodes_lengths():
    from hopper_envs.eval.bench import per_step_ratio

    # the learned policy takes twice the time for its episodes, which are twice as long
    timings = {"baseline": {"seconds": 2.0, "env_steps": 1000},
               "ppo_residual": {"seconds": 4.0, "env_steps": 2000}}
    assert per_step_ratio(timings, "ppo_residual") == 1.0
    assert per_step_ratio(timings, "baseline") == 1.0


def test_bench_times_the_figures_of_a_row_in_turn_and_keeps_each_best():
    from hopper_envs.eval.bench import figures_of, time_rounds

    calls = []
    seconds = {"raw": iter([0.5, 0.25, 0.4]), "env": iter([1.0, 2.0, 0.8])}

    def timer(name):
        def run():
            calls.append(name)
            return next(seconds[name])
        return run

    rates = figures_of(time_rounds({"raw": timer("raw"), "env": timer("env")}, repeats=3))
    assert calls == ["raw", "env"] * 3  # side by side in each round, not one after the other
    assert {k: rates[k] for k in ("raw", "env")} == {"raw": 4.0, "env": 1.25}


def test_bench_ratios_are_the_median_of_each_rounds_ratio():
    from hopper_envs.eval.bench import figures_of, time_rounds

    # round 2's raw timing ran in a fast spell and its env timing in a slow one
    seconds = {"raw": iter([0.5, 0.25, 0.4]), "env": iter([1.0, 2.0, 0.8])}
    figures = figures_of(time_rounds({k: (lambda k=k: next(seconds[k])) for k in seconds}, 3))
    assert figures["raw"] == 4.0 and figures["env"] == 1.25  # the best of each
    # rounds' ratios 0.5, 0.125 and 0.5: the median, not the bests' 1.25 / 4.0 = 0.3125
    assert figures["env/raw"] == 0.5
    assert figures["env/raw rounds"] == [0.5, 0.125, 0.5]  # every round's, in order
    assert "raw/raw" not in figures and "raw/raw rounds" not in figures


def test_bench_native_python_and_bound_are_derived_round_by_round():
    from hopper_envs.eval.bench import figures_of, python_and_bound

    # seconds per env step in two rounds: the native step, its physics, the batch alone
    rounds = {"raw": [4.0, 8.0], "native 64": [3.0, 5.0], "native 64 physics": [2.0, 3.5],
              "batch 64": [1.5, 2.5]}
    derived = python_and_bound(rounds)
    # each round's own figures, not the best ones (min - min would give 1.0 twice)
    assert derived == {"native 64 python": [1.0, 1.5], "native 64 bound": [2.5, 4.0]}
    figures = figures_of({**rounds, **derived})
    assert figures["native 64 python/raw rounds"] == [4.0, 8.0 / 1.5]
    assert figures["native 64 bound/raw rounds"] == [1.6, 2.0]
    assert figures["native 64 bound/raw"] == 1.8  # the median of the rounds' ratios


def test_bench_native_to_batch_is_the_median_of_the_rounds_ratios():
    from hopper_envs.eval.bench import native_to_batch

    # seconds per env step in three rounds; round 2's native timing hit a slow spell
    rounds = {"raw": [4.0, 4.0, 4.0], "native 64": [2.0, 6.0, 2.5], "batch 64": [1.0, 1.5, 2.0]}
    ratio = native_to_batch(rounds)
    # each round's native steps/s over its batch steps/s: 0.5, 0.25 and 0.8
    assert ratio == {"native 64/batch 64": 0.5, "native 64/batch 64 rounds": [0.5, 0.25, 0.8]}


def test_bench_vector_table_gives_native_64_against_batch_64(capsys):
    from hopper_envs.eval.bench.report import print_vector

    row = {"raw": 1000.0, "native 64": 800.0, "native 64/raw": 0.8, "batch 64": 1600.0,
           "batch 64/raw": 1.6, "native 64/batch 64": 0.5,
           "native 64/batch 64 rounds": [0.45, 0.5, 0.62]}
    print_vector({"hopper_envs/VerticalHop-v0": row}, ppo_repeats=1)
    tables = [[[c.strip() for c in line.strip("|").split("|")] for line in t.splitlines()]
              for t in capsys.readouterr().out.strip().split("\n\n") if t.startswith("|")]
    # the vector and spread tables (without PPO figures, no PPO tables)
    (header, _, cells), (spread_header, _, spread_cells) = tables
    assert cells[header.index("native 64 / batch 64")] == "0.50"  # a ratio, the rounds' median
    assert cells[header.index("native 64 (steps/s, x raw)")] == "800 (0.80)"
    assert spread_cells[spread_header.index("native 64 / batch 64")] == "0.45-0.62"
    assert spread_cells[spread_header.index("batch 64")] == "-"  # no rounds in this row


def test_bench_paired_timing_runs_the_two_in_turn_chunk_by_chunk():
    from hopper_envs.eval.bench import time_in_turn

    calls = []

    def timer(name, seconds):
        def run(k):
            calls.append((name, k))
            return seconds[k]
        return run

    raw, native = time_in_turn(timer("raw", [0.1, 0.2, 0.3]), timer("native", [0.4, 0.5, 0.6]),
                               3)
    assert calls == [("raw", 0), ("native", 0), ("raw", 1), ("native", 1), ("raw", 2),
                     ("native", 2)]
    assert (raw, native) == (0.1 + 0.2 + 0.3, 0.4 + 0.5 + 0.6)


def test_bench_paired_timing_covers_the_steps_of_both(monkeypatch):
    from hopper_envs.eval.bench import vector as bench
    from hopper_envs.envs.vector import BatchedVectorEnv

    raw_counted, native_counted = [], []
    raw_steps, vector_step = bench.raw_steps, BatchedVectorEnv.step

    def counting_raw(env, actions, resets, start, stop):
        raw_counted.append(stop - start)
        return raw_steps(env, actions, resets, start, stop)

    def counting_step(self, actions):
        native_counted.append(len(actions))
        return vector_step(self, actions)

    monkeypatch.setattr(bench, "raw_steps", counting_raw)
    monkeypatch.setattr(BatchedVectorEnv, "step", counting_step)
    raw, native = bench.time_paired("hopper_envs/VerticalHop-v0", 120, n=8, chunk=4)
    # 120 // 8 = 15 vector steps of 8 sub-envs: four chunks, the last of 3 vector steps
    assert raw_counted == [32, 32, 32, 24]
    assert native_counted == [8] * 15
    assert raw > 0 and native > 0


def test_bench_update_share_times_the_method_and_bounds_the_rate():
    from hopper_envs.eval.bench import TimedMethod, update_share

    class Model:
        def train(self, x):
            return 2 * x

    model = Model()
    timed = TimedMethod(model, "train")
    assert model.train(3) == 6 and timed.seconds > 0  # passes through, and counts
    # half of 1,000 env steps/s in the update: 2,000 were the rollouts free
    assert update_share({"ppo dummy": 1000.0, "ppo dummy update share": 0.5},
                        "ppo dummy") == "50% (2,000)"
    assert update_share({"ppo dummy": 1000.0}, "ppo dummy") == "-"


def test_bench_ppo_rounds_time_each_figure_in_turn_against_ppo_dummy(monkeypatch):
    from hopper_envs.eval.bench import to_dummy, training as bench

    calls = []
    # round 2 ran in a slow spell: both figures took twice as long
    seconds = {"dummy": iter([1e-3, 2e-3]), "native": iter([0.5e-3, 1e-3])}

    def fake_ppo(env_id, vec, steps, n_envs=None, config=None, split=None):
        calls.append((vec, n_envs))
        split["update"] = 0.25
        return next(seconds[vec]) if n_envs is None else 0.25e-3

    monkeypatch.setattr(bench, "time_ppo", fake_ppo)
    monkeypatch.setattr(bench, "shipped_residual_config", lambda env_id: None)
    out = bench.bench_ppo("hopper_envs/VerticalHop-v0", 64, repeats=2)
    assert calls == [("dummy", None), ("native", None), ("native", 64)] * 2  # in turn
    assert out["ppo dummy"] == 1000.0 and out["ppo native"] == 2000.0  # the best rounds
    assert out["ppo native/ppo dummy rounds"] == [2.0, 2.0]
    assert out["ppo native 64/ppo dummy rounds"] == [4.0, 8.0]
    assert out["ppo native 64/ppo dummy"] == 6.0  # the rounds' median
    assert out["ppo dummy update share"] == 0.25
    assert to_dummy(out, "ppo native 64") == "6.00 (4.00-8.00)"
    assert to_dummy(out, "ppo residual") == "-"


def test_bench_spread_is_the_lowest_and_highest_round_ratio():
    from hopper_envs.eval.bench import spread

    assert spread({"native 64/raw rounds": [1.62, 1.41, 1.55]}, "native 64") == "1.41-1.62"
    assert spread({"native 64": 1000.0}, "native 64") == "-"  # not timed in the rounds


def test_bench_times_the_physics_of_a_native_vector_env_within_its_steps():
    import gymnasium as gym

    from hopper_envs.eval.bench import time_vector

    venv = gym.make_vec("hopper_envs/VerticalHop-v0", num_envs=4)
    batch, physics = venv.batch, []
    seconds = time_vector(venv, 80, physics)
    assert venv.batch is batch  # the timing proxy is taken off again
    assert len(physics) == 1 and 0 < physics[0] < seconds
    venv.close()


def test_gif_recorder_writes_a_small_animated_gif(tmp_path):
    import numpy as np
    from PIL import Image

    from hopper_envs.train.policies import resolve
    from hopper_envs.eval.record import GifRecorder, GifShot
    from hopper_envs.rollout import command_grid, run_episode

    env_id = "hopper_envs/TailReorient3D-v0"  # one flight: 50 control steps
    policy = resolve(env_id, "baseline")[0]
    env = policy.make_env(render_mode="rgb_array")
    shot, never = GifRecorder(tmp_path / "shot.gif"), GifRecorder(
        tmp_path / "never.gif", shot=GifShot(duration=0.1, trigger=("no_such_key", 0.0)),
        size=(160, 120))

    def on_step(e, o, info):
        shot(e, o, info)
        never(e, o, info)

    run_episode(env, policy, env_id, 10_000, command_grid(env, 1)[0], on_step)
    for hook in (shot, never):
        hook.close(fps=env.unwrapped.metadata["render_fps"] / getattr(hook, "every", 1))
    env.close()

    # the registered shot: the whole 0.5 s flight, 5 times slower, at 20 frames per second
    with Image.open(tmp_path / "shot.gif") as gif:
        assert gif.format == "GIF" and gif.size == (320, 240) and gif.info["loop"] == 0
        assert gif.n_frames == 51 and gif.info["duration"] == 50
        frames = []
        for i in range(gif.n_frames):
            gif.seek(i)
            frames.append(np.asarray(gif.convert("RGB"), dtype=np.int16))
    assert (tmp_path / "shot.gif").stat().st_size < 400_000
    assert max(np.abs(f - frames[0]).max() for f in frames[1:]) > 0
    # a trigger that never fires: the episode's last 0.1 s (0.4, 0.45 and 0.5 s)
    with Image.open(tmp_path / "never.gif") as gif:
        assert gif.size == (160, 120) and gif.n_frames == 3


def test_eval_gif_flag_writes_one_animation_per_policy(tmp_path):
    _eval("--env", "hopper_envs/TailReorient3D-v0", "--policy", "baseline", "--policy", "zero",
          "--episodes", "1", "--gif", str(tmp_path), "--no-progress")
    written = sorted(p.name for p in tmp_path.iterdir())
    assert written == ["TailReorient3D-v0_baseline.gif", "TailReorient3D-v0_zero.gif"]
    from PIL import Image

    frames = []
    for name in written:
        with Image.open(tmp_path / name) as gif:
            assert gif.n_frames > 10 and gif.size == (320, 240)
            gif.seek(gif.n_frames - 1)
            frames.append(np.asarray(gif.convert("RGB")))
    assert not np.array_equal(*frames)  # the baseline turns the body, zero torque does not
