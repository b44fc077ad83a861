# Expert demonstrations on TIAGo reach, the same for every method. Each trajectory reaches one random
# target; the default is chosen from multirun_scripts/tiago_reach_demos.sh (docs/tiago_reach.md).
defaults:
  - demos_config
  - _self_
n_trajectories: 10
