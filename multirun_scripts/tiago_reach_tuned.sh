#!/usr/bin/env bash
# TIAGo reach under equal tuning: the four methods with their tuned configs
# (conf/method/tuned/tiago_reach/<method>.yaml, from multirun_scripts/tune_tiago_reach.sh) x 5 seeds at the TIAGo budget B, then the TIAGo report beside the
# defaults. The report labels them <method>[tuned/tiago_reach]. 20 jobs, two at a time; the defaults' TIAGo jobs
# took 5.2-7.2 min each that way (2026-12-18), so about 70 min at their pace.
set -euo pipefail
python -m irlbench.run -m dirty_tree=refuse demos.archive=reports/data env=tiago_reach experiment=tiago sweep_name=tiago_reach-tuned seed="${SEEDS:-0,1,2,3,4}" \
  method="${METHODS:-tuned/tiago_reach/texb,tuned/tiago_reach/gail,tuned/tiago_reach/exbal,tuned/tiago_reach/twcirl}" \
  hydra.launcher.n_jobs="${N_JOBS:-2}" "$@"
bash multirun_scripts/archive_sweep.sh multirun/tiago_reach-tuned reports/data/tiago_reach-tuned
bash multirun_scripts/report_tiago_reach.sh
