# PPO on a reward learned earlier, never updated (irlbench/algos/frozen.py); python -m irlbench.transfer starts these.
defaults:
  - frozen_config
  - _self_
name: frozen
reward: null           # required: a job folder (its reward.pt and summary.json) or a reward.pt file
