#!/usr/bin/env bash
# EXBAL-IRL reverse vs forward discount of the feature expectations, Pendulum, 5 seeds.
set -euo pipefail
python -m irlbench.run -m dirty_tree=refuse demos.archive=reports/data env=pendulum experiment=paper sweep_name=ablation-exbal-discount method=exbal \
  seed="${SEEDS:-0,1,2,3,4}" 'method.discount=reverse,forward' hydra.launcher.n_jobs="${N_JOBS:-2}" "$@"
bash multirun_scripts/archive_sweep.sh multirun/ablation-exbal-discount reports/data/ablation-exbal-discount
# reverse is EXBAL's default discount: its jobs are labelled exbal (irlbench/report/defaults.py)
python -m irlbench.report reports/data/ablation-exbal-discount --out reports/ablation_exbal_discount \
  --name ablation-exbal-discount --target exbal
