#!/usr/bin/env bash
# TEXB temporal margin alpha, Pendulum, 5 seeds; the default alpha (0.05) is ablation_pendulum_defaults.sh's job.
set -euo pipefail
bash multirun_scripts/ablation_pendulum_defaults.sh
python -m irlbench.run -m dirty_tree=refuse demos.archive=reports/data env=pendulum experiment=paper sweep_name=ablation-texb-alpha method=texb \
  seed="${SEEDS:-0,1,2,3,4}" 'method.alpha=0.01,0.2,1.0' hydra.launcher.n_jobs="${N_JOBS:-2}" "$@"
bash multirun_scripts/archive_sweep.sh multirun/ablation-texb-alpha reports/data/ablation-texb-alpha
python -m irlbench.report reports/data/ablation-texb-alpha reports/data/ablation-pendulum-defaults --out reports/ablation_texb_alpha \
  --name ablation-texb-alpha
