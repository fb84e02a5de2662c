policy: MlpPolicy
n_envs: 4
n_timesteps: 300000
normalize: dict(norm_obs=True, norm_reward=True)
n_steps: 1024
batch_size: 256
n_epochs: 10
gamma: 0.99
gae_lambda: 0.95
learning_rate: 0.0001
clip_range: 0.2
ent_coef: 0.0
vf_coef: 0.5
max_grad_norm: 0.5
policy_kwargs: dict(log_std_init=-3.0, net_arch=dict(pi=[64, 64], vf=[64, 64]))
env_kwargs: {}
imitate:
  rounds: 4
  steps: 100000
  epochs: 10
  batch_size: 512
  learning_rate: 0.001
  expert_decay: 0.5
critic_warmup_steps: 100000
