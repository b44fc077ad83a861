#!/usr/bin/env bash
# reports/ranking_changes.md: each comparison report's ranking beside the one committed at 9c63933, the last
# commit before the protocol-3 reruns (protocol 2, 5 seeds, EXBAL on raw states, TW-CIRL keeping 100 agent
# episodes). Called by report_pendulum.sh and report_tiago_reach.sh, so it follows every rebuild. Needs the
# git history (not a shallow clone).
set -euo pipefail
python -m irlbench.report.ranking_change --since "${SINCE:-9c63933}" reports/pendulum reports/pendulum_tuned \
  reports/tiago_reach --out reports/ranking_changes.md
