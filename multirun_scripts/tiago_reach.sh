#!/usr/bin/env bash
# TIAGo++ reach: 4 methods + oracle x 2 seeds at 150k env steps, the largest sweep this 2-core machine
# afforded (see README), plus TEXB with 100 instead of 10 demonstrations (seed 0), then one report.
# More seeds/steps: SEEDS=0,1,2,3,4 STEPS=500000 multirun_scripts/tiago_reach.sh
# Offline, set MENAGERIE_ROOT to a local mujoco-menagerie tree.
set -euo pipefail
budget=(env=tiago_reach experiment=paper experiment.total_timesteps="${STEPS:-150000}" experiment.eval_every=15000)
python -m irlbench.run -m "${budget[@]}" sweep_name=tiago_reach-paper seed="${SEEDS:-0,1}" \
  method="${METHODS:-texb,oracle,gail,exbal,twcirl}" hydra.launcher.n_jobs="${N_JOBS:-2}" "$@"
python -m irlbench.run -m "${budget[@]}" sweep_name=tiago_reach-demos seed=0 method=texb demos.n_trajectories=100 "$@"
bash multirun_scripts/archive_sweep.sh multirun/tiago_reach-paper reports/data/tiago_reach-paper
bash multirun_scripts/archive_sweep.sh multirun/tiago_reach-demos reports/data/tiago_reach-demos
python -m irlbench.report reports/data/tiago_reach-paper reports/data/tiago_reach-demos --out reports/tiago_reach \
  --name tiago_reach
