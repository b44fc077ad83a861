#!/usr/bin/env bash
# TIAGo++ push (issue 29), protocol 3, at B_push (experiment=tiago_push, 1,228,800 env steps), in the order the
# oracle gate fixes (docs/tiago_push.md, "The oracle gate"): first the oracle x 5 seeds; the gate holds when their
# mean final success rate is at least 0.8, and only then the four methods x 5 seeds and TEXB on task features /
# EXBAL on raw states x 5 (the 2 x 2). Each sweep is archived into reports/data as it finishes; re-running resumes
# (finished jobs are skipped). Compute: 1,405-1,478 s per job beside one other (the gate's oracle jobs), 35 jobs,
# about 14 CPU-hours, 7 hours on 2 cores; robustness: the oracle's 5, one at a time, took 51 min of wall time beside
# 2-3 other processes (2026-12-22; a seed's other jobs share its expert and random levels), so about 2-5 hours for
# the 35, now in N_JOBS processes, one seed's jobs in one (transfers: multirun_scripts/transfer_tiago_push.sh).
# Offline, set MENAGERIE_ROOT to a local mujoco-menagerie tree.
set -euo pipefail
script_args=("$@")  # appended to every sweep
run() {  # sweep name, then its overrides: the sweep, the robustness of its policies, its archive
  local name=$1
  shift
  python -m irlbench.run -m dirty_tree=refuse demos.archive=reports/data env=tiago_push experiment=tiago_push sweep_name="$name" \
    seed="${SEEDS:-0,1,2,3,4}" hydra.launcher.n_jobs="${N_JOBS:-2}" "$@" "${script_args[@]}"
  # before the archive drops the policies no picture replays (the data budget, docs/reports.md); a job whose
  # robustness.csv is complete, or that holds no policy (resumed from its archive), is skipped
  if compgen -G "multirun/$name/*/policy.zip" >/dev/null; then
    python -m irlbench.robustness "multirun/$name" --no-progress-bar --jobs "${N_JOBS:-2}"
  fi
  KEEP_POLICIES=pictured bash multirun_scripts/archive_sweep.sh "multirun/$name" "reports/data/$name"
}
run tiago_push-oracle method=oracle
python - reports/data/tiago_push-oracle <<'PY'
import sys
from irlbench.summary import JobSummary, find_job_dirs

jobs = [JobSummary.load(d) for d in find_job_dirs([sys.argv[1]])]
ok = [j.final["eval_success_rate"] for j in jobs if j.status == "ok"]
mean = sum(ok) / len(ok) if ok else float("nan")
print(f"oracle gate: {len(ok)} of {len(jobs)} oracle jobs ok, mean final success {mean:.3f} (needs 5 and >= 0.8)")
sys.exit(0 if len(ok) >= 5 and mean >= 0.8 else 1)
PY
run tiago_push-paper method=texb,gail,exbal,twcirl
run tiago_push-texb-task method=texb method.features=task
run tiago_push-exbal-raw method=exbal method.features=raw
bash multirun_scripts/report_tiago_push.sh
