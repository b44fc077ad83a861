method:
  name: exbal
  update_every: 4096
  center_stride: 20
  sigma: null
  gamma: 0.99
  discount: reverse
  epsilon: 1.0
  features: raw
env:
  name: tiago_push
  kwargs:
    max_pos_step: 0.01
    n_substeps: 10
    cube_size: 0.045
    region:
    - 0.58
    - 0.73
    - -0.25
    - 0.0
    goal_distance:
    - 0.08
    - 0.12
    goal_angle:
    - -1.0471975511965976
    - 1.0471975511965976
    success_threshold: 0.03
    init_noise: 0.02
    obs_noise_std: 0.0
    action_noise_std: 0.0
    cube_mass_scale: 1.0
    table_friction_scale: 1.0
    arm_kp_scale: 1.0
    arm_mass_scale: 1.0
    arm_damping_scale: 1.0
ppo:
  policy: MlpPolicy
  n_envs: 8
  n_steps: 512
  batch_size: 256
  gamma: 0.95
  gae_lambda: 0.95
  learning_rate: 0.0001
  n_epochs: 10
  ent_coef: 0.0
  clip_range: 0.2
  vf_coef: 0.5
  max_grad_norm: 0.5
  use_sde: false
  sde_sample_freq: -1
  policy_kwargs:
    net_arch:
    - 128
    - 128
    log_std_init: -1.0
  normalize_observations: true
  normalize_rewards: true
  clip_observations: 10.0
experiment:
  name: tiago_push
  total_timesteps: 1228800
  eval_every: 40960
  n_eval_episodes: 20
  n_final_eval_episodes: 50
demos:
  n_trajectories: 100
  cache_dir: ~/.cache/irlbench/demos
  archive: reports/data
  path: null
  expert: null
  expert_algo: null
  recording_seed: null
logger:
  name: csv
  wandb: null
seed: 1
torch_threads: 1
device: cpu
progress_bar: false
resume: true
sweep_name: tiago_push-exbal-raw
overwrite: false
dirty_tree: refuse
