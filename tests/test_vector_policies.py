"""What runs on the native vector envs: SB3's adapter (same-step resets) and training
(the same policy on native and dummy vector envs), the residual vector env (N residual envs
bit for bit), baselines acting on a whole batch, and batched evaluation (the sequential
episodes)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from test_vector import NATIVE, VARIANTS  # (the vector envs, and their randomised variants)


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

    from hopper_envs.train.cli import main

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
    assert venv.unwrapped.per_env_models and not venv.unwrapped.looped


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
