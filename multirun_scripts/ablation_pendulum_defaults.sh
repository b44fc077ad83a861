#!/usr/bin/env bash
# The methods at their defaults (METHODS, default texb), Pendulum, paper budget: the one job per method and seed
# that every Pendulum ablation compares with (TEXB's alpha, margin and losses; the number of demonstrations). Run
# once, archived once, read by each ablation report: an ablation sweep never reruns its default value (a job that
# restates a default is labelled as the defaults' job anyway). Resumes where it stopped.
set -euo pipefail
python -m irlbench.run -m dirty_tree=refuse demos.archive=reports/data env=pendulum experiment=paper sweep_name=ablation-pendulum-defaults \
  method="${METHODS:-texb}" seed="${SEEDS:-0,1,2,3,4}" hydra.launcher.n_jobs="${N_JOBS:-2}" "$@"
bash multirun_scripts/archive_sweep.sh multirun/ablation-pendulum-defaults reports/data/ablation-pendulum-defaults
