#!/usr/bin/env bash
# Number of expert demonstrations (1, 5, 10, 25) for TEXB (METHODS=texb,gail,exbal,twcirl for every method), Pendulum,
# 5 seeds. Other METHODS add their default jobs to reports/data/ablation-pendulum-defaults, which the TEXB ablation
# reports read too (as labels of their own).
# The default (10) is ablation_pendulum_defaults.sh's job.
set -euo pipefail
METHODS="${METHODS:-texb}" bash multirun_scripts/ablation_pendulum_defaults.sh
python -m irlbench.run -m dirty_tree=refuse demos.archive=reports/data env=pendulum experiment=paper sweep_name=ablation-n-demos \
  seed="${SEEDS:-0,1,2,3,4}" method="${METHODS:-texb}" 'demos.n_trajectories=1,5,25' \
  hydra.launcher.n_jobs="${N_JOBS:-2}" "$@"
bash multirun_scripts/archive_sweep.sh multirun/ablation-n-demos reports/data/ablation-n-demos
python -m irlbench.report reports/data/ablation-n-demos reports/data/ablation-pendulum-defaults --out reports/ablation_n_demos \
  --name ablation-n-demos
