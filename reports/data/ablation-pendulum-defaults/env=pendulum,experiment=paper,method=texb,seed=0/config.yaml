method:
  name: texb
  alpha: 0.05
  margin: 0.05
  lambda_cross: 1.0
  temporal_weight: 1.0
  delta: 0.1
  update_every: 4096
  updates_per_round: 20
  batch_size: 256
  learning_rate: 0.0003
  max_grad_norm: 0.5
  hidden_size: 128
  n_hidden: 2
env:
  name: pendulum
  gym_id: irlbench/Pendulum-v1
  kwargs: {}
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
experiment:
  name: paper
  total_timesteps: 200704
  eval_every: 8192
  n_eval_episodes: 20
demos:
  n_trajectories: 10
  cache_dir: ~/.cache/irlbench/demos
  path: null
logger:
  name: csv
  wandb:
    project: irlbench
    entity: null
    group: null
    mode: offline
seed: 0
torch_threads: 1
device: cpu
progress_bar: false
resume: true
sweep_name: ablation-texb-losses
