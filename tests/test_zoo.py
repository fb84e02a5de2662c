"""rl-baselines3-zoo trains every env from train/hyperparams: from scratch (<algo>.yml) and as
a residual on the env's baseline (<algo>_residual.py), read and preprocessed by zoo itself."""

import inspect
import subprocess
import sys
from argparse import Namespace
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import hopper_envs
from hopper_envs.baselines import make_baseline
from hopper_envs.baselines.residual import BaselineResidual
from hopper_envs.envs.vertical_hop import VerticalHopEnv
from hopper_envs.tasks import task

#: where Gymnasium's TimeLimit wrapper is looked up: importing rl_zoo3 puts its own
#: PatchedTimeLimit (rl_zoo3/gym_patches.py, which adds an info key) there, for the whole
#: process; these tests keep it, the rest of the suite in the same worker gets Gymnasium's
_TIME_LIMIT_HOMES = (gym.wrappers, gym.wrappers.common, gym.envs.registration)


def _time_limits() -> dict:
    return {home: getattr(home, "TimeLimit", None) for home in _TIME_LIMIT_HOMES}


def _set_time_limits(classes: dict) -> None:
    for home, cls in classes.items():
        if cls is None:
            if hasattr(home, "TimeLimit"):
                delattr(home, "TimeLimit")
        else:
            home.TimeLimit = cls


_GYMNASIUM_TIME_LIMIT = _time_limits()
pytest.importorskip("rl_zoo3")
from rl_zoo3.exp_manager import ExperimentManager  # noqa: E402
from rl_zoo3.utils import (  # noqa: E402
    ALGOS, create_test_env, get_saved_hyperparams, get_wrapper_class)

_ZOO_TIME_LIMIT = _time_limits()
_set_time_limits(_GYMNASIUM_TIME_LIMIT)


@pytest.fixture(autouse=True)
def _zoo_time_limit():
    """Each test here runs with rl_zoo3's patch, as zoo itself runs."""
    _set_time_limits(_ZOO_TIME_LIMIT)
    yield
    _set_time_limits(_GYMNASIUM_TIME_LIMIT)


from hopper_envs.wrappers import ActionRepeat  # noqa: E402
from hopper_envs.train import zoo  # noqa: E402
from hopper_envs.train.callbacks import CriticWarmup, ZeroResidualInit  # noqa: E402
from hopper_envs.train.recipe import load_hyperparams  # noqa: E402
from hopper_envs.train.zoo import (ACTION_REPEAT_WRAPPER, RESIDUAL_WRAPPER, TRAINING_KEYS,  # noqa: E402
                       WARMUP_CALLBACK, ZERO_INIT_CALLBACK)

ROOT = Path(__file__).resolve().parents[1]
CONFIG = {"scratch": "hopper_envs/train/hyperparams/{algo}.yml",
          "residual": "hopper_envs/train/hyperparams/{algo}_residual.py"}
ENV = "hopper_envs/VerticalHop-v0"
STEPS = 40  # env steps of the wrapper checks


def _zoo(algo: str, env_id: str, variant: str, log_folder: Path, capsys):
    """Zoo's experiment manager and the block it reads for ``env_id`` from the variant's file."""
    manager = ExperimentManager(Namespace(), algo, env_id, str(log_folder),
                                config=str(ROOT / CONFIG[variant].format(algo=algo)))
    block, _ = manager.read_hyperparameters()
    assert "Using 'default' hyperparameters" not in capsys.readouterr().out  # the env's own
    return manager, block


def _random_action(env: gym.Env, rng: np.random.Generator) -> np.ndarray:
    return rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)


def _wrapped(block: dict, env_id: str, scale: float | None = None) -> gym.Env:
    """``gym.make`` the env and apply the block's ``env_wrapper`` (with ``scale`` if given)."""
    if scale is not None:
        block = {**block, "env_wrapper": [{RESIDUAL_WRAPPER: {"scale": scale}}]}
    wrapper = get_wrapper_class(block)
    assert wrapper is not None
    return wrapper(gym.make(env_id, **(block.get("env_kwargs") or {})))


@pytest.mark.parametrize("variant", ["scratch", "residual"])
@pytest.mark.parametrize("algo", ["ppo", "sac"])
@pytest.mark.parametrize("env_id", hopper_envs.ENV_IDS)
def test_zoo_passes_the_algorithm_only_its_arguments(env_id, algo, variant, tmp_path, capsys):
    manager, block = _zoo(algo, env_id, variant, tmp_path, capsys)
    # zoo's own preprocessing (rl_zoo3 2.9 ExperimentManager.setup_experiment) pops its keys
    # (n_envs, n_timesteps, normalize, env_kwargs, env_wrapper, callback, frame_stack,
    # noise_*, ...); everything left goes to ALGOS[algo](env=, tensorboard_log=, seed=,
    # verbose=, device=, **left), so it must be the constructor's other arguments
    left, env_wrapper, _, _ = manager._preprocess_hyperparams(dict(block))
    env = gym.make(env_id)
    left = manager._preprocess_action_noise(left, {}, env)
    env.close()
    accepted = set(inspect.signature(ALGOS[algo].__init__).parameters) - {
        "self", "env", "tensorboard_log", "seed", "verbose", "device"}
    assert set(left) <= accepted, f"not {algo}'s arguments: {sorted(set(left) - accepted)}"
    assert (env_wrapper is not None) == (variant == "residual")

    if variant == "residual":
        # the scale zoo applies is the one python -m train records, both from the yml, and
        # the recipe's own keys reach zoo as its wrappers and callbacks
        config = load_hyperparams(algo, env_id, residual=True)
        scale, repeat = config["residual_scale"], config.get("action_repeat", 1)
        assert block["env_wrapper"] == [{RESIDUAL_WRAPPER: {"scale": scale}}] + (
            [{ACTION_REPEAT_WRAPPER: {"repeat": repeat}}] if repeat > 1 else [])
        callbacks = ([ZERO_INIT_CALLBACK] if config.get("residual_zero_init") else []) + (
            [{WARMUP_CALLBACK: {"steps": config["residual_warmup_steps"], "scale": scale}}]
            if config.get("residual_warmup_steps") else [])
        assert block.get("callback", []) == callbacks
        assert {k: v for k, v in block.items() if k not in ("env_wrapper", "callback")} == \
            {k: v for k, v in config.items() if k not in ("residual_scale", *TRAINING_KEYS)}
    else:
        assert block == load_hyperparams(algo, env_id)


@pytest.mark.parametrize("algo", ["ppo", "sac"])
@pytest.mark.parametrize("env_id", [e for e in hopper_envs.ENV_IDS
                                    if hopper_envs.TASKS[e].baseline])
def test_zoo_residual_wrapper_steps_and_is_the_baseline_at_scale_zero(env_id, algo, tmp_path,
                                                                     capsys):
    _, block = _zoo(algo, env_id, "residual", tmp_path, capsys)
    env = _wrapped(block, env_id)
    config = load_hyperparams(algo, env_id, residual=True)
    if config.get("action_repeat", 1) > 1:  # (outside the residual, as python -m train has it)
        assert isinstance(env, ActionRepeat) and env.repeat == config["action_repeat"]
        env = env.env
    assert isinstance(env, BaselineResidual)
    assert env.scale == config["residual_scale"] > 0
    rng = np.random.default_rng(0)
    obs, _ = env.reset(seed=0)
    for _ in range(STEPS):
        obs, reward, terminated, truncated, info = env.step(_random_action(env, rng))
        assert env.observation_space.contains(obs) and np.isfinite(reward)
        assert np.all(np.abs(info["action_total"]) <= 1)
        if terminated or truncated:
            break
    env.close()

    # scale 0: the wrapped env applies exactly the baseline's actions on a twin env
    env = _wrapped(block, env_id, scale=0.0)
    twin = gym.make(env_id, **(block.get("env_kwargs") or {}))
    controller = make_baseline(env_id, twin.unwrapped)
    obs, _ = env.reset(seed=1)
    twin_obs, _ = twin.reset(seed=1)
    controller.reset()
    for _ in range(STEPS):
        action = controller.act(twin.unwrapped)
        obs, reward, terminated, truncated, info = env.step(_random_action(env, rng))
        twin_obs, twin_reward, *_ = twin.step(action)
        np.testing.assert_array_equal(info["action_total"], action)
        np.testing.assert_array_equal(obs, twin_obs)
        assert reward == twin_reward
        if terminated or truncated:
            break
    env.close()
    twin.close()


def test_residual_table_gives_every_env_a_scale_and_its_overrides(monkeypatch):
    for algo in ("ppo", "sac"):
        table = zoo.read_table(algo)
        assert set(table["residual"]) == set(zoo.env_ids(table)) == set(hopper_envs.ENV_IDS)
        with pytest.raises(SystemExit, match="no entry"):
            load_hyperparams(algo, "residual")
    table = {ENV: {"gamma": 0.99, "n_steps": 8}, "residual": {ENV: {"scale": 0.1, "gamma": 0.9}}}
    assert zoo.residual_block(table, ENV) == ({"gamma": 0.9, "n_steps": 8}, 0.1)
    monkeypatch.setattr(zoo, "read_table", lambda algo: table)
    assert zoo.zoo_hyperparams("ppo") == {ENV: {
        "gamma": 0.9, "n_steps": 8, "env_wrapper": [{RESIDUAL_WRAPPER: {"scale": 0.1}}]}}
    assert load_hyperparams("ppo", ENV, residual=True) == {
        "gamma": 0.9, "n_steps": 8, "residual_scale": 0.1}
    del table["residual"][ENV]
    with pytest.raises(SystemExit, match="--residual: .*no residual scale"):
        load_hyperparams("ppo", ENV, residual=True)


def test_residual_table_holds_every_shipped_residuals_recipe():
    """``python -m train --residual`` (and zoo's residual config) trains the shipped
    residual's recipe: each shipped seed's ``config.yml`` is the table's config. (The
    algorithm's own residuals, ``ppo_residual`` and ``sac_residual``; ``dagger_residual``
    is fitted to a corrector first, ``--imitate``, and its ``command.txt`` is its recipe:
    ``test_a_dagger_residual_is_its_commands_recipe``.)"""
    import yaml

    configs = sorted(p for algo in ("ppo", "sac") for p in
                     ROOT.glob(f"hopper_envs/eval/policies/*/{algo}_residual/seed_*/config.yml"))
    assert configs
    for path in configs:
        env, algo = path.parts[-4], path.parts[-3].split("_")[0]
        assert yaml.safe_load(path.read_text()) == \
            load_hyperparams(algo, f"hopper_envs/{env}", residual=True), path


def test_a_dagger_residual_is_its_commands_recipe():
    """Each shipped ``dagger_residual`` seed was trained by ``--residual --imitate`` with
    the residual table's recipe plus the ``imitate`` settings and the
    ``drop_observations`` of its command, and its policy leaves those fields out."""
    import yaml
    from stable_baselines3 import PPO

    from hopper_envs._legacy import legacy_module_names
    from hopper_envs.train.features import ObservationSubset

    folders = sorted(ROOT.glob("hopper_envs/eval/policies/*/dagger_residual/seed_*"))
    for folder in folders:
        env = folder.parts[-3]
        command = (folder / "command.txt").read_text()
        assert "--residual" in command and "--imitate" in command, folder
        config = yaml.safe_load((folder / "config.yml").read_text())
        assert config.pop("imitate")["rounds"] >= 1
        dropped = config.pop("drop_observations", None)
        with legacy_module_names():
            extractor = PPO.load(folder / "model.zip", device="cpu").policy.pi_features_extractor
        if dropped is None:
            assert not isinstance(extractor, ObservationSubset), folder
        else:
            assert f"drop_observations=[{', '.join(dropped)}]" in command, folder
            layout = task(f"hopper_envs/{env}").observation_layout
            assert extractor.drop == layout.indices(*dropped), folder
        block = load_hyperparams("ppo", f"hopper_envs/{env}", residual=True)
        assert config.pop("n_timesteps") >= 1 and block.pop("n_timesteps")
        assert config == block, folder


def test_recipe_keys_reach_zoo_as_its_wrappers_and_callbacks(monkeypatch):
    recipe = {"scale": 0.2, "gamma": 0.9, "action_repeat": 10, "residual_zero_init": True,
              "residual_warmup_steps": 64}
    table = {ENV: {"gamma": 0.99, "n_steps": 8, "env_wrapper": "gymnasium.wrappers.ClipAction",
                   "callback": "rl_zoo3.callbacks.RawStatisticsCallback"},
             "residual": {ENV: recipe}}
    monkeypatch.setattr(zoo, "read_table", lambda algo: table)
    block = zoo.zoo_hyperparams("ppo")[ENV]
    assert block == {
        "gamma": 0.9, "n_steps": 8,
        "env_wrapper": [{RESIDUAL_WRAPPER: {"scale": 0.2}},
                        {ACTION_REPEAT_WRAPPER: {"repeat": 10}},
                        "gymnasium.wrappers.ClipAction"],
        "callback": ["rl_zoo3.callbacks.RawStatisticsCallback", ZERO_INIT_CALLBACK,
                     {WARMUP_CALLBACK: {"steps": 64, "scale": 0.2}}]}
    # a repeat of 1 and no zero-init or warm-up: the residual wrapper alone, no callback
    table["residual"][ENV] = {"scale": 0.2, "action_repeat": 1, "residual_zero_init": False,
                              "residual_warmup_steps": 0}
    del table[ENV]["callback"], table[ENV]["env_wrapper"]
    assert zoo.zoo_hyperparams("ppo")[ENV] == {
        "gamma": 0.99, "n_steps": 8, "env_wrapper": [{RESIDUAL_WRAPPER: {"scale": 0.2}}]}


def test_zoo_callbacks_zero_the_residual_and_warm_the_critic_up():
    """The callbacks zoo builds from a recipe (rl_zoo3's own ``get_callback_list``) start
    the residual at 0 and hold it there, with the env at scale 0, through the warm-up."""
    from rl_zoo3.utils import get_callback_list
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv

    callbacks = get_callback_list({"callback": [
        ZERO_INIT_CALLBACK, {WARMUP_CALLBACK: {"steps": 10_000, "scale": 0.3}}]})
    assert [type(c) for c in callbacks] == [ZeroResidualInit, CriticWarmup]
    venv = DummyVecEnv([lambda: BaselineResidual(gym.make(ENV), scale=0.3)])
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=32, n_epochs=2, seed=0,
                device="cpu")
    assert model.policy.action_net.weight.abs().sum() > 0
    model.learn(128, callback=callbacks)
    assert model.policy.action_net.weight.abs().sum() == 0  # zeroed, then held
    assert model.policy.action_net.bias.abs().sum() == 0
    assert venv.get_attr("scale") == [0.0]  # the baseline alone while the critic warms up
    venv.close()


def test_baseline_residual_refuses_an_env_it_has_no_baseline_for():
    with pytest.raises(ValueError, match="env=.*no spec id"):
        BaselineResidual(VerticalHopEnv(), scale=0.3)
    with pytest.raises(ValueError, match="env=.*'Pendulum-v1' has no baseline"):
        BaselineResidual(gym.make("Pendulum-v1"), scale=0.3)
    with pytest.raises(ValueError, match="scale must be"):
        BaselineResidual(gym.make(ENV), scale=-0.1)


@pytest.mark.parametrize("algo, variant, steps, env_id", [
    ("ppo", "residual", 2048, ENV), ("sac", "scratch", 1500, ENV),
    # the shipped recipe: 50 Hz, zero-init and warm-up (one rollout of 4 x 512 agent steps)
    ("ppo", "residual", 2048, "hopper_envs/ForwardHop-v0")])
def test_zoo_trains_saves_and_loads(tmp_path, algo, variant, steps, env_id):
    """``python -m rl_zoo3.train`` as the README runs it (SAC: past learning_starts)."""
    config = CONFIG[variant].format(algo=algo)
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", algo, "--env", env_id,
           "--gym-packages", "hopper_envs", "-conf", config, "-n", str(steps),
           "-f", str(tmp_path), "--eval-freq", "-1", "--seed", "0", "--device", "cpu",
           "--num-threads", "1"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert done.returncode == 0, done.stderr[-3000:]
    name = env_id.replace("/", "-")
    run = tmp_path / algo / f"{name}_1"
    assert f"Saving to {run}" in done.stdout

    # load as rl_zoo3.enjoy does: the saved config rebuilds the (wrapped, normalised) env
    model = ALGOS[algo].load(run / f"{name}.zip", device="cpu")
    assert model.num_timesteps >= steps
    if load_hyperparams(algo, env_id, variant == "residual").get("residual_warmup_steps"):
        # inside the warm-up: the zero-initialised residual is held at exactly 0
        assert not model.policy.action_net.weight.any() and not model.policy.action_net.bias.any()
    hyperparams, stats_path = get_saved_hyperparams(str(run / name), test_mode=True)
    assert hyperparams["normalize"] and (Path(stats_path) / "vecnormalize.pkl").is_file()
    venv = create_test_env(env_id, stats_path=stats_path, seed=0, should_render=False,
                           hyperparams=hyperparams)
    assert venv.env_is_wrapped(BaselineResidual)[0] == (variant == "residual")
    obs = venv.reset()
    for _ in range(10):
        action, _ = model.predict(obs, deterministic=True)
        assert action.shape == (1, *venv.action_space.shape)
        obs, *_ = venv.step(action)
    assert np.isfinite(obs).all()
    venv.close()
