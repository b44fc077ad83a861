#!/usr/bin/env bash
# Reward transfer of the TIAGo comparison: every finished job's reward.pt (never updated) trains a fresh PPO agent
# (PPO seed = source seed + 100; the source's env, budget B and the shared PPO settings), oracle included as the
# reference; then the TIAGo report over the sources and their transfers. Needs multirun/tiago_reach-paper
# (multirun_scripts/tiago_reach.sh). About 6.5-7 min per job beside one other: 25 jobs take about 1.5 h on 2 cores.
# METHODS="texb oracle" transfers only those methods' sources. Re-running resumes: finished transfer jobs are skipped.
set -euo pipefail
N_JOBS=${N_JOBS:-2}
# shellcheck disable=SC2086  # OFFSETS and METHODS are lists
python -m irlbench.transfer dirty_tree=refuse demos.archive=reports/data multirun/tiago_reach-paper --seed-offsets ${OFFSETS:-100} ${METHODS:+--methods $METHODS} \
  hydra.launcher.n_jobs="$N_JOBS" "$@"
bash multirun_scripts/archive_sweep.sh multirun/tiago_reach-paper-transfer reports/data/tiago_reach-paper-transfer
bash multirun_scripts/report_tiago_reach.sh
