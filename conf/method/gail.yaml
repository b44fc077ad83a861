# GAIL (irlbench/algos/gail.py): imitation's GAIL on the shared PPO; PPO gets r = -log(1 - D(s)).
defaults:
  - gail_config
  - _self_
demo_batch_size: null         # expert transitions per discriminator step; null = min(1024, all of them)
n_disc_updates_per_round: 8   # discriminator Adam steps after each PPO rollout (imitation's tuned seals runs: 8-16)
disc_learning_rate: 1.0e-3    # discriminator Adam learning rate (imitation's default: torch's)
use_action: false             # false: state-only D(s) like every other method; true: D(s, a)
gen_replay_buffer_capacity: null  # generator transitions D samples from: the rollout's last N; null = all of it
hidden_size: 32               # discriminator MLP width (imitation's BasicRewardNet default 32x32, ReLU)
n_hidden: 2                   # discriminator hidden layers
