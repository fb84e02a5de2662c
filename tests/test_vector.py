"""Native vector envs (``gym.make_vec`` on ``mujoco.batch``): bit-identical to N single
envs, Gymnasium's NEXT_STEP autoreset, per-sub-env faults and bad input. What runs on them
(SB3's adapter and training, residuals, baselines over a batch, batched evaluation) is in
``tests/test_vector_policies.py``."""

from __future__ import annotations

import collections
import copy
import dataclasses

import gymnasium as gym
import numpy as np
import pytest

import hopper_envs  # noqa: F401
from hopper_envs.envs.batch_state import RowWriter, stack, with_rows
from hopper_envs.envs.vector import BatchedVectorEnv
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
