#!/usr/bin/env bash
# TEXB separation margin m_c, Pendulum, 5 seeds; the default m_c (0.05) is ablation_pendulum_defaults.sh's job.
set -euo pipefail
bash multirun_scripts/ablation_pendulum_defaults.sh
python -m irlbench.run -m dirty_tree=refuse demos.archive=reports/data env=pendulum experiment=paper sweep_name=ablation-texb-margin method=texb \
  seed="${SEEDS:-0,1,2,3,4}" 'method.margin=0.0,0.5,2.0' hydra.launcher.n_jobs="${N_JOBS:-2}" "$@"
bash multirun_scripts/archive_sweep.sh multirun/ablation-texb-margin reports/data/ablation-texb-margin
python -m irlbench.report reports/data/ablation-texb-margin reports/data/ablation-pendulum-defaults --out reports/ablation_texb_margin \
  --name ablation-texb-margin
