#!/usr/bin/env bash
# TEXB with both losses, without L_cross (lambda_cross=0) and without L_temp (temporal_weight=0);
# Pendulum, 5 seeds, one sweep folder (three commands: a product sweep would include "no loss at all").
# Both losses (the defaults) are ablation_pendulum_defaults.sh's job.
set -euo pipefail
bash multirun_scripts/ablation_pendulum_defaults.sh
common=(env=pendulum experiment=paper sweep_name=ablation-texb-losses method=texb seed="${SEEDS:-0,1,2,3,4}"
        hydra.launcher.n_jobs="${N_JOBS:-2}")
python -m irlbench.run -m dirty_tree=refuse demos.archive=reports/data "${common[@]}" method.lambda_cross=0.0 "$@"
python -m irlbench.run -m dirty_tree=refuse demos.archive=reports/data "${common[@]}" method.temporal_weight=0.0 "$@"
bash multirun_scripts/archive_sweep.sh multirun/ablation-texb-losses reports/data/ablation-texb-losses
python -m irlbench.report reports/data/ablation-texb-losses reports/data/ablation-pendulum-defaults --out reports/ablation_texb_losses \
  --name ablation-texb-losses
