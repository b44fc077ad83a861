#!/usr/bin/env bash
# The published Pendulum comparison: 4 methods + oracle x 5 seeds, experiment=paper, then the report.
# Seeds vary slowest so that methods run interleaved: their wall times are measured side by side.
# SEEDS=0,1 for fewer seeds. Re-running resumes: finished jobs (summary.json status ok, same config) are skipped.
set -euo pipefail
N_JOBS=${N_JOBS:-2}
python -m irlbench.run -m env=pendulum experiment=paper sweep_name=pendulum-paper \
  seed="${SEEDS:-0,1,2,3,4}" method=texb,gail,exbal,twcirl,oracle hydra.launcher.n_jobs="$N_JOBS" "$@"
bash multirun_scripts/archive_sweep.sh multirun/pendulum-paper reports/data/pendulum-paper
python -m irlbench.report reports/data/pendulum-paper --out reports/pendulum
