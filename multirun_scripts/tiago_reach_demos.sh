#!/usr/bin/env bash
# TIAGo++ reach, number of demonstrations: the four methods x N_DEMOS (default 10 and 100) x 3 seeds at the TIAGo
# budget, to choose the TIAGo default demos.n_trajectories (one value, the same for every method). 24 jobs of
# about 10-11 min, two at a time: about 2.2 h on 2 cores. Add 50 with N_DEMOS=10,50,100.
set -euo pipefail
python -m irlbench.run -m dirty_tree=refuse demos.archive=reports/data env=tiago_reach experiment=tiago sweep_name=tiago_reach-demos seed="${SEEDS:-0,1,2}" \
  demos.n_trajectories="${N_DEMOS:-10,100}" method="${METHODS:-texb,gail,exbal,twcirl}" \
  hydra.launcher.n_jobs="${N_JOBS:-2}" "$@"
bash multirun_scripts/archive_sweep.sh multirun/tiago_reach-demos reports/data/tiago_reach-demos
python -m irlbench.report reports/data/tiago_reach-demos --out reports/ablation_tiago_demos --name tiago_reach-demos
