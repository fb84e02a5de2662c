# SAC hyperparameters keyed by env id (rl-baselines3-zoo format) and the residual variant's
# `residual:` table; the format is described in ppo.yml.
default: &default
  policy: MlpPolicy
  n_envs: 1
  n_timesteps: 50000
  normalize: "dict(norm_obs=True, norm_reward=False)"
  learning_rate: 0.0003
  buffer_size: 300000
  batch_size: 256
  learning_starts: 1000
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  policy_kwargs: "dict(log_std_init=-2.0, net_arch=[128, 128])"
  env_kwargs: {}

hopper_envs/VerticalHop-v0:
  <<: *default

hopper_envs/ForwardHop-v0:
  <<: *default

hopper_envs/FrontFlip-v0:
  <<: *default

hopper_envs/BipedWalkHZD-v0:
  <<: *default
  gamma: 0.995

hopper_envs/BipedWalkHZDPerturbed-v0:
  <<: *default
  gamma: 0.995

hopper_envs/TailReorient3D-v0:
  <<: *default
  # 50-step flights: 8 envs give 8 transitions per env step, and 2 gradient steps per env
  # step (1 per 4 transitions) make SAC about 8 times faster per transition here than
  # the default's 1 per transition; 100k transitions are 2000 flights.
  n_timesteps: 100000
  n_envs: 8
  learning_starts: 2000
  train_freq: 1
  gradient_steps: 2

residual:
  hopper_envs/VerticalHop-v0: {scale: 0.3}
  hopper_envs/ForwardHop-v0: {scale: 0.3}
  hopper_envs/FrontFlip-v0: {scale: 0.3}
  hopper_envs/BipedWalkHZD-v0: {scale: 0.2}
  hopper_envs/BipedWalkHZDPerturbed-v0: {scale: 0.2}
  hopper_envs/TailReorient3D-v0: {scale: 0.05}  # PPO's: the baseline is within a few degrees
