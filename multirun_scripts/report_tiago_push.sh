#!/usr/bin/env bash
# The push report, reports/tiago_push, from every archived push sweep that exists: the oracle (the gate), the four
# methods, TEXB on task features, EXBAL on raw states and the reward transfers of the oracle and of the four methods.
# Called by multirun_scripts/tiago_push.sh and transfer_tiago_push.sh.
set -euo pipefail
sweeps=()
for name in oracle paper texb-task exbal-raw paper-transfer oracle-transfer; do
  if [[ -d reports/data/tiago_push-$name ]]; then sweeps+=("reports/data/tiago_push-$name"); fi
done
python -m irlbench.report "${sweeps[@]}" --out reports/tiago_push --name tiago_push
