#!/usr/bin/env bash
# The published Pendulum comparison: 4 methods + oracle x 10 seeds (evaluation protocol 3), experiment=paper, then
# the reports (multirun_scripts/report_pendulum.sh). 50 jobs of about 2.5 min, two at a time: about 1 h on 2 cores.
# Seeds vary slowest so that methods run interleaved: their wall times are measured side by side.
# SEEDS=0,1 for fewer seeds. Re-running resumes: finished jobs (summary.json status ok, same config) are skipped.
set -euo pipefail
N_JOBS=${N_JOBS:-2}
python -m irlbench.run -m dirty_tree=refuse demos.archive=reports/data env=pendulum experiment=paper sweep_name=pendulum-paper \
  seed="${SEEDS:-0,1,2,3,4,5,6,7,8,9}" method=texb,gail,exbal,twcirl,oracle hydra.launcher.n_jobs="$N_JOBS" "$@"
bash multirun_scripts/archive_sweep.sh multirun/pendulum-paper reports/data/pendulum-paper
bash multirun_scripts/report_pendulum.sh
