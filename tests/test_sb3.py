"""``hopper_envs.train.sb3.build_model``: the model every run (and the benchmark's training
figures) trains. PPO's Adam runs torch's multi-tensor (``foreach``) kernels with SB3's
``eps=1e-5``, and learns the same weights, bit for bit, as SB3's default for-loop Adam."""

import pytest

pytest.importorskip("stable_baselines3")
import torch  # noqa: E402
from stable_baselines3 import PPO, SAC  # noqa: E402

from hopper_envs.train.envs import EnvRecipe  # noqa: E402
from hopper_envs.train.recipe import algo_arguments, load_hyperparams, policy_arguments  # noqa: E402
from hopper_envs.train.sb3 import PPO_OPTIMIZER, build_model  # noqa: E402
from hopper_envs.train.vec_env import make_venv  # noqa: E402

ENV = "hopper_envs/ForwardHop-v0"


def _trained(foreach: bool, residual: bool = False):
    config = {**load_hyperparams("ppo", ENV, residual), "n_envs": 4, "n_steps": 64,
              "batch_size": 64, "n_epochs": 2}
    venv = make_venv("native", EnvRecipe.from_config(ENV, config, residual), 4, seed=3)
    model = build_model(PPO, config, venv, 3, policy_arguments(config, ENV),
                        algo_arguments(config), foreach=foreach)
    model.learn(total_timesteps=2 * 4 * 64)
    venv.close()
    return model


@pytest.mark.parametrize("residual", [False, True])
def test_foreach_adam_learns_the_same_weights_as_the_for_loop(residual):
    fast, plain = _trained(True, residual), _trained(False, residual)
    groups = fast.policy.optimizer.param_groups
    assert groups[0]["foreach"] is True and groups[0]["eps"] == 1e-5
    assert plain.policy.optimizer.param_groups[0]["foreach"] in (None, False)
    assert plain.policy.optimizer.param_groups[0]["eps"] == 1e-5
    state_fast, state_plain = fast.policy.state_dict(), plain.policy.state_dict()
    assert state_fast.keys() == state_plain.keys()
    changed = [k for k in state_fast if not torch.equal(state_fast[k], state_plain[k])]
    assert not changed, changed
    # and training moved them: the comparison is not of two untrained policies
    untrained = _untrained()
    assert any(not torch.equal(state_fast[k], untrained[k]) for k in state_fast)


def _untrained():
    config = {**load_hyperparams("ppo", ENV), "n_envs": 4, "n_steps": 64, "batch_size": 64}
    venv = make_venv("native", EnvRecipe.from_config(ENV, config, False), 4, seed=3)
    model = build_model(PPO, config, venv, 3, policy_arguments(config, ENV),
                        algo_arguments(config))
    venv.close()
    return model.policy.state_dict()


def test_a_recipe_of_its_own_optimizer_and_sac_keep_theirs():
    config = {**load_hyperparams("ppo", ENV), "n_envs": 2, "n_steps": 64, "batch_size": 64}
    venv = make_venv("dummy", EnvRecipe.from_config(ENV, config, False), 2, seed=0)
    own = build_model(PPO, config, venv, 0, {"optimizer_kwargs": {"eps": 1e-7}},
                      algo_arguments(config))
    assert own.policy.optimizer.param_groups[0]["eps"] == 1e-7
    assert own.policy.optimizer.param_groups[0]["foreach"] in (None, False)
    assert PPO_OPTIMIZER == {"eps": 1e-5, "foreach": True}
    sac_config = {**load_hyperparams("sac", ENV), "learning_starts": 10}
    sac = build_model(SAC, sac_config, venv, 0, policy_arguments(sac_config, ENV),
                      algo_arguments(sac_config))
    assert sac.policy.actor.optimizer.param_groups[0]["foreach"] in (None, False)
    venv.close()
