# @package _global_
# Minutes on a laptop: the README's default run.
experiment:
  name: quick
  total_timesteps: 61440
  eval_every: 8192
  n_eval_episodes: 20
