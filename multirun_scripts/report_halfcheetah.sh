#!/usr/bin/env bash
# The HalfCheetah report, reports/halfcheetah, from every archived HalfCheetah sweep that exists: GAIL with D(s, a)
# on imitation's tuned config (the external check), TEXB and EXBAL on raw states. Called by halfcheetah.sh.
set -euo pipefail
sweeps=()
for name in gail texb exbal-raw; do
  if [[ -d reports/data/halfcheetah-$name ]]; then sweeps+=("reports/data/halfcheetah-$name"); fi
done
python -m irlbench.report "${sweeps[@]}" --out reports/halfcheetah --name halfcheetah
