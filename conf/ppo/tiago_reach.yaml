defaults:
  - ppo_config
  - _self_
policy: MlpPolicy
n_envs: 4
n_steps: 500           # 5 episodes of 100 steps per env: 2000 samples per update
batch_size: 100
gamma: 0.98            # effective horizon ~50 steps, within the 100-step episode
gae_lambda: 0.95
learning_rate: 3.0e-4
n_epochs: 10
ent_coef: 0.0
clip_range: 0.2
use_sde: false
sde_sample_freq: -1
max_grad_norm: 0.5
vf_coef: 0.5
policy_kwargs: {net_arch: [64, 64], log_std_init: -1.0}  # std 0.37: std 1 on [-1, 1] actions mostly jitters the arm (100k oracle steps: return -11.2 vs -16.1, random -20.9, expert -6.6)
