# TEXB-IRL's search space (irlbench/algos/texb.py). Entry <name> sets method.<name>; only the method's own
# hyperparameters, never ppo.*. Ranges around the seed paper's defaults (conf/method/texb.yaml), about a
# decade either side, log-scaled where the default is a scale.
alpha:
  type: float
  low: 0.01
  high: 1.0
  log: true
  source: "paper default 0.05; spans our ablation's values {0.01, 0.05, 0.2, 1.0} (reports/ablation_texb_alpha)"
margin:
  type: float
  low: 0.005
  high: 0.5
  log: true
  source: "paper default m_c 0.05, a decade either side; our ablation found 0.5 fine and 2.0 unstable"
lambda_cross:
  type: float
  low: 0.1
  high: 10.0
  log: true
  source: "paper default 1.0 (equal loss weights), a decade either side"
updates_per_round:
  type: int
  low: 5
  high: 80
  log: true
  source: "paper default K = 20 Adam steps per update, 4x either side"
learning_rate:
  type: float
  low: 3.0e-5
  high: 3.0e-3
  log: true
  source: "paper default 3e-4 (Adam), a decade either side"
