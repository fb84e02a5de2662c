# PPO hyperparameters keyed by env id, in rl-baselines3-zoo's format: an env block holds only
# zoo's keys (policy, n_envs, n_timesteps, normalize, policy_kwargs, env_kwargs, ...) and
# PPO's constructor arguments; `policy_kwargs` and `normalize` are Python expressions of
# dict(...) as in rl-zoo.
#
# `residual:` (env id -> mapping) holds the residual variant on the env's analytic baseline:
# `scale` is the residual scale (required), and any other key replaces the env block's key
# of that name for residual runs only, so an entry is the recipe of the env's shipped
# residual. Beside the block's keys it may hold python -m train's own: `action_repeat`
# (--action-repeat; the counts are then the agent's steps), `residual_zero_init`
# (--residual-zero-init) and `residual_warmup_steps` (--residual-warmup). Zoo reads only the
# block of the env id it trains and ignores this table; `python -m train --residual` and
# the zoo configs ppo_residual.py / sac_residual.py (built by train/zoo.py, which gives zoo
# those three keys as an env_wrapper and callbacks) read it.
default: &default
  policy: MlpPolicy
  n_envs: 4
  n_timesteps: 500000
  normalize: "dict(norm_obs=True, norm_reward=True)"
  n_steps: 1024
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.0003
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(log_std_init=-1.0, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
  env_kwargs: {}

hopper_envs/VerticalHop-v0:
  <<: *default

hopper_envs/ForwardHop-v0:
  <<: *default
  # 500 Hz control and ~0.3 s hops: a 0.99 discount sees 0.2 s ahead, less than one hop,
  # and a residual then trades a later fall for reward now; 0.998 sees about 1 s.
  n_timesteps: 1000000
  gamma: 0.998
  n_steps: 2048
  policy_kwargs: "dict(log_std_init=-1.5, net_arch=dict(pi=[64, 64], vf=[64, 64]))"

hopper_envs/FrontFlip-v0:
  <<: *default
  # The flip's events (thrust, flight, landing) span about 0.5 s = 250 control steps:
  # discount 0.998 and GAE lambda 0.99 credit the flip stance with the landing 0.3 s later.
  # With lambda 0.95, learning rate 3e-4 and residual scale 0.2 the residual drifted away
  # from landing within 250k steps (flat training return, falling evaluation).
  n_timesteps: 1000000
  gamma: 0.998
  gae_lambda: 0.99
  learning_rate: 0.0001
  n_steps: 4096
  batch_size: 512
  n_epochs: 5
  policy_kwargs: "dict(log_std_init=-1.0, net_arch=dict(pi=[64, 64], vf=[64, 64]))"

hopper_envs/BipedWalkHZD-v0:
  <<: *default
  # 250 Hz control, ~0.65 s steps: a 0.995 discount sees about 0.8 s (one to two steps).
  n_timesteps: 600000
  gamma: 0.995
  n_steps: 1024
  policy_kwargs: "dict(log_std_init=-1.5, net_arch=dict(pi=[64, 64], vf=[64, 64]))"

# Trained under pushes and dynamics randomisation (the env's defaults); the shipped
# from-scratch policies use this block (600k steps: about 12 min each here), the residual
# its entry in the residual: table.
hopper_envs/BipedWalkHZDPerturbed-v0:
  <<: *default
  n_timesteps: 600000
  gamma: 0.995
  n_steps: 1024
  policy_kwargs: "dict(log_std_init=-1.5, net_arch=dict(pi=[64, 64], vf=[64, 64]))"

hopper_envs/TailReorient3D-v0:
  <<: *default
  # 0.5 s flights at 100 Hz (50 steps) ending in the terminal reward: 0.995 carries it
  # back to the start of the flight (0.78 after 50 steps).
  n_timesteps: 600000
  n_envs: 8
  n_steps: 256
  batch_size: 256
  gamma: 0.995
  policy_kwargs: "dict(log_std_init=-2.5, net_arch=dict(pi=[64, 64], vf=[64, 64]))"

residual:
  # 64 native envs x 64 steps (the block's 4096 per update) in minibatches of 1024: a
  # quarter of the block's gradient steps per sample, so 2M steps take as many gradient
  # steps as the block's 500k (docs/reports/2026-12-21-vector-env-notes.md).
  hopper_envs/VerticalHop-v0:
    {scale: 0.3, n_envs: 64, n_steps: 64, batch_size: 1024, n_timesteps: 2000000}
  # 50 Hz (each action held for 10 env steps: 1M env steps), a zero residual and a critic
  # warm-up: docs/reports/2026-12-18-residual-forwardhop.md.
  hopper_envs/ForwardHop-v0:
    {scale: 0.2, action_repeat: 10, n_timesteps: 100000, gamma: 0.98, n_steps: 512,
     residual_zero_init: true, residual_warmup_steps: 10000}
  # 64 native envs x 256 steps (the block's 16384 per update):
  # docs/reports/2026-12-21-vector-env-notes.md.
  # A fall costs 50 (fall_penalty, the env's reward_fall): the default rewards pay only the
  # alive bonus after the flip's success, and residuals trained without it fell in the hops
  # after a flip more often than the baseline (docs/reports/2026-12-18-residual-forwardhop.md, "A fall
  # penalty for the hops after the flip").
  hopper_envs/FrontFlip-v0: {scale: 0.1, n_envs: 64, n_steps: 256,
                             env_kwargs: {fall_penalty: 50.0}}
  hopper_envs/BipedWalkHZD-v0: {scale: 0.2}
  # 64 native envs x 64 steps in minibatches of 1024, a 4 s horizon (0.999 at 250 Hz) with
  # GAE lambda 0.99, 2M steps with a learning rate decaying linearly from 1e-4 to 0 over
  # them, a zero residual and a critic warm-up, and the default block's exploration noise
  # (a starting std of 0.37, not the env block's 0.22): docs/reports/
  # 2026-12-21-residual-perturbed-biped.md.
  hopper_envs/BipedWalkHZDPerturbed-v0:
    {scale: 0.2, n_envs: 64, n_steps: 64, batch_size: 1024, n_timesteps: 2000000,
     gamma: 0.999, gae_lambda: 0.99, learning_rate: lin_0.0001, residual_zero_init: true,
     residual_warmup_steps: 50000,
     policy_kwargs: "dict(log_std_init=-1.0, net_arch=dict(pi=[64, 64], vf=[64, 64]))"}
  # The baseline ends about 1 degree off, the residual fine-tunes (0.05 = 0.12 rad of tail).
  hopper_envs/TailReorient3D-v0: {scale: 0.05}
