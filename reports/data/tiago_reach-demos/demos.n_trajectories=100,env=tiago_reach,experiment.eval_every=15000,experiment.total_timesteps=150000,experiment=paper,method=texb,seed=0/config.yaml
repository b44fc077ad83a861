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
  name: tiago_reach
  gym_id: irlbench/TiagoReach-v0
  kwargs:
    max_pos_step: 0.02
    max_rot_step: 0.1
    n_substeps: 20
    target_rot_range: 0.5236
    pos_threshold: 0.02
    rot_threshold: 0.1
    init_noise: 0.02
ppo:
  policy: MlpPolicy
  n_envs: 4
  n_steps: 500
  batch_size: 100
  gamma: 0.98
  gae_lambda: 0.95
  learning_rate: 0.0003
  n_epochs: 10
  ent_coef: 0.0
  clip_range: 0.2
  vf_coef: 0.5
  max_grad_norm: 0.5
  use_sde: false
  sde_sample_freq: -1
  policy_kwargs:
    net_arch:
    - 64
    - 64
    log_std_init: -1.0
experiment:
  name: paper
  total_timesteps: 150000
  eval_every: 15000
  n_eval_episodes: 20
demos:
  n_trajectories: 100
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
sweep_name: tiago_reach-demos
