# Expert demonstrations on Pendulum, the same for every method: the paper's 10 trajectories
# (reports/ablation_n_demos compares 1-50).
defaults:
  - demos_config
  - _self_
n_trajectories: 10
