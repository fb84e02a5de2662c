policy: MlpPolicy
n_envs: 8
n_timesteps: 100000
normalize: dict(norm_obs=True, norm_reward=False)
learning_rate: 0.0003
buffer_size: 300000
batch_size: 256
learning_starts: 2000
gamma: 0.99
tau: 0.005
train_freq: 1
gradient_steps: 2
ent_coef: auto
policy_kwargs: dict(log_std_init=-2.0, net_arch=[128, 128])
env_kwargs: {}
residual_scale: 0.05
