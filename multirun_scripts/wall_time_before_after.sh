#!/usr/bin/env bash
# Job wall time of two source trees (e.g. before and after a change), side by side: oracle and texb on
# the quick budget, one job at a time, alternating tree by tree and seed by seed so that both see the
# same machine load; prints per (tree, method) the median wall time and the ratio after/before.
# Usage: wall_time_before_after.sh BEFORE_TREE AFTER_TREE [OUT_DIR]   (SEEDS=0,1,2 by default)
set -euo pipefail
before=$(cd "$1" && pwd) after=$(cd "$2" && pwd) out=${3:-multirun/wall-time-before-after}
mkdir -p "$out"
for seed in ${SEEDS:-0 1 2}; do
  for method in oracle texb; do
    for tree in "$before" "$after"; do
      name=$(basename "$tree")
      (cd "$tree" && PYTHONPATH="$tree" OMP_NUM_THREADS=1 python -m irlbench.run method=$method env=pendulum \
        experiment=quick seed="$seed" progress_bar=false resume=false \
        hydra.run.dir="$(cd - >/dev/null && cd "$out" && pwd)/$name/$method/seed$seed" >/dev/null 2>&1)
    done
  done
done
python - "$out" "$(basename "$before")" "$(basename "$after")" <<'PY'
import json, statistics, sys
from pathlib import Path
out, before, after = Path(sys.argv[1]), sys.argv[2], sys.argv[3]
for method in ("oracle", "texb"):
    times = {tree: [json.loads(p.read_text())["wall_time_s"] for p in sorted((out / tree / method).glob("*/summary.json"))]
             for tree in (before, after)}
    medians = {tree: statistics.median(t) for tree, t in times.items()}
    print(f"{method}: {before} {[round(t, 1) for t in times[before]]} median {medians[before]:.1f} s; "
          f"{after} {[round(t, 1) for t in times[after]]} median {medians[after]:.1f} s; "
          f"ratio after/before {medians[after] / medians[before]:.3f}")
PY
