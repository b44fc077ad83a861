#!/usr/bin/env bash
# Copy what the report reads from a sweep folder (per job: summary.json, metrics.csv, config.yaml,
# reward.pt, demos.npz, eval_rollouts.npz) into a folder that can be committed, so a committed report is
# regenerated from committed data. Policies (policy.zip, vecnormalize.pkl; ~0.5 MB a job) only for the jobs
# of the methods in KEEP_POLICIES (space-separated registry names, e.g. "oracle texb": the report's pictures).
# Usage: [KEEP_POLICIES="oracle texb"] archive_sweep.sh SWEEP_DIR DEST_DIR
set -euo pipefail
src=$1 dest=$2
rm -rf "$dest" && mkdir -p "$dest"
dest=$(cd "$dest" && pwd)
(cd "$src" && find . -type f \( -name summary.json -o -name metrics.csv -o -name config.yaml -o -name reward.pt \
   -o -name demos.npz -o -name eval_rollouts.npz \) -not -path "*/.hydra/*" -not -path "./report/*" -print0 \
   | xargs -0 cp --parents -t "$dest")
if [ -n "${KEEP_POLICIES:-}" ]; then
  python - "$src" "$dest" "$KEEP_POLICIES" <<'PY'
import json, shutil, sys
from pathlib import Path
src, dest, methods = Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3].split()
for summary in src.glob("**/summary.json"):
    if json.loads(summary.read_text()).get("method") in methods:
        for name in ("policy.zip", "vecnormalize.pkl"):
            if (summary.parent / name).is_file():
                shutil.copy2(summary.parent / name, dest / summary.parent.relative_to(src) / name)
PY
fi
echo "archived $(find "$dest" -name summary.json | wc -l) jobs into $dest ($(du -sh "$dest" | cut -f1))"
