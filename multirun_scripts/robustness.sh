#!/usr/bin/env bash
# Robustness of every archived protocol-3 job with a policy (docs/robustness.md): python -m irlbench.robustness writes
# robustness.csv beside each job in reports/data, one call per env so that the expert's and random policy's levels are
# shared by every job of a seed. Run it after the sweeps' last archive_sweep.sh (which replaces its folder). Cost: about
# 70 s per TIAGo reach job and 16 s per Pendulum job on one core. Resumable: jobs whose file is complete are skipped.
set -euo pipefail
python -m irlbench.robustness reports/data/pendulum-{paper,tuned} --no-progress-bar &
pendulum=$!
python -m irlbench.robustness reports/data/tiago_reach-{paper,exbal-raw,tuned} --no-progress-bar
wait "$pendulum"
# TIAGo push: its own dynamics options (cube mass, table friction) beside the noise grid, run by
# multirun_scripts/tiago_push.sh on each sweep before its archive keeps only the pictured policies
