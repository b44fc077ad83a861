#!/usr/bin/env bash
# One equal-budget Optuna study per method (docs/tuning.md), each shared by N_WORKERS processes, then its
# export: the tuned config conf/method/tuned/<env>/<method>.yaml and reports/tuning/<env>-<method>/, replacing the
# committed ones (tune.replace_committed=true; without it the export goes to tuning/<study>/export/).
# Usage: [METHODS="texb gail"] [N_WORKERS=2] tune_each_method.sh OVERRIDE...  (the env, budget, trials, seeds)
# Re-running resumes: finished trials are kept, interrupted ones are retried (after tune.grace_period).
set -euo pipefail
N_WORKERS=${N_WORKERS:-2}
for method in ${METHODS:-texb gail exbal twcirl}; do
  study=(method="$method" "$@")
  pids=()
  for ((worker = 0; worker < N_WORKERS; worker++)); do
    python -m irlbench.tune "${study[@]}" tune.worker="$worker" &
    pids+=($!)
  done
  for pid in "${pids[@]}"; do wait "$pid"; done  # set -e: a failed worker stops the script
  python -m irlbench.tune.export "${study[@]}" tune.replace_committed=true
done
