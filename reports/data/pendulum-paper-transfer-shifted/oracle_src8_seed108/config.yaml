method:
  name: transfer
  reward: /work/main/reports/data/pendulum-paper/env=pendulum,experiment=paper,method=oracle,seed=8
env:
  name: pendulum
  kwargs:
    g: 10.0
    m: 1.2
    l: 1.0
    obs_noise_std: 0.0
    action_noise_std: 0.0
ppo:
  policy: MlpPolicy
  n_envs: 4
  n_steps: 1024
  batch_size: 64
  gamma: 0.9
  gae_lambda: 0.95
  learning_rate: 0.001
  n_epochs: 10
  ent_coef: 0.0
  clip_range: 0.2
  vf_coef: 0.5
  max_grad_norm: 0.5
  use_sde: true
  sde_sample_freq: 4
  policy_kwargs: {}
  normalize_observations: false
  normalize_rewards: false
  clip_observations: 10.0
experiment:
  name: paper
  total_timesteps: 200704
  eval_every: 8192
  n_eval_episodes: 20
  n_final_eval_episodes: 50
demos:
  n_trajectories: 10
  cache_dir: ~/.cache/irlbench/demos
  path: null
logger:
  name: csv
  wandb: null
seed: 108
torch_threads: 1
device: cpu
progress_bar: false
resume: true
sweep_name: pendulum-paper-transfer-shifted
