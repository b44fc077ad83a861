#!/usr/bin/env bash
# TIAGo++ reach, the paper's Figure 5: 4 methods + oracle x 5 seeds at the TIAGo budget B (experiment=tiago,
# 409,600 env steps), then EXBAL on raw states (method.features=raw, beside its default task features) in a sweep
# of its own (its rewards are not transferred), then the report. 30 jobs of 5.2-7.2 min, two at a time: 97 min
# on 2 cores on 2026-12-18 (wall_time_s in reports/tiago_reach/jobs.csv). Re-running resumes (finished jobs are
# skipped); archive what finished with multirun_scripts/archive_sweep.sh before a session ends. Offline, set
# MENAGERIE_ROOT to a local mujoco-menagerie tree.
set -euo pipefail
python -m irlbench.run -m dirty_tree=refuse demos.archive=reports/data env=tiago_reach experiment=tiago sweep_name=tiago_reach-paper seed="${SEEDS:-0,1,2,3,4}" \
  method="${METHODS:-texb,gail,exbal,twcirl,oracle}" hydra.launcher.n_jobs="${N_JOBS:-2}" "$@"
bash multirun_scripts/archive_sweep.sh multirun/tiago_reach-paper reports/data/tiago_reach-paper
if [[ -z ${METHODS:-} ]]; then
  python -m irlbench.run -m dirty_tree=refuse demos.archive=reports/data env=tiago_reach experiment=tiago sweep_name=tiago_reach-exbal-raw \
    seed="${SEEDS:-0,1,2,3,4}" method=exbal method.features=raw hydra.launcher.n_jobs="${N_JOBS:-2}" "$@"
  bash multirun_scripts/archive_sweep.sh multirun/tiago_reach-exbal-raw reports/data/tiago_reach-exbal-raw
fi
bash multirun_scripts/report_tiago_reach.sh
