#!/usr/bin/env bash
# Training under observation noise (docs/robustness.md, "The committed runs"): the four methods with
# env.kwargs.obs_noise_std=0.1 during training (policy and learned reward read the noisy observations; the
# demonstrations are the noiseless expert's) x 3 seeds at the TIAGo budget B. 12 jobs of about 5.2-7.6 min (a B job in
# jobs.csv of reports/tiago_reach), two at a time: about 45 min on 2 cores. The report labels them
# <method>[env.kwargs.obs_noise_std=0.1], beside the nominal sweep.
set -euo pipefail
python -m irlbench.run -m dirty_tree=refuse demos.archive=reports/data env=tiago_reach experiment=tiago sweep_name=tiago_reach-noise seed="${SEEDS:-0,1,2}" \
  method="${METHODS:-texb,gail,exbal,twcirl}" env.kwargs.obs_noise_std=0.1 hydra.launcher.n_jobs="${N_JOBS:-2}" "$@"
KEEP_POLICIES=none bash multirun_scripts/archive_sweep.sh multirun/tiago_reach-noise reports/data/tiago_reach-noise  # data budget
bash multirun_scripts/report_tiago_reach.sh
