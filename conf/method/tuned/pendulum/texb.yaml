# texb tuned on pendulum: python -m irlbench.run method=tuned/pendulum/texb
# Best trial (12) of study pendulum-texb in sqlite:///tuning/pendulum-texb.db: 16 trials, seeds [100, 101],
# experiment quick (61,440 env steps per job); objective (mean normalized final score over the tuning seeds) 0.9936.
# Exported 2026-12-15 at git f62336aafe4e4d86ac409550c0ee9082d8443989 by python -m irlbench.tune.export.
# The study: python -m irlbench.tune method=texb env=pendulum experiment=quick tune.n_trials=16 'tune.seeds=[100,101]'
defaults:
  - texb_config
  - _self_
update_every: 4096
alpha: 0.8101633089945138  # tuned
margin: 0.07641848634044938  # tuned
lambda_cross: 0.5525255678263847  # tuned
temporal_weight: 1.0
delta: 0.1
updates_per_round: 17  # tuned
batch_size: 256
learning_rate: 0.0014384924469625574  # tuned
max_grad_norm: 0.5
hidden_size: 128
n_hidden: 2
features: raw  # the study predates TEXB's method.features (raw observations)
