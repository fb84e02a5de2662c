env: hopper_envs/FrontFlip-v0
algo: ppo
residual: false
seed: 0
timesteps: 2000000
n_envs: 64
n_steps: 128
batch_size: 2048
resume: null
log_dir: /work/runs/pilot
run_name: FF_scratch_a
checkpoint_freq: 1000000
eval_freq: 125000
eval_episodes: 30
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
- gamma=0.995
- 'env_kwargs={fall_penalty: 50.0}'
- policy_kwargs=dict(log_std_init=-1.0, net_arch=dict(pi=[128, 128], vf=[128, 128]))
engine: sb3
num_env_runners: null
num_envs_per_runner: null
address: null
