# Expert demonstrations on TIAGo push, the same for every method. Each trajectory pushes one cube to one
# goal. 100 as on reach (reports/ablation_tiago_demos chose 100 there); not yet tested on push.
defaults:
  - demos_config
  - _self_
n_trajectories: 100
