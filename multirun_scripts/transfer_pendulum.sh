#!/usr/bin/env bash
# Reward transfer of the published Pendulum sweep: every finished job's reward.pt (never updated) trains a fresh PPO
# agent (PPO seed = source seed + 100; the source's env, budget and PPO settings), oracle included as the reference; then the report over the
# sources and their transfers. Needs multirun/pendulum-paper (multirun_scripts/pendulum.sh).
# OFFSETS="100 200" for two transfers per source. Re-running resumes: finished transfer jobs are skipped.
set -euo pipefail
N_JOBS=${N_JOBS:-2}
# shellcheck disable=SC2086  # OFFSETS is a list of seed offsets
python -m irlbench.transfer dirty_tree=refuse demos.archive=reports/data multirun/pendulum-paper --seed-offsets ${OFFSETS:-100} hydra.launcher.n_jobs="$N_JOBS" "$@"
bash multirun_scripts/archive_sweep.sh multirun/pendulum-paper-transfer reports/data/pendulum-paper-transfer
bash multirun_scripts/report_pendulum.sh
