"""Native vector envs (``gym.make_vec`` on ``mujoco.batch``): bit-identical to N single
envs, Gymnasium's NEXT_STEP autoreset, per-sub-env faults and bad input; and the SB3
adapter's same-step reset."""

from __future__ import annotations

import collections
import copy
import dataclasses

import gymnasium as gym
import numpy as np
import pytest

import hopper_envs  # noqa: F401
from hopper_envs.envs.vector import BatchedVectorEnv, RowWriter, stack, with_rows
from hopper_envs.tasks import TASKS

NATIVE = [spec.env_id for spec in TASKS.values() if spec.vector_entry_point]
#: per env: constructor arguments that exercise more of the task (domain randomisation)
VARIANTS = {"hopper_envs/ForwardHop-v0": dict(
    leg_stiffness_scale_range=(0.8, 1.2), body_mass_scale_range=(0.9, 1.1),
    tail_mass_scale_range=(0.8, 1.2), friction_range=(0.6, 1.0), fall_penalty=300.0),
    # (its pushes and randomisation are the env's own)
    "hopper_envs/BipedWalkHZDPerturbed-v0": dict(fall_penalty=100.0)}


def _same(a, b) -> bool:
    """Equal values (numbers, strings, None or arrays), nan equal to nan."""
    a, b = np.asarray(a), np.asarray(b)
    if a.dtype.kind in "fc" and b.dtype.kind in "fc":
        return np.array_equal(a, b, equal_nan=True)
    return np.array_equal(a, b)


def _compare(env_id: str, kwargs: dict, n: int, steps: int, seed: int,
             max_episode_steps: int | None = None) -> int:
    """Step ``gym.make_vec`` and ``n`` ``gym.make`` envs on the same random actions with
    Gymnasium's NEXT_STEP autoreset done by hand; every observation, reward, flag and info
    value must be equal. Returns the number of episode ends seen."""
    make = dict(kwargs, max_episode_steps=max_episode_steps) if max_episode_steps else kwargs
    venv = gym.make_vec(env_id, num_envs=n, **make)
    assert isinstance(venv, BatchedVectorEnv)
    envs = [gym.make(env_id, **make) for _ in range(n)]
    rng = np.random.default_rng(seed)
    obs, info = venv.reset(seed=seed)
    singles = [e.reset(seed=seed + i) for i, e in enumerate(envs)]
    assert np.array_equal(obs, np.array([o for o, _ in singles]))
    for i, (_, single_info) in enumerate(singles):
        for key, value in single_info.items():
            assert _same(value, info[key][i]), (key, i)
    ends, autoreset = 0, [False] * n
    for t in range(steps):
        actions = rng.uniform(-1.2, 1.2, size=venv.action_space.shape).astype(np.float32)
        obs, reward, terminated, truncated, info = venv.step(actions)
        for i, env in enumerate(envs):
            if autoreset[i]:
                o, single_info = env.reset()
                r, te, tr = 0.0, False, False
            else:
                o, r, te, tr, single_info = env.step(actions[i])
            autoreset[i] = te or tr
            ends += autoreset[i]
            assert np.array_equal(o, obs[i]), (t, i)
            assert (r, te, tr) == (reward[i], terminated[i], truncated[i]), (t, i)
            # (a wrapper's key, such as TimeLimit.truncated, is not the env's)
            single_info = {k: v for k, v in single_info.items() if "." not in k}
            assert set(single_info) <= set(info)
            for key, value in single_info.items():
                assert _same(value, info[key][i]), (t, i, key, value, info[key][i])
    venv.close()
    return ends


@pytest.mark.parametrize("env_id", NATIVE)
def test_vector_env_is_n_single_envs_bit_for_bit(env_id):
    # short episodes (a time limit of 150 steps) so that resets, commands and the NEXT_STEP
    # autoreset come round many times within the test
    ends = _compare(env_id, {}, n=3, steps=700, seed=11, max_episode_steps=150)
    assert ends >= 3 * 4


@pytest.mark.parametrize("env_id", NATIVE)
def test_vector_env_follows_single_envs_driven_by_their_baseline(env_id):
    # the baseline's actions reach what random ones do not: FrontFlip's flips, landings and
    # hops after landing, ForwardHop's steady hopping, VerticalHop's pumped apexes
    from hopper_envs.tasks import task

    n, steps = 2, 1500
    envs = [gym.make(env_id) for _ in range(n)]
    controllers = [task(env_id).make_baseline(e.unwrapped) for e in envs]
    venv = gym.make_vec(env_id, num_envs=n)
    obs, _ = venv.reset(seed=21)
    for i, (env, controller) in enumerate(zip(envs, controllers)):
        assert np.array_equal(env.reset(seed=21 + i)[0], obs[i])
        controller.reset()
    for t in range(steps):
        actions = np.array([c.act(e.unwrapped) for e, c in zip(envs, controllers)],
                           dtype=np.float32)
        obs, reward, terminated, truncated, info = venv.step(actions)
        for i, env in enumerate(envs):
            o, r, te, tr, single_info = env.step(actions[i])
            assert np.array_equal(o, obs[i]) and r == reward[i], (t, i)
            for key, value in single_info.items():
                if "." not in key:
                    assert _same(value, info[key][i]), (t, i, key)
        if terminated.any() or truncated.any():
            break
    if env_id.endswith("FrontFlip-v0"):
        assert info["landing_state"].tolist() == ["upright"] * n  # the flips were compared
    venv.close()


@pytest.mark.parametrize("env_id", [e for e in NATIVE if e in VARIANTS])
def test_vector_env_with_domain_randomisation_is_n_single_envs(env_id):
    assert _compare(env_id, VARIANTS[env_id], n=3, steps=500, seed=12,
                    max_episode_steps=120) >= 3 * 4


def test_vector_biped_is_n_single_envs_through_frequent_pushes_and_resets_mid_push():
    # a push of 0.1 s every 0.02-0.15 s and episodes of 40 steps (0.16 s): pushes start and
    # end at most steps, and resets come in the middle of pushes
    assert _compare("hopper_envs/BipedWalkHZDPerturbed-v0",
                    dict(push_interval_range=(0.02, 0.15)), n=3, steps=300, seed=5,
                    max_episode_steps=40) >= 3 * 7


@pytest.mark.parametrize("env_id", NATIVE)
def test_vector_env_declares_next_step_autoreset_and_info_masks(env_id):
    venv = gym.make_vec(env_id, num_envs=2)
    assert venv.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    _, info = venv.reset(seed=0)
    for key in [k for k in info if not k.startswith("_")]:
        assert info[f"_{key}"].shape == (2,) and info[f"_{key}"].all()
        assert len(info[key]) == 2
    assert list(info["physics_error"]) == [None, None]
    venv.close()


def _wrapped(venv):
    """``venv`` in Gymnasium's vector wrappers, as a training script stacks them."""
    from gymnasium.wrappers import vector as vector_wrappers

    venv = vector_wrappers.RecordEpisodeStatistics(venv)
    venv = vector_wrappers.ClipAction(venv)
    venv = vector_wrappers.NormalizeObservation(venv)
    return vector_wrappers.NormalizeReward(venv)


@pytest.mark.parametrize("env_id", ["hopper_envs/ForwardHop-v0",
                                    "hopper_envs/BipedWalkHZDPerturbed-v0"])
def test_gymnasium_vector_wrappers_give_on_the_native_env_what_they_give_on_sync(env_id):
    n = 3
    native = _wrapped(gym.make_vec(env_id, num_envs=n, max_episode_steps=60))
    sync = _wrapped(gym.make_vec(env_id, num_envs=n, vectorization_mode="sync",
                                 max_episode_steps=60))
    assert isinstance(native.unwrapped, BatchedVectorEnv)
    assert not isinstance(sync.unwrapped, BatchedVectorEnv)
    rng = np.random.default_rng(7)
    obs_n, _ = native.reset(seed=3)
    obs_s, _ = sync.reset(seed=3)
    assert np.array_equal(obs_n, obs_s)
    episodes = np.zeros(n, dtype=int)  # by sub-env
    for _ in range(200):
        actions = rng.uniform(-1.5, 1.5, size=native.action_space.shape)  # ClipAction clips
        out_n, out_s = native.step(actions), sync.step(actions)
        for a, b in zip(out_n[:4], out_s[:4]):  # normalised obs and rewards, the flags
            assert np.array_equal(a, b)
        info_n, info_s = out_n[4], out_s[4]
        assert ("episode" in info_n) == ("episode" in info_s)
        if "episode" in info_n:
            assert np.array_equal(info_n["_episode"], info_s["_episode"])
            done = info_n["_episode"]
            for key in ("r", "l"):  # "t" is the wall clock
                assert np.array_equal(info_n["episode"][key][done], info_s["episode"][key][done])
            episodes += done
    assert (episodes >= 3).all()  # 200 steps: every sub-env ends 3 episodes of 60 at least
    native.close()
    sync.close()


@pytest.mark.parametrize("env_id", NATIVE)
def test_bad_actions_raise_and_change_nothing(env_id):
    venv = gym.make_vec(env_id, num_envs=2)
    obs, _ = venv.reset(seed=0)
    qpos = venv.batch.bind("qpos").copy()
    nu = venv.single_action_space.shape[0]
    bad = np.zeros((2, nu))
    bad[1, 0] = np.nan
    for actions, match in ((bad, "finite"), (np.zeros((3, nu)), "shape"),
                           ("left", "numeric"), (np.zeros(nu), "shape")):
        with pytest.raises(ValueError, match=match):
            venv.step(actions)
    assert np.array_equal(venv.batch.bind("qpos"), qpos)
    # the next good step is the first step after reset, as for a fresh vector env
    fresh = gym.make_vec(env_id, num_envs=2)
    fresh.reset(seed=0)
    a = np.full((2, nu), 0.3, dtype=np.float32)
    assert np.array_equal(venv.step(a)[0], fresh.step(a)[0])
    venv.close()
    fresh.close()


def test_constructor_and_reset_arguments_are_checked():
    env_id = NATIVE[0]
    for kwargs, match in ((dict(num_envs=0), "num_envs"), (dict(num_envs=2, nthread=0),
                                                           "nthread"),
                          (dict(num_envs=2, render_mode="human"), "render_mode"),
                          (dict(num_envs=2, max_episode_steps=0), "max_episode_steps")):
        with pytest.raises(ValueError, match=match):
            gym.make_vec(env_id, **kwargs)
    venv = gym.make_vec(env_id, num_envs=2)
    with pytest.raises(ValueError, match="seed"):
        venv.reset(seed=[1, 2, 3])
    with pytest.raises(TypeError, match="reset_mask"):  # SyncVectorEnv's type
        venv.reset(options={"reset_mask": [1, 0]})
    with pytest.raises(ValueError, match="unknown"):
        venv.reset(options={"no_such_option": 1})
    with pytest.raises(RuntimeError, match="reset"):
        venv.step(np.zeros(venv.action_space.shape))
    venv.close()


def test_a_vector_env_whose_constructor_raised_closes_quietly():
    # Gymnasium's VectorEnv.__del__ closes even an env whose __init__ raised (a bad
    # argument): its close must not fail on the sub-envs it never built
    from hopper_envs.envs.vertical_hop import VerticalHopVectorEnv

    with pytest.raises(ValueError, match="num_envs"):
        VerticalHopVectorEnv(num_envs=0)
    half_built = VerticalHopVectorEnv.__new__(VerticalHopVectorEnv)
    half_built.close()
    assert half_built.closed


#: the first task, and the perturbed biped, whose batch physics keeps copies of the batch's
#: fields between batch calls (BatchRabbitPhysics.sync)
_FAULT_ENVS = [NATIVE[0], "hopper_envs/BipedWalkHZDPerturbed-v0"]


@pytest.mark.parametrize("env_id", _FAULT_ENVS)
@pytest.mark.parametrize("looped", [False, True])
def test_a_diverged_sub_env_reports_physics_error_and_ends_alone(looped, env_id):
    venv = gym.make_vec(env_id, num_envs=3, looped=looped)
    venv.reset(seed=0)
    actions = np.zeros(venv.action_space.shape, dtype=np.float32)
    obs0, *_ = venv.step(actions)
    venv.batch.bind("qvel")[1, :] = 1e30  # beyond mjMAXVAL: MuJoCo resets the simulation
    obs, reward, terminated, truncated, info = venv.step(actions)
    assert list(terminated) == [False, True, False]
    assert info["physics_error"][0] is None and info["physics_error"][2] is None
    assert "diverged" in info["physics_error"][1]
    assert np.array_equal(obs[1], obs0[1])  # the last good observation, as the single env
    obs, reward, terminated, truncated, info = venv.step(actions)  # NEXT_STEP: reset
    assert reward[1] == 0.0 and not terminated[1] and info["physics_error"][1] is None
    venv.close()


@pytest.mark.parametrize("env_id", _FAULT_ENVS)
def test_reset_mask_resets_only_those_sub_envs(env_id):
    venv = gym.make_vec(env_id, num_envs=3)
    venv.reset(seed=0)
    a = np.full(venv.action_space.shape, 0.5, dtype=np.float32)
    for _ in range(20):
        obs, *_ = venv.step(a)
    again, _ = venv.reset(options={"reset_mask": np.array([False, True, False])})
    assert np.array_equal(again[[0, 2]], obs[[0, 2]])
    assert not np.array_equal(again[1], obs[1])
    assert venv.batch.bind("time")[1] == 0.0 and venv.batch.bind("time")[0] > 0.0
    venv.close()


@dataclasses.dataclass
class _Tracker:
    phase: str = "flight"
    count: int = 0
    apex: float = float("nan")


def test_a_row_writer_sets_rows_of_copies_and_keeps_the_structure():
    """``RowWriter`` (the task state's rows at a reset): dicts, named tuples, dataclasses
    (with an attribute that is not a field) and string, int, float and vector leaves; the
    rows named take the single-env values, the others and the input stay as they were."""
    pair = collections.namedtuple("pair", "x v")
    singles = [{"command": {"speed": 0.1 * i}, "hops": _Tracker(count=i),
                "state": pair(float(i), np.array([i, -i], dtype=float))} for i in range(4)]
    for t in (s["hops"] for s in singles):
        t.extra = "kept"
    stacked = stack(singles)
    before = copy.deepcopy(stacked)
    fresh = [{"command": {"speed": 9.0}, "hops": _Tracker(phase="thrust", count=7, apex=0.5),
              "state": pair(-1.0, np.array([5.0, 6.0]))}] * 2
    out = RowWriter(stacked)(stacked, [1, 3], fresh)
    assert out["hops"].extra == "kept" and isinstance(out["state"], pair)
    assert out["command"]["speed"].tolist() == [0.0, 9.0, 0.2, 9.0]
    assert out["hops"].phase.tolist() == ["flight", "thrust", "flight", "thrust"]
    assert out["hops"].count.tolist() == [0, 7, 2, 7] and out["hops"].count.dtype == int
    assert _same(out["hops"].apex, [np.nan, 0.5, np.nan, 0.5])
    assert out["state"].v.tolist() == [[0, 0], [5, 6], [2, -2], [5, 6]]
    # the input is unchanged: its arrays were copied, not written
    assert _same(stacked["command"]["speed"], before["command"]["speed"])
    assert stacked["hops"].count.tolist() == [0, 1, 2, 3]
    assert stacked["state"].v.tolist() == before["state"].v.tolist()
    assert out["state"].v is not stacked["state"].v
    assert with_rows(stacked, [1, 3], fresh)["hops"].count.tolist() == [0, 7, 2, 7]


def test_sb3_adapter_resets_in_the_same_step_with_the_terminal_observation():
    pytest.importorskip("stable_baselines3")
    from hopper_envs.train.vec_env import NativeVecEnv

    env_id = NATIVE[0]
    venv = NativeVecEnv(gym.make_vec(env_id, num_envs=2, max_episode_steps=5),
                        info_keys=["reward_alive"])
    venv.seed(7)
    first = venv.reset()
    single = gym.make(env_id, max_episode_steps=5)
    assert np.array_equal(first[1], single.reset(seed=8)[0])
    a = np.zeros((2,) + venv.action_space.shape, dtype=np.float32)
    total = 0.0
    for t in range(5):
        obs, rewards, dones, infos = venv.step(a)
        last, r, *_ = single.step(a[1])
        total += r
        assert "reward_alive" in infos[0]
    assert dones.all() and all(i["TimeLimit.truncated"] for i in infos)
    assert [i["episode"]["l"] for i in infos] == [5, 5]
    assert infos[1]["episode"]["r"] == pytest.approx(total)
    assert np.array_equal(infos[1]["terminal_observation"], last)
    assert np.array_equal(obs[1], single.reset()[0])  # already the next episode's first
    venv.close()


@pytest.mark.parametrize("residual", [False, True])
def test_training_on_native_and_dummy_gives_the_same_policy(tmp_path, residual):
    # the same seeds give the same episodes on either vector env, so PPO learns the same
    # weights, bit for bit (one thread: torch's own reductions are then deterministic)
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO

    from hopper_envs.train.train import main

    weights = []
    for vec in ("native", "dummy"):
        argv = ["--env", NATIVE[1], "--algo", "ppo", "--log-dir", str(tmp_path),
                "--run-name", f"{vec}{residual}", "--timesteps", "256", "--n-envs", "2",
                "--vec", vec, "--eval-freq", "100000", "--no-progress-bar"]
        run = main(argv + (["--residual"] if residual else []))
        policy = PPO.load(run / "final" / "model.zip", device="cpu").policy
        weights.append([p.detach().numpy().copy() for p in policy.parameters()])
    assert all(np.array_equal(a, b) for a, b in zip(*weights))


#: the baselines that act on a batch view's arrays (every task's)
ON_ARRAYS = ("hopper_envs/VerticalHop-v0", "hopper_envs/ForwardHop-v0",
             "hopper_envs/FrontFlip-v0", "hopper_envs/TailReorient3D-v0",
             "hopper_envs/BipedWalkHZDPerturbed-v0")


@pytest.mark.parametrize("env_id, looped", [*((e, False) for e in ON_ARRAYS),
                                            ("hopper_envs/TailReorient3D-v0", True)])
def test_residual_vector_env_is_n_residual_envs_bit_for_bit(env_id, looped):
    # on the batch's arrays (one BatchController), and on a looped batch with one
    # controller per sub-env's single env (the way for a baseline that does not act on
    # arrays)
    from hopper_envs.baselines import make_baseline
    from hopper_envs.baselines.residual import BaselineResidual, make_residual_vector
    from hopper_envs.wrappers import ResidualVectorWrapper

    n, kwargs = 3, dict(VARIANTS.get(env_id, {}), max_episode_steps=120)
    if looped:
        inner = gym.make_vec(env_id, num_envs=n, looped=True, **kwargs)
        venv = ResidualVectorWrapper(
            inner, [make_baseline(env_id, e) for e in inner.unwrapped.envs], 0.3)
    else:
        venv = make_residual_vector(env_id, n, 0.3, **kwargs)
    assert venv.batched == (not looped)
    envs = [BaselineResidual(gym.make(env_id, **kwargs), 0.3) for _ in range(n)]
    obs, _ = venv.reset(seed=5)
    assert np.array_equal(obs, np.array([e.reset(seed=5 + i)[0]
                                         for i, e in enumerate(envs)]))
    rng = np.random.default_rng(1)
    autoreset, ends = [False] * n, 0
    for t in range(400):
        a = rng.uniform(-1, 1, venv.action_space.shape).astype(np.float32)
        obs, reward, terminated, truncated, info = venv.step(a)
        for i, env in enumerate(envs):
            if autoreset[i]:
                o, r, autoreset[i] = env.reset()[0], 0.0, False
                assert not info["action_total"][i].any()
            else:
                o, r, te, tr, single = env.step(a[i])
                autoreset[i] = te or tr
                ends += autoreset[i]
                assert np.array_equal(single["action_baseline"],
                                      info["action_baseline"][i]), (t, i)
                assert np.array_equal(single["action_total"], info["action_total"][i])
            assert np.array_equal(o, obs[i]) and r == reward[i], (env_id, t, i)
    assert ends >= n * 3
    venv.close()


def test_residual_vector_wrapper_refuses_a_mismatched_baseline():
    from hopper_envs.baselines.batch import BatchController
    from hopper_envs.baselines.energy_pumping import EnergyPumpingController
    from hopper_envs.wrappers import ResidualVectorWrapper

    with pytest.raises(ValueError, match="looped"):
        ResidualVectorWrapper(gym.make_vec(NATIVE[0], num_envs=1), [None], 0.3)
    looped = gym.make_vec("hopper_envs/VerticalHop-v0", num_envs=2, looped=True)
    batch = BatchController(EnergyPumpingController(looped.unwrapped.envs[0]), 2)
    with pytest.raises(ValueError, match="arrays"):
        ResidualVectorWrapper(looped, batch, 0.3)
    on_arrays = gym.make_vec("hopper_envs/VerticalHop-v0", num_envs=3)
    with pytest.raises(ValueError, match="2 rows for 3 sub-envs"):
        ResidualVectorWrapper(on_arrays, batch, 0.3)

    class SingleOnly:  # a controller without batch_state/set_batch_state
        def reset(self):
            pass

        def act(self, env):
            return np.zeros(3, dtype=np.float32)

    with pytest.raises(ValueError, match="does not act on batches"):
        BatchController(SingleOnly(), 2)


@pytest.mark.parametrize("gains", [{}, {"armed_flight": False, "thrust_only": False}])
def test_the_flip_baseline_over_a_batch_is_one_controller_per_episode(gains):
    # FlipController's state machine on the batch view's arrays, against one controller
    # per sub-env built on its freshly reset env (as python -m eval builds it), through
    # every state of the flip: the sub-envs' flips fall on different steps, so each step
    # mixes states, and the state each row did not act in keeps its own hopper's pump;
    # also with the branches that the default gains skip (a plain hop before the flip
    # stance, the flip torque through the whole stance)
    from hopper_envs.baselines.batch import BatchController
    from hopper_envs.baselines.flip import STATE_NAMES, FlipController, FlipGains

    env_id, n, seeds = "hopper_envs/FrontFlip-v0", 3, [40, 41, 42]
    venv = gym.make_vec(env_id, num_envs=n)
    venv.reset(seed=seeds[0])
    envs = [gym.make(env_id) for _ in range(n)]
    for env, seed in zip(envs, seeds):
        env.reset(seed=seed)
    singles = [FlipController(env.unwrapped, FlipGains(**gains)) for env in envs]
    batch = BatchController(FlipController(venv.unwrapped.envs[0], FlipGains(**gains)), n)
    seen, mixed, running = set(), 0, [True] * n  # (a sub-env that fell autoresets)
    for t in range(2200):
        actions = batch.act(venv.unwrapped.view)
        states = batch.controller.state
        for i, (env, controller) in enumerate(zip(envs, singles)):
            if running[i]:
                assert np.array_equal(actions[i], controller.act(env.unwrapped)), (t, i)
                assert states[i] == controller.state, (t, i)
                seen.add(STATE_NAMES[states[i]])
                _, _, terminated, _, _ = env.step(actions[i])
                running[i] = not terminated
        mixed += len(set(states[running].tolist())) > 1
        venv.step(actions)
    assert seen == set(STATE_NAMES) and mixed > 30
    if not gains:  # the default gains flip, land and hop on in every sub-env
        assert running == [True] * n
        assert [e.unwrapped.flip.success for e in envs] == [True] * n
    venv.close()


def test_a_batched_baseline_is_looped_where_randomisation_changes_its_constants():
    # the Raibert controller reads the model's masses and stiffness, built per episode on
    # its env: under domain randomisation the batch's one controller would not be each
    # episode's, so the batch is looped; the HZD controller reads none and stays on arrays
    from hopper_envs.train.policies import BaselinePolicy

    hop = BaselinePolicy("hopper_envs/ForwardHop-v0")
    assert not hop.make_vector_env(2).unwrapped.looped
    assert hop.make_vector_env(2, **VARIANTS["hopper_envs/ForwardHop-v0"]).unwrapped.looped
    biped = BaselinePolicy("hopper_envs/BipedWalkHZDPerturbed-v0")
    venv = biped.make_vector_env(2)
    assert venv.unwrapped._per_env_models and not venv.unwrapped.looped


@pytest.mark.parametrize("env_id, spec", [
    ("hopper_envs/ForwardHop-v0", "shipped"), ("hopper_envs/FrontFlip-v0", "shipped"),
    ("hopper_envs/BipedWalkHZDPerturbed-v0", "shipped"),
    ("hopper_envs/VerticalHop-v0", "baseline"), ("hopper_envs/TailReorient3D-v0", "random"),
    ("hopper_envs/TailReorient3D-v0", "baseline"),
    ("hopper_envs/BipedWalkHZDPerturbed-v0", "baseline"), ("hopper_envs/ForwardHop-v0", "baseline"),
])
def test_batched_episodes_are_the_sequential_ones(env_id, spec):
    # python -m eval's batched episodes (batched inference, finished sub-envs stopped)
    # against run_episode one by one: the same records, to the last bit
    pytest.importorskip("stable_baselines3")
    from hopper_envs.rollout import command_grid, run_episode, run_episodes
    from hopper_envs.train.policies import resolve

    n, limit = 3, 700
    # a policy shipped with several training seeds: each seed's model
    for policy in [m for p in resolve(env_id, spec) for m in getattr(p, "members", [p])]:
        env = policy.make_env(max_episode_steps=limit)
        grid = command_grid(env, n)
        seeds = [10_000 + i for i in range(n)]
        one_by_one = [run_episode(env, policy, env_id, s, o) for s, o in zip(seeds, grid)]
        venv = policy.make_vector_env(n, max_episode_steps=limit)
        if spec == "baseline":  # on the batch's arrays where the baseline acts on them
            assert venv.unwrapped.looped == (env_id not in ON_ARRAYS)
        batched = run_episodes(venv, policy, env_id, seeds, grid)
        assert [e.record() for e in batched] == [e.record() for e in one_by_one]
        assert all(np.array_equal(a, b) for x, y in zip(batched, one_by_one)
                   for a, b in zip(x.observations, y.observations))
        venv.close()


def test_an_inactive_sub_env_stands_still():
    venv = gym.make_vec(NATIVE[0], num_envs=2)
    venv.reset(seed=0)
    a = np.full(venv.action_space.shape, 0.4, dtype=np.float32)
    obs, *_ = venv.step(a)
    venv.unwrapped.set_active(np.array([True, False]))
    time = venv.batch.bind("time").copy()
    again, reward, terminated, truncated, _ = venv.step(a)
    assert np.array_equal(again[1], obs[1]) and reward[1] == 0.0
    assert venv.batch.bind("time")[1] == time[1] and venv.batch.bind("time")[0] > time[0]
    with pytest.raises(ValueError, match="mask"):
        venv.unwrapped.set_active([True])
    venv.close()
