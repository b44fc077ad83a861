# PPO on TIAGo push, shared by every method: reach's settings (conf/ppo/tiago_reach.yaml) with twice the steps per
# rollout and a third of the learning rate, chosen on the oracle alone by the oracle gate's probes
# (docs/tiago_push.md, "The oracle gate").
defaults:
  - ppo_config
  - _self_
policy: MlpPolicy
n_envs: 8
n_steps: 512           # 4,096 env steps per rollout (about 20 push episodes of 200 steps); 256 plateaued (probe 3)
batch_size: 256
gamma: 0.95
gae_lambda: 0.95
learning_rate: 1.0e-4     # 3e-4 peaked at 0.90 success at 737k and fell back to 0.46 by B_push (probe 8)
n_epochs: 10
ent_coef: 0.0
clip_range: 0.2
use_sde: false
sde_sample_freq: -1
max_grad_norm: 0.5
vf_coef: 0.5
policy_kwargs: {net_arch: [128, 128], log_std_init: -1.0}  # std 0.37 on [-1, 1] actions
normalize_observations: true
normalize_rewards: true
clip_observations: 10.0
