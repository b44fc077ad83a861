# gymnasium Pendulum-v1 (unchanged dynamics and reward) plus info["is_success"].
defaults:
  - env_config
  - _self_
name: pendulum
kwargs: {}
