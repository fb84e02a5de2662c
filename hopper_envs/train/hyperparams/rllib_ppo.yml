# PPO hyperparameters of `python -m train --engine rllib` (Ray RLlib), keyed by env id as
# ppo.yml is for SB3, and read by train/rllib.py. An env block holds:
#   n_timesteps              total env steps of a run
#   num_env_runners          RLlib env runners, one CPU each (--num-env-runners overrides)
#   num_envs_per_env_runner  sub-envs of each runner's native vector env
#                            (--num-envs-per-runner overrides)
#   normalize_obs            RLlib's MeanStdFilter on the observations (SB3: VecNormalize)
#   model                    DefaultModelConfig(...) arguments of the policy network
#   training                 PPOConfig.training(...) arguments, RLlib's names
#   env_kwargs               gym.make keyword arguments
# The numbers follow each env's SB3 block in ppo.yml where RLlib has the same knob
# (rollout = n_steps x n_envs -> train_batch_size_per_learner, batch_size -> minibatch_size,
# n_epochs -> num_epochs, gae_lambda -> lambda_, clip_range -> clip_param, max_grad_norm ->
# grad_clip). RLlib has no reward normalisation: its value-loss clip (vf_clip_param, 10 by
# default) is lifted, since the returns here reach the hundreds. RLlib's free log-std
# starts at 0 (std 1), where SB3's blocks start at -1 to -2.5.
# A residual run takes its scale from ppo.yml's `residual:` table, as an SB3 run does.
default: &default
  n_timesteps: 500000
  num_env_runners: 2
  num_envs_per_env_runner: 8
  normalize_obs: true
  model: {fcnet_hiddens: [64, 64], fcnet_activation: tanh, free_log_std: true,
          vf_share_layers: false}
  training: &training
    train_batch_size_per_learner: 4096
    minibatch_size: 256
    num_epochs: 10
    gamma: 0.99
    lambda_: 0.95
    lr: 0.0003
    clip_param: 0.2
    entropy_coeff: 0.0
    vf_loss_coeff: 0.5
    vf_clip_param: 10000.0
    grad_clip: 0.5
  env_kwargs: {}

hopper_envs/VerticalHop-v0:
  <<: *default

hopper_envs/ForwardHop-v0:
  <<: *default
  n_timesteps: 1000000
  training: {<<: *training, gamma: 0.998, train_batch_size_per_learner: 8192}

hopper_envs/FrontFlip-v0:
  <<: *default
  n_timesteps: 1000000
  training: {<<: *training, gamma: 0.998, lambda_: 0.99, lr: 0.0001,
             train_batch_size_per_learner: 16384, minibatch_size: 512, num_epochs: 5}

hopper_envs/BipedWalkHZD-v0:
  <<: *default
  n_timesteps: 600000
  training: {<<: *training, gamma: 0.995}

hopper_envs/BipedWalkHZDPerturbed-v0:
  <<: *default
  n_timesteps: 600000
  training: {<<: *training, gamma: 0.995}

hopper_envs/TailReorient3D-v0:
  <<: *default
  n_timesteps: 600000
  training: {<<: *training, gamma: 0.995, train_batch_size_per_learner: 2048}

