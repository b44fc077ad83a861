#!/usr/bin/env bash
# Reward transfer on TIAGo push (issue 29): every finished source's reward.pt (never updated) trains a fresh PPO
# agent (PPO seed = source seed + 100; the source's env, budget B_push and the shared PPO settings): the four methods
# of tiago_push-paper and the oracle of tiago_push-oracle, 5 sources x 5 seeds; then the push report. Needs both
# sweeps in multirun/ (multirun_scripts/tiago_push.sh). About 50 CPU-min per job as a source job: 25 jobs, about
# 21 CPU-hours, 10.5 hours on 2 cores. SWEEPS=tiago_push-paper METHODS="texb gail" transfers only those methods'
# sources of that sweep. Re-running resumes: finished transfer jobs are skipped.
set -euo pipefail
N_JOBS=${N_JOBS:-2}
for sweep in ${SWEEPS:-tiago_push-paper tiago_push-oracle}; do
  # shellcheck disable=SC2086  # OFFSETS and METHODS are lists
  python -m irlbench.transfer dirty_tree=refuse demos.archive=reports/data "multirun/$sweep" --seed-offsets ${OFFSETS:-100} \
    ${METHODS:+--methods $METHODS} hydra.launcher.n_jobs="$N_JOBS" "$@"
  bash multirun_scripts/archive_sweep.sh "multirun/$sweep-transfer" "reports/data/$sweep-transfer"
done
bash multirun_scripts/report_tiago_push.sh
