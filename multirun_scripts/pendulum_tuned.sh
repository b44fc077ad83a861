#!/usr/bin/env bash
# The Pendulum comparison under equal tuning: the four methods with their tuned configs
# (conf/method/tuned/pendulum/<method>.yaml, from multirun_scripts/tune_pendulum.sh) x 10 seeds,
# experiment=paper, then one report beside the defaults (reports/data/pendulum-paper: defaults + oracle).
# The report labels a tuned config's jobs <method>[tuned/pendulum]. 40 jobs, two at a time: ~50 min on 2 cores.
set -euo pipefail
N_JOBS=${N_JOBS:-2}
python -m irlbench.run -m dirty_tree=refuse demos.archive=reports/data env=pendulum experiment=paper sweep_name=pendulum-tuned seed="${SEEDS:-0,1,2,3,4,5,6,7,8,9}" \
  method=tuned/pendulum/texb,tuned/pendulum/gail,tuned/pendulum/exbal,tuned/pendulum/twcirl \
  hydra.launcher.n_jobs="$N_JOBS" "$@"
bash multirun_scripts/archive_sweep.sh multirun/pendulum-tuned reports/data/pendulum-tuned
bash multirun_scripts/report_pendulum.sh
