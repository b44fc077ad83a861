# gail tuned on pendulum: python -m irlbench.run method=tuned/pendulum/gail
# Best trial (12) of study pendulum-gail in sqlite:///tuning/pendulum-gail.db: 16 trials, seeds [100, 101],
# experiment quick (61,440 env steps per job); objective (mean normalized final score over the tuning seeds) 0.9894.
# Exported 2026-12-15 at git f62336aafe4e4d86ac409550c0ee9082d8443989 by python -m irlbench.tune.export.
# The study: python -m irlbench.tune method=gail env=pendulum experiment=quick tune.n_trials=16 'tune.seeds=[100,101]'
defaults:
  - gail_config
  - _self_
demo_batch_size: 32  # tuned
n_disc_updates_per_round: 8  # tuned
disc_learning_rate: 0.0011574640337550604  # tuned
use_action: false
gen_replay_buffer_capacity: null  # added after the study, at what its trials ran (the whole rollout)
hidden_size: 128  # tuned
n_hidden: 2
