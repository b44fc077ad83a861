#!/usr/bin/env bash
# TEXB on TIAGo reach's task features (method.features=task: the network on phi_task(s), EXBAL's default input)
# x 5 seeds at the TIAGo budget B (experiment=tiago), beside TEXB on raw states and EXBAL on both: the 2 x 2 of
# objective and representation (issue 29). The report labels them texb[features=task]. 5 jobs of 5.9-7.1 min
# (TEXB's wall_time_s in reports/tiago_reach/jobs.csv, mean 6.3 min; the feature map adds about 0.35 ms per
# 8-env step, about 20 s a job): 5 x 6.7 / 2 = about 17 min on 2 cores, two at a time (the fifth job alone:
# about 21 min wall; run 2026-12-21 on one core: 461-540 s a job). The demonstrations are those tiago_reach-paper's
# jobs trained on (demos.archive: a recording made again here differs). No policies kept (KEEP_POLICIES=none:
# nothing replays them). Re-running resumes.
set -euo pipefail
python -m irlbench.run -m dirty_tree=refuse demos.archive=reports/data env=tiago_reach experiment=tiago sweep_name=tiago_reach-texb-task \
  seed="${SEEDS:-0,1,2,3,4}" method=texb method.features=task hydra.launcher.n_jobs="${N_JOBS:-2}" "$@"
KEEP_POLICIES=none bash multirun_scripts/archive_sweep.sh multirun/tiago_reach-texb-task reports/data/tiago_reach-texb-task
bash multirun_scripts/report_tiago_reach.sh
