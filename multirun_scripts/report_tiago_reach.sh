#!/usr/bin/env bash
# The TIAGo report, reports/tiago_reach, from every archived TIAGo comparison sweep that exists: the defaults and
# oracle (tiago_reach-paper), EXBAL on raw states, TEXB on task features, the tuned configs, the reward transfers,
# unshifted and under the dynamics shift, and training under noise. Called by each of those sweeps' scripts.
set -euo pipefail
sweeps=()
for name in paper exbal-raw texb-task tuned paper-transfer paper-transfer-shifted noise; do
  if [[ -d reports/data/tiago_reach-$name ]]; then sweeps+=("reports/data/tiago_reach-$name"); fi
done
python -m irlbench.report "${sweeps[@]}" --out reports/tiago_reach --name tiago_reach
bash multirun_scripts/ranking_changes.sh
