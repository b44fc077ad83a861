#!/usr/bin/env bash
# The Pendulum reports from every archived Pendulum comparison sweep that exists: reports/pendulum (defaults and
# oracle, their reward transfers, unshifted and under the dynamics shift) and reports/pendulum_tuned (the defaults
# beside the tuned configs). Called by each of those sweeps' scripts.
set -euo pipefail
sweeps=()
for name in paper paper-transfer paper-transfer-shifted; do
  if [[ -d reports/data/pendulum-$name ]]; then sweeps+=("reports/data/pendulum-$name"); fi
done
python -m irlbench.report "${sweeps[@]}" --out reports/pendulum --name pendulum-paper
if [[ -d reports/data/pendulum-tuned ]]; then
  python -m irlbench.report reports/data/pendulum-paper reports/data/pendulum-tuned --out reports/pendulum_tuned \
    --name pendulum-tuned
fi
bash multirun_scripts/ranking_changes.sh
