#!/usr/bin/env bash
# TEXB temporal margin alpha, Pendulum, 5 seeds.
set -euo pipefail
python -m irlbench.run -m dirty_tree=refuse env=pendulum experiment=paper sweep_name=ablation-texb-alpha method=texb \
  seed="${SEEDS:-0,1,2,3,4}" 'method.alpha=0.01,0.05,0.2,1.0' hydra.launcher.n_jobs="${N_JOBS:-2}" "$@"
bash multirun_scripts/archive_sweep.sh multirun/ablation-texb-alpha reports/data/ablation-texb-alpha
python -m irlbench.report reports/data/ablation-texb-alpha --out reports/ablation_texb_alpha --target 'texb[alpha=0.05]'
