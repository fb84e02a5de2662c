env: hopper_envs/ForwardHop-v0
algo: ppo
residual: false
seed: 2
timesteps: 2000000
n_envs: 64
n_steps: 128
batch_size: 2048
resume: null
log_dir: /work/runs/scratch
run_name: ForwardHop-v0__ppo_scratch__2
checkpoint_freq: 500000
eval_freq: 250000
eval_episodes: 50
keep_checkpoints: 2
progress_bar: false
verbose: 0
threads: 1
vec: native
residual_zero_init: false
residual_warmup: null
imitate: false
action_repeat: 4
critic_warmup: null
hyperparams:
- n_epochs=10
- gamma=0.99
- 'env_kwargs={speed_tolerance: 0.3}'
- policy_kwargs=dict(log_std_init=-1.0, net_arch=dict(pi=[128, 128], vf=[128, 128]))
engine: sb3
num_env_runners: null
num_envs_per_runner: null
address: null
