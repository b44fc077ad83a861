#!/usr/bin/env bash
# The Pendulum comparison under equal tuning: the four methods with their tuned configs
# (conf/method/tuned/pendulum/<method>.yaml, from multirun_scripts/tune_pendulum.sh) x 5 seeds,
# experiment=paper, then one report beside the defaults (reports/data/pendulum-paper: defaults + oracle).
# The report labels a tuned config's jobs <method>[tuned/pendulum]. 20 jobs, two at a time: ~40 min on 2 cores.
set -euo pipefail
N_JOBS=${N_JOBS:-2}
python -m irlbench.run -m env=pendulum experiment=paper sweep_name=pendulum-tuned seed="${SEEDS:-0,1,2,3,4}" \
  method=tuned/pendulum/texb,tuned/pendulum/gail,tuned/pendulum/exbal,tuned/pendulum/twcirl \
  hydra.launcher.n_jobs="$N_JOBS" "$@"
bash multirun_scripts/archive_sweep.sh multirun/pendulum-tuned reports/data/pendulum-tuned
python -m irlbench.report reports/data/pendulum-paper reports/data/pendulum-tuned --out reports/pendulum_tuned \
  --name pendulum-tuned
