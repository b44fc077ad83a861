#!/usr/bin/env bash
# The budget question on TIAGo reach: does success come with steps, and does a learned reward degrade? The oracle and
# the two learned-reward methods whose tuned configs rank highest in the committed protocol-3 TIAGo comparison
# (reports/tiago_reach/aggregate.csv: IQM normalized score of the <method>[tuned/tiago_reach] rows, ties broken by
# the CI's lower bound; the rule was fixed before the comparison ran), x 3 seeds at 3 x B = 1,228,800 env steps,
# then reports/tiago_reach_long. 9 jobs of about 3 x a B job's 5.2-7.6 min (jobs.csv of reports/tiago_reach), two at
# a time: about 1.5-2 h on 2 cores. METHODS="a b" names the two methods instead (registry names).
set -euo pipefail
if [[ -z ${METHODS:-} ]]; then
  METHODS=$(python - <<'PY'
import pandas as pd

table = pd.read_csv("reports/tiago_reach/aggregate.csv")
tuned = table[(table["env"] == "tiago_reach") & table["method"].str.endswith("[tuned/tiago_reach]")]
best = tuned.sort_values(["iqm_normalized_score", "ci_low"], ascending=False).head(2)
print(" ".join(label.split("[")[0] for label in best["method"]))
PY
  )
fi
read -ra chosen <<<"$METHODS"
if (( ${#chosen[@]} != 2 )); then echo "tiago_reach_long.sh: need two methods, got '${METHODS}'" >&2; exit 2; fi
python -m irlbench.run -m dirty_tree=refuse demos.archive=reports/data env=tiago_reach experiment=tiago experiment.total_timesteps=1228800 \
  sweep_name=tiago_reach-long seed="${SEEDS:-0,1,2}" \
  method="tuned/tiago_reach/${chosen[0]},tuned/tiago_reach/${chosen[1]},oracle" hydra.launcher.n_jobs="${N_JOBS:-2}" "$@"
# the policies of the report's pictures only (irlbench.report.pictures.PICTURE_METHODS): data budget
KEEP_POLICIES="oracle texb" bash multirun_scripts/archive_sweep.sh multirun/tiago_reach-long reports/data/tiago_reach-long
python -m irlbench.report reports/data/tiago_reach-long --out reports/tiago_reach_long --name tiago_reach-long
