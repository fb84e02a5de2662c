policy: MlpPolicy
n_envs: 64
n_timesteps: 5000000
normalize: dict(norm_obs=True, norm_reward=True)
n_steps: 128
batch_size: 2048
n_epochs: 10
gamma: 0.99
gae_lambda: 0.95
learning_rate: 0.0003
clip_range: 0.2
ent_coef: 0.0
vf_coef: 0.5
max_grad_norm: 0.5
policy_kwargs: dict(log_std_init=-1.5, net_arch=dict(pi=[128, 128], vf=[128, 128]))
env_kwargs:
  speed_tolerance: 0.3
action_repeat: 2
