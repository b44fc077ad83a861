"""Whether the code that produced a job still produces it: the jobs' git revisions against this checkout; and
which jobs' demonstrations the report reads as a re-recording."""

from __future__ import annotations

import subprocess
from collections import Counter
from pathlib import Path
from typing import TYPE_CHECKING

from irlbench.demos import RERECORDED_FILE

if TYPE_CHECKING:
    from irlbench.report.load import JobRecord

REPO = Path(__file__).resolve().parents[2]
# Everything that can change a job's numbers: the loop, evaluation, methods, envs and their configs.
RESULT_CODE = (
    "irlbench/trainer.py",
    "irlbench/evaluation.py",
    "irlbench/rewards.py",
    "irlbench/rollouts.py",
    "irlbench/demos.py",
    "irlbench/algos",
    "irlbench/envs",
    "conf/env",
    "conf/ppo",
    "conf/method",
    "conf/demos",
    "conf/experiment",
    # An exported tuned config is a new option for the jobs that select it (their label names it), not a change
    # to any other job's code; so adding one marks no earlier job stale (re-exporting over one goes unnoticed).
    ":(exclude)conf/method/tuned",
)


def stale_revisions(revisions: list[str]) -> list[str]:
    """The revisions (as given) at which ``RESULT_CODE`` differed from this checkout's files. A revision this
    checkout cannot compare (``unknown``, not in its history, no git here) is left out: nothing is claimed."""
    stale = []
    for revision in sorted(set(revisions)):
        commit = revision.removesuffix("+dirty")
        try:
            diff = subprocess.run(
                ["git", "diff", "--quiet", commit, "--", *RESULT_CODE], cwd=REPO, capture_output=True, check=False
            )
        except OSError:  # no git executable
            return []
        if diff.returncode == 1:  # 0: the same code; > 1: not a revision of this repository
            stale.append(revision)
    return stale


def rerecorded_demonstrations(records: list[JobRecord]) -> list[str]:
    """One line per platform and code revision that re-recorded demonstrations this report reads (reward
    recovery): the originals of those jobs were not kept (``irlbench.demos.Rerecording``)."""
    read = [r for r in records if r.expert_states is not None]
    rerecorded = Counter((r.rerecorded.platform, r.rerecorded.code_revision) for r in read if r.rerecorded)
    return [
        f"Demonstrations re-recorded: {n} of the {len(read)} jobs whose demonstrations this report reads (reward "
        f"recovery) trained on demonstrations that were not kept; the report reads the scripted expert's recording "
        f"of the same env, count and seed, made with irlbench {revision[:7]} on {platform}, which may differ from "
        f"the originals in their last bits (another BLAS kernel or mujoco version): each job's `{RERECORDED_FILE}` "
        "has both checksums."
        for (platform, revision), n in sorted(rerecorded.items())
    ]
