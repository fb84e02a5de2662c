env: hopper_envs/ForwardHop-v0
algo: ppo
residual: false
seed: 0
timesteps: 8192
n_envs: null
n_steps: null
batch_size: null
resume: null
log_dir: runs
run_name: FH_clone_big__0
checkpoint_freq: 100000
eval_freq: 100000
eval_episodes: 4
keep_checkpoints: 2
progress_bar: false
verbose: 0
threads: 1
vec: null
residual_zero_init: false
residual_warmup: null
imitate: true
critic_warmup: null
hyperparams:
- 'imitate={rounds: 6, steps: 200000, epochs: 20}'
- policy_kwargs=dict(log_std_init=-3.0, net_arch=dict(pi=[256, 256], vf=[64, 64]))
engine: sb3
num_env_runners: null
num_envs_per_runner: null
address: null
