#!/usr/bin/env bash
# Copy what the reports read of a sweep folder into a folder that can be committed, each thing once, so a
# committed report is regenerated from committed data (irlbench/archive.py says what is kept): per job
# summary.json, config.yaml, metrics.csv, reward.pt, eval_rollouts.npz, the policy (policy.zip as the policy
# that acts: no optimizer state, critic zeroed; vecnormalize.pkl), and the demonstrations' checksum (their file: DEST_DIR/../demos/).
# Policies of every method unless KEEP_POLICIES names some (space-separated registry names), is "pictured" (those
# the report's pictures replay: the data budget's rule, docs/reports.md; robustness first) or "none".
# Usage: [KEEP_POLICIES="oracle texb"] archive_sweep.sh SWEEP_DIR DEST_DIR   (DEST_DIR is replaced)
set -euo pipefail
if [[ ${KEEP_POLICIES:-} == none ]]; then
  python -m irlbench.archive "$1" "$2" --no-policies
elif [[ ${KEEP_POLICIES:-} == pictured ]]; then
  python -m irlbench.archive "$1" "$2" --pictured-policies
else
  # shellcheck disable=SC2086  # KEEP_POLICIES: one word per method
  python -m irlbench.archive "$1" "$2" ${KEEP_POLICIES:+--policies $KEEP_POLICIES}
fi
