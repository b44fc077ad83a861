# GAIL's search space (irlbench/algos/gail.py). Entry <name> sets method.<name>; only the method's own
# hyperparameters, never ppo.*. Ranges from imitation's tuning (src/imitation/scripts/config/tuning.py)
# and tuned seals configs (tuned_hps/gail_seals_*.json), summarized in shared/NOTES.md.
n_disc_updates_per_round:
  type: categorical
  choices: [4, 8, 16]
  source: "imitation's tuned seals GAIL runs use 8-16 and its search {8, 16}; 4 is its untuned pendulum() preset"
demo_batch_size:
  type: categorical
  choices: [32, 128, 512, null]
  source: >-
    imitation's search {32, 128, 512, 2048, 8192}, capped by the expert transitions (10 demos: 2,000 on Pendulum,
    1,000 on TIAGo); null = min(1024, all of them), our default
disc_learning_rate:
  type: float
  low: 1.0e-5
  high: 1.0e-2
  log: true
  source: "imitation's learning-rate search, log-uniform 1e-5..1e-2 (its generator's; ours default 1e-3 lies inside)"
hidden_size:
  type: categorical
  choices: [32, 64, 128]
  source: "discriminator width: imitation's BasicRewardNet default 32 (ours), up to the 128 of TEXB's and TW-CIRL's nets"
