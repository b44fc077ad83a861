# EXBAL-IRL's search space (irlbench/algos/exbal.py). Entry <name> sets method.<name>; only the method's own
# hyperparameters, never ppo.*. The paper publishes no code and no ranges: around its stated design
# (conf/method/exbal.yaml defaults).
center_stride:
  type: int
  low: 5
  high: 50
  log: true
  source: "default Delta = 20 (11 centres per 200-step trajectory); 5-50 gives 41 to 5 centres per trajectory"
sigma:
  type: float
  low: 0.25
  high: 10.0
  log: true
  source: >-
    Gaussian width in standardized units; the default (null) is the median distance between distinct centres,
    2.3-2.6 on Pendulum with 10 demos (tuning seeds 100, 101): a decade around it
gamma:
  type: categorical
  choices: [0.9, 0.95, 0.98, 0.99, 0.995]
  source: "default 0.99; feature-expectation horizons 1/(1-gamma) of 10 to 200 steps (the Pendulum episode)"
update_every:
  type: categorical
  choices: [4096, 8192, 16384]
  source: "default 4096 env steps (one Pendulum PPO rollout); up to 4 rollouts between projection steps"
