# metrics.csv plus Weights & Biases; offline by default (no account or network needed).
defaults:
  - logger_config
  - _self_
name: wandb
wandb:
  project: irlbench
  entity: null
  group: null      # null: the sweep's name
  mode: offline    # offline | online | disabled
