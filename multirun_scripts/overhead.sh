#!/usr/bin/env bash
# Wall-time overhead of TEXB's reward learning over PPO on the true reward (oracle), same budget.
# One job at a time (basic launcher), oracle and texb alternating seed by seed so that both see the
# same machine load; prints the per-method median wall time and the ratio.
set -euo pipefail
python -m irlbench.run -m dirty_tree=refuse hydra/launcher=basic env=pendulum experiment="${EXPERIMENT:-quick}" \
  sweep_name=overhead-"${EXPERIMENT:-quick}" seed="${SEEDS:-0,1,2}" method=oracle,texb "$@"
bash multirun_scripts/archive_sweep.sh multirun/overhead-"${EXPERIMENT:-quick}" reports/data/overhead-"${EXPERIMENT:-quick}"
python - "reports/data/overhead-${EXPERIMENT:-quick}" <<'PY'
import sys
from pathlib import Path
from irlbench.report.collect import jobs_table, ok_jobs
from irlbench.report.load import load_records
jobs = ok_jobs(jobs_table(load_records([Path(sys.argv[1])])))
median = jobs.groupby("method")["wall_time_s"].median()
print(jobs[["method", "seed", "wall_time_s"]].to_string(index=False))
print(f"median wall time: oracle {median['oracle']:.1f} s, texb {median['texb']:.1f} s, "
      f"ratio texb/oracle {median['texb'] / median['oracle']:.3f}")
PY
