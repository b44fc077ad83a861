# TEXB-IRL (irlbench/algos/texb.py). L = temporal_weight * L_temp + lambda_cross * L_cross.
defaults:
  - texb_config
  - _self_
features: raw          # the network's input x: raw (observations, the paper's) or task (the env's phi_task(s))
alpha: 0.05            # temporal margin per unit of normalized time (t in [0, 1])
margin: 0.05           # m_c: how much more an expert state must earn than an agent state
lambda_cross: 1.0      # weight of the separation loss; 0 = ablation without L_cross
temporal_weight: 1.0   # weight of the temporal loss; 0 = ablation without L_temp
delta: 0.1             # temporal pairs need ||x_j - x_i|| > delta, x the network's input (see features)
update_every: 4096     # F: env steps between reward updates (checked at each PPO rollout end)
updates_per_round: 20  # K: Adam steps per reward update
batch_size: 256        # temporal pairs and expert/agent states per Adam step
learning_rate: 3.0e-4
max_grad_norm: 0.5
hidden_size: 128       # encoder width (ReLU)
n_hidden: 2            # encoder layers
