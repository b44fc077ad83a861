#!/usr/bin/env bash
# Copy what the report reads from a sweep folder (per job: summary.json, metrics.csv, config.yaml,
# reward.pt, demos.npz, eval_rollouts.npz; no policies) into a folder that can be committed, so a
# committed report is regenerated from committed data.   Usage: archive_sweep.sh SWEEP_DIR DEST_DIR
set -euo pipefail
src=$1 dest=$2
rm -rf "$dest" && mkdir -p "$dest"
(cd "$src" && find . -type f \( -name summary.json -o -name metrics.csv -o -name config.yaml -o -name reward.pt \
   -o -name demos.npz -o -name eval_rollouts.npz \) -not -path "*/.hydra/*" -not -path "./report/*" -print0 \
   | xargs -0 cp --parents -t "$(cd - >/dev/null && cd "$dest" && pwd)")
echo "archived $(find "$dest" -name summary.json | wc -l) jobs into $dest ($(du -sh "$dest" | cut -f1))"
