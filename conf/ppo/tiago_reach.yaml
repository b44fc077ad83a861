# PPO on TIAGo reach, shared by every method. Chosen on the oracle alone (docs/tiago_reach.md, "PPO
# settings": what was tried and what each trial gave); no method's result entered the choice.
defaults:
  - ppo_config
  - _self_
policy: MlpPolicy
n_envs: 8
n_steps: 256           # 2,048 env steps per rollout
batch_size: 256
gamma: 0.95
gae_lambda: 0.95
learning_rate: 3.0e-4
n_epochs: 10
ent_coef: 0.0
clip_range: 0.2
use_sde: false
sde_sample_freq: -1
max_grad_norm: 0.5
vf_coef: 0.5
policy_kwargs: {net_arch: [128, 128], log_std_init: -1.0}  # std 0.37 on [-1, 1] actions
# VecNormalize: the policy sees normalized observations; every method still learns from and pays
# rewards on raw ones. The reward normalization scales whatever reward a method pays, for all alike.
normalize_observations: true
normalize_rewards: true
clip_observations: 10.0
