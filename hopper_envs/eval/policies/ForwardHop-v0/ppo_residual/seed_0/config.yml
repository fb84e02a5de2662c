policy: MlpPolicy
n_envs: 4
n_timesteps: 100000
normalize: dict(norm_obs=True, norm_reward=True)
n_steps: 512
batch_size: 256
n_epochs: 10
gamma: 0.98
gae_lambda: 0.95
learning_rate: 0.0003
clip_range: 0.2
ent_coef: 0.0
vf_coef: 0.5
max_grad_norm: 0.5
policy_kwargs: dict(log_std_init=-1.5, net_arch=dict(pi=[64, 64], vf=[64, 64]))
env_kwargs: {}
residual_scale: 0.2
residual_zero_init: true
residual_warmup_steps: 10000
action_repeat: 10
