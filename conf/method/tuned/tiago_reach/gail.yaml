# gail tuned on tiago_reach: python -m irlbench.run method=tuned/tiago_reach/gail
# Best trial (1) of study tiago_reach-gail in sqlite:///tuning/tiago_reach-gail.db: 12 trials, seeds [100],
# experiment tiago (204,800 env steps per job); objective (mean normalized final score over the tuning seeds) 0.6233.
# Exported 2026-12-15 at git 46c8433057299b083f62a5b99c144d6cf8c7459a by python -m irlbench.tune.export.
# The study: python -m irlbench.tune method=gail env=tiago_reach experiment=tiago experiment.total_timesteps=204800 tune.n_trials=12 'tune.seeds=[100]'
defaults:
  - gail_config
  - _self_
hidden_size: 128  # tuned
n_hidden: 2
demo_batch_size: null  # tuned
n_disc_updates_per_round: 16  # tuned
disc_learning_rate: 3.6777016313487206e-05  # tuned
use_action: false
gen_replay_buffer_capacity: null  # added after the study, at what its trials ran (the whole rollout)
