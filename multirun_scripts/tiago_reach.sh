#!/usr/bin/env bash
# TIAGo++ reach: methods x seeds at the budget this 2-core machine afforded (see README), then the report.
set -euo pipefail
N_JOBS=${N_JOBS:-2}
METHODS=${METHODS:-texb,oracle}
SEEDS=${SEEDS:-0,1}
STEPS=${STEPS:-200000}
python -m irlbench.run -m env=tiago_reach experiment=paper experiment.total_timesteps="$STEPS" \
  experiment.eval_every=20000 sweep_name=tiago_reach-paper seed="$SEEDS" method="$METHODS" \
  hydra.launcher.n_jobs="$N_JOBS" "$@"
python -m irlbench.report multirun/tiago_reach-paper --out reports/tiago_reach
