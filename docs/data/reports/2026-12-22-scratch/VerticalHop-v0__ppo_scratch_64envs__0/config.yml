policy: MlpPolicy
n_envs: 64
n_timesteps: 2000000
normalize: dict(norm_obs=True, norm_reward=True)
n_steps: 64
batch_size: 1024
n_epochs: 10
gamma: 0.99
gae_lambda: 0.95
learning_rate: 0.0003
clip_range: 0.2
ent_coef: 0.0
vf_coef: 0.5
max_grad_norm: 0.5
policy_kwargs: dict(log_std_init=-1.0, net_arch=dict(pi=[64, 64], vf=[64, 64]))
env_kwargs: {}
