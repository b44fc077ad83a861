# texb tuned on tiago_reach: python -m irlbench.run method=tuned/tiago_reach/texb
# Best trial (0) of study tiago_reach-texb in sqlite:///tuning/tiago_reach-texb.db: 12 trials, seeds [100],
# experiment tiago (204,800 env steps per job); objective (mean normalized final score over the tuning seeds) 0.7296.
# Exported 2026-12-15 at git 0d95e523e68e171b0b54fd8f1cf24c073850071c by python -m irlbench.tune.export.
# The study: python -m irlbench.tune method=texb env=tiago_reach experiment=tiago experiment.total_timesteps=204800 tune.n_trials=12 'tune.seeds=[100]'
defaults:
  - texb_config
  - _self_
hidden_size: 128
n_hidden: 2
updates_per_round: 14  # tuned
batch_size: 256
learning_rate: 0.0008225551316275152  # tuned
update_every: 4096
alpha: 0.11781448719376508  # tuned
margin: 0.0683753871095548  # tuned
lambda_cross: 0.2336278963873288  # tuned
temporal_weight: 1.0
delta: 0.1
max_grad_norm: 0.5
features: raw  # the study predates TEXB's method.features (raw observations)
