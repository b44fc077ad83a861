#!/usr/bin/env bash
# Number of expert demonstrations (1, 5, 10, 25) for every method (METHODS=texb for one), Pendulum, 5 seeds.
set -euo pipefail
python -m irlbench.run -m dirty_tree=refuse env=pendulum experiment=paper sweep_name=ablation-n-demos \
  seed="${SEEDS:-0,1,2,3,4}" method="${METHODS:-texb,gail,exbal,twcirl}" 'demos.n_trajectories=1,5,10,25' \
  hydra.launcher.n_jobs="${N_JOBS:-2}" "$@"
bash multirun_scripts/archive_sweep.sh multirun/ablation-n-demos reports/data/ablation-n-demos
python -m irlbench.report reports/data/ablation-n-demos --out reports/ablation_n_demos --target 'texb[n_trajectories=10]'
