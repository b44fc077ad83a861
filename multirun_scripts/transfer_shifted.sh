#!/usr/bin/env bash
# Reward transfer under a dynamics shift, AIRL's test (docs/robustness.md, "The committed runs"): every learned
# reward of the archived protocol-3 comparisons trains a fresh PPO in the shifted env, the oracle's reward in the same
# env as the reference. Pendulum: m x1.2 (about 50 jobs of ~2.5 min); TIAGo: arm_kp_scale x0.8 (25 jobs of ~7 min).
# About 1 h + 1.5 h on 2 cores. ENVS="pendulum" runs one env. Re-running resumes: finished transfer jobs are skipped.
set -euo pipefail
N_JOBS=${N_JOBS:-2}
declare -A SHIFT=([pendulum]=env.kwargs.m=1.2 [tiago_reach]=env.kwargs.arm_kp_scale=0.8)
declare -A SWEEP=([pendulum]=pendulum-paper [tiago_reach]=tiago_reach-paper)
for env in ${ENVS:-pendulum tiago_reach}; do
  out=multirun/${SWEEP[$env]}-transfer-shifted
  python -m irlbench.transfer dirty_tree=refuse demos.archive=reports/data "reports/data/${SWEEP[$env]}" --env-override "${SHIFT[$env]}" --out "$out" \
    hydra.launcher.n_jobs="$N_JOBS" "$@"
  bash multirun_scripts/archive_sweep.sh "$out" "reports/data/${SWEEP[$env]}-transfer-shifted"
done
bash multirun_scripts/report_pendulum.sh
bash multirun_scripts/report_tiago_reach.sh
