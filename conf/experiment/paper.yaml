# @package _global_
# The published comparison (Pendulum budget; TIAGo scripts set experiment.total_timesteps).
experiment:
  name: paper
  total_timesteps: 200704
  eval_every: 8192
  n_eval_episodes: 20
