#!/usr/bin/env bash
# TEXB separation margin m_c, Pendulum, 5 seeds.
set -euo pipefail
python -m irlbench.run -m dirty_tree=refuse env=pendulum experiment=paper sweep_name=ablation-texb-margin method=texb \
  seed="${SEEDS:-0,1,2,3,4}" 'method.margin=0.0,0.05,0.5,2.0' hydra.launcher.n_jobs="${N_JOBS:-2}" "$@"
bash multirun_scripts/archive_sweep.sh multirun/ablation-texb-margin reports/data/ablation-texb-margin
python -m irlbench.report reports/data/ablation-texb-margin --out reports/ablation_texb_margin --target 'texb[margin=0.05]'
