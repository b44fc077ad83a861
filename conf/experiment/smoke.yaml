# @package _global_
# Seconds: for tests. Shrinks PPO's rollout (the same for every method) so a job runs 8 rollouts of
# 1,024 steps on Pendulum, and each method's reward updates at least twice at its defaults: TEXB, EXBAL
# and TW-CIRL every update_every = 4,096 env steps (at 4,096 and 8,192), GAIL after every rollout
# (tests/test_smoke_budget.py). A budget of one update would leave PPO never training on a learned
# reward, so two tuning trials that differ only in a reward setting would tie exactly.
experiment:
  name: smoke
  total_timesteps: 8192
  eval_every: 4096  # rows at 0, 4,096 (after the first update) and 8,192 (after the second)
  # Fewer episodes than the protocol's 50 / 10 (protocol 3, docs/protocol.md): evaluation was half of a smoke
  # job's time. tests/test_protocol.py checks the protocol's own counts on jobs that set them.
  n_eval_episodes: 5
  n_final_eval_episodes: 10
ppo:
  n_steps: 256
  n_epochs: 2
demos:
  n_trajectories: 4
