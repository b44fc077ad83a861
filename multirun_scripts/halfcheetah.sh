#!/usr/bin/env bash
# HalfCheetah (issue 30, item 5; docs/halfcheetah.md): the external check, GAIL with imitation's published tuned
# config and D(s, a) (gail[use_action=true]) x 5 seeds at its 10M env steps, then TEXB and EXBAL on raw states x 5 at
# the same budget, on the demonstrations of the committed expert (conf/demos/halfcheetah.yaml); each sweep archived
# into reports/data as it finishes, then reports/halfcheetah. Compute: about 2 CPU-hours per GAIL job and 2.3-2.5
# per TEXB or EXBAL job, 15 jobs, about 34 CPU-hours, 17 hours on 2 cores; a job takes most of a 3-hour session, so
# each session starts its two at once (SWEEPS and SEEDS narrow a run: SWEEPS=halfcheetah-gail SEEDS=0,1).
# Re-running resumes: finished jobs are skipped; a sweep whose multirun/ folder is gone resumes from its archive
# (docs/reports.md, "Published sweeps").
set -euo pipefail
script_args=("$@")  # appended to every sweep
declare -A overrides=(
  [halfcheetah-gail]="method=gail method.use_action=true"
  [halfcheetah-texb]="method=texb"
  [halfcheetah-exbal-raw]="method=exbal method.features=raw"
)
for name in ${SWEEPS:-halfcheetah-gail halfcheetah-texb halfcheetah-exbal-raw}; do
  if [[ -z ${overrides[$name]:-} ]]; then echo "halfcheetah.sh: no sweep $name (${!overrides[*]})" >&2; exit 2; fi
  # shellcheck disable=SC2086  # the overrides are words
  python -m irlbench.run -m dirty_tree=refuse demos.archive=reports/data env=halfcheetah experiment=halfcheetah sweep_name="$name" \
    seed="${SEEDS:-0,1,2,3,4}" hydra.launcher.n_jobs="${N_JOBS:-2}" ${overrides[$name]} "${script_args[@]}"
  bash multirun_scripts/archive_sweep.sh "multirun/$name" "reports/data/$name"
done
bash multirun_scripts/report_halfcheetah.sh
