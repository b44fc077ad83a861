"""What produced the jobs: whether their code still does (git revisions against this checkout), the package
versions and platforms they recorded (``provenance.csv``), and which jobs' demonstrations the report reads as a
re-recording."""

from __future__ import annotations

import ast
import subprocess
from collections import Counter
from pathlib import Path
from typing import TYPE_CHECKING

import pandas as pd

from irlbench.demos import RERECORDED_FILE
from irlbench.origin import RESULT_PACKAGES
from irlbench.summary import JobSummary

if TYPE_CHECKING:
    from irlbench.report.load import JobRecord

REPO = Path(__file__).resolve().parents[2]
# Everything that can change a job's numbers: the loop, evaluation, methods and the scripted expert's recording
# (any change to them counts), its env's code (``env_code``) and the config files the job composed
# (``job_result_paths``): those of its env, experiment and method only. Not irlbench/demo_sources.py: which file a
# job's demonstrations come from does not change its numbers given the file, which the job keeps (demos.sha256).
RESULT_CODE = (
    "irlbench/trainer.py",
    "irlbench/evaluation.py",
    "irlbench/rewards.py",
    "irlbench/rollouts.py",
    "irlbench/demos.py",
    "irlbench/algos",
)
# Commits that changed result code without changing any job's numbers, each with why. A job whose code differs
# from this checkout's only by these commits counts as current, and the report names them (``neutral_commits``).
# A reviewer checks each reason; tests/test_report_records.py checks each is a commit of this history that
# touched result code. Full hashes, added in a later commit than the change they declare.
RESULT_NEUTRAL_COMMITS = {
    "ac02363fab84d7183d777ebd1ab9a7ab992a77ba": "trainer.config_hash leaves config.LATER_FIELDS out at their "
    "earlier value: a job's identity for resuming, not its training",
    "823a9cc3541d88ebc21eece79b608909dd34e24c": "GAIL's gen_replay_buffer_capacity option: at its default null (every "
    "job before it) the replay buffer holds the whole rollout, as it did",
    "b19a475a359e1a23edb67ffdc3b1a390e8d116c2": "the push env's step takes its reward's distances from its "
    "info: the same numbers (6 episodes' observations, rewards and infos identical bit for bit, "
    "docs/performance.md)",
}
ENVS_DIR = "irlbench/envs"
# every env's: the registry (gym registration, TimeLimit, the TIAGo tasks' description), options and noise
SHARED_ENV_CODE = (f"{ENVS_DIR}/__init__.py", f"{ENVS_DIR}/base.py", f"{ENVS_DIR}/perturbations.py")


def env_code(env: str) -> tuple[str, ...]:
    """The files of irlbench/envs a job on ``env`` runs, sorted: ``SHARED_ENV_CODE``, the module of its description
    (``EnvInfo``), of its task and of its task features, and the irlbench/envs modules these import (at any level).
    A change to another env's module does not make the job stale. An env this process does not know (a plug-in
    not installed here) counts all of irlbench/envs."""
    from irlbench.envs import ENVS

    if env not in ENVS:
        return (ENVS_DIR,)
    info = ENVS[env]
    features = getattr(info, "features", None)
    task = getattr(info, "module", "")
    named = {type(info).__module__, getattr(features, "__module__", ""), f"irlbench.envs.{task}" if task else ""}
    pending = [m for m in named if m.startswith("irlbench.envs.")]
    found = set(SHARED_ENV_CODE)
    while pending:
        path = f"{ENVS_DIR}/{pending.pop().removeprefix('irlbench.envs.')}.py"
        if path in found or not (REPO / path).is_file():
            continue
        found.add(path)
        pending += _envs_imports(REPO / path)
    return tuple(sorted(found))


def _envs_imports(path: Path) -> list[str]:
    """The ``irlbench.envs.<module>`` names that the file imports anywhere in it."""
    names = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module == "irlbench.envs":
            names += [f"irlbench.envs.{alias.name}" for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.append(node.module)
    return [name for name in names if name.startswith("irlbench.envs.")]


def job_result_paths(env: str, experiment: str, method: str) -> tuple[str, ...]:
    """``RESULT_CODE`` and the group files a job of ``env``, ``experiment`` and ``method`` composes
    (conf/config.yaml's defaults: ``ppo`` and ``demos`` are named after the env). An exported tuned config
    (``conf/method/tuned``) is a new option for the jobs that select it (their label names it), not a change to
    any other job's code, and a tuned job's method file is its registry's: re-exporting over one goes unnoticed."""
    return (
        *RESULT_CODE,
        *env_code(env),
        *(f"conf/{group}/{env}.yaml" for group in ("env", "ppo", "demos")),
        f"conf/experiment/{experiment}.yaml",
        f"conf/method/{method}.yaml",
        f"conf/method_experiment/{method}_{experiment}.yaml",
    )


def _git(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(["git", *args], cwd=REPO, capture_output=True, text=True, check=False)


def _same(commit: str, other: str | None, paths: tuple[str, ...]) -> int:
    """``git diff --quiet``'s status: 0 where ``paths`` are the same at both (``other`` None: this checkout's
    files), 1 where they differ, more where a commit is not of this repository."""
    return _git("diff", "--quiet", commit, *([other] if other else []), "--", *paths).returncode


def _is_ancestor(commit: str, descendant: str) -> bool:
    return _git("merge-base", "--is-ancestor", commit, descendant).returncode == 0


def _neutral_crossed(revision: str, paths: tuple[str, ...]) -> list[str] | None:
    """None where ``paths`` differ between ``revision`` and this checkout by more than ``RESULT_NEUTRAL_COMMITS``;
    else the neutral commits that changed them in between (empty: the same files, or a revision that cannot be
    compared, ``unknown`` or not of this repository, where nothing is claimed). The files are followed along
    HEAD's line from ``revision`` across each neutral commit reached with no other change (a change undone later
    included)."""
    commit = revision.removesuffix("+dirty")
    if _same(commit, None, paths) != 1:
        return []
    if not _is_ancestor(commit, "HEAD"):
        return None
    reached = {commit: []}  # a point of HEAD's line whose files reach this far -> the neutral commits it crossed
    for neutral in RESULT_NEUTRAL_COMMITS:  # in history order (a test checks it)
        if not (_is_ancestor(commit, neutral) and _is_ancestor(neutral, "HEAD")):
            continue
        before = next((p for p in reached if _same(p, f"{neutral}^", paths) == 0), None)
        if before is not None:
            changed = _same(f"{neutral}^", neutral, paths) == 1
            reached[neutral] = reached[before] + ([neutral] if changed else [])
            if _same(neutral, None, paths) == 0:
                return reached[neutral]
    return None


def _code_changes(jobs: list[tuple[str, str, str, str]]) -> dict[str, list[str] | None]:
    """Per revision of ``jobs``' (revision, env, experiment, method): ``_neutral_crossed`` over its jobs (None
    where any job's ``job_result_paths`` changed otherwise); empty without a git executable."""
    changes: dict[str, list[str] | None] = {}
    try:
        for revision, env, experiment, method in sorted(set(jobs)):
            if revision in changes and changes[revision] is None:
                continue
            crossed = _neutral_crossed(revision, job_result_paths(env, experiment, method))
            earlier = changes.get(revision, [])
            changes[revision] = None if crossed is None else earlier + [c for c in crossed if c not in earlier]
    except OSError:
        return {}
    return changes


def stale_revisions(jobs: list[tuple[str, str, str, str]]) -> list[str]:
    """Of ``jobs``' (revision, env, experiment, method), the revisions (as given) at which a job's
    ``job_result_paths`` differed from this checkout's files by more than ``RESULT_NEUTRAL_COMMITS``. A revision
    this checkout cannot compare (``unknown``, not in its history, no git here) is left out: nothing is claimed."""
    return [revision for revision, crossed in _code_changes(jobs).items() if crossed is None]


def neutral_commits(jobs: list[tuple[str, str, str, str]]) -> list[str]:
    """The ``RESULT_NEUTRAL_COMMITS`` that changed the code of current ``jobs`` since their revisions."""
    crossed = {c for found in _code_changes(jobs).values() if found for c in found}
    return [commit for commit in RESULT_NEUTRAL_COMMITS if commit in crossed]


def rerecorded_demonstrations(records: list[JobRecord]) -> list[str]:
    """One line per platform and code revision that re-recorded demonstrations this report reads (reward
    recovery): the originals of those jobs were not kept (``irlbench.demos.Rerecording``)."""
    read = [r for r in records if r.expert_states is not None]
    rerecorded = Counter((r.rerecorded.platform, r.rerecorded.code_revision) for r in read if r.rerecorded)
    return [
        f"Demonstrations re-recorded: {n} of the {len(read)} jobs whose demonstrations this report reads (reward "
        f"recovery) trained on demonstrations that were not kept; the report reads the scripted expert's recording "
        f"of the same env, count and seed, made with irlbench {revision[:7]} on {platform}, which may differ from "
        f"the originals (another BLAS kernel or mujoco version: last-bit differences that the expert's closed loop "
        f"can grow to millimetres, docs/protocol.md): each job's `{RERECORDED_FILE}` has both checksums."
        for (platform, revision), n in sorted(rerecorded.items())
    ]


NOT_RECORDED = "not recorded"  # summaries before version 3 kept no versions or platform
PLATFORM_COLUMNS = ("cpu", "os", "blas", "openblas_coretype")
PROVENANCE_COLUMNS = ("env", "python", *RESULT_PACKAGES, *PLATFORM_COLUMNS, "n_jobs")


def _blas(libraries: list[dict]) -> str:
    fields = ("internal_api", "version", "architecture")
    return "; ".join(" ".join(str(lib.get(field)) for field in fields) for lib in libraries)


def provenance_row(summary: JobSummary) -> dict[str, str]:
    """A job's package versions and platform as strings (``NOT_RECORDED`` throughout for a summary before v3)."""
    if not summary.packages:
        return {"env": summary.env, **dict.fromkeys(PROVENANCE_COLUMNS[1:-1], NOT_RECORDED)}
    platform = summary.platform
    return {
        "env": summary.env,
        **{name: summary.packages.get(name, NOT_RECORDED) for name in ("python", *RESULT_PACKAGES)},
        "cpu": platform.get("cpu", NOT_RECORDED),
        "os": platform.get("os", NOT_RECORDED),
        "blas": _blas(platform.get("blas", [])),
        "openblas_coretype": platform.get("openblas_coretype") or "unset",
    }


def provenance_table(summaries: list[JobSummary]) -> pd.DataFrame:
    """Per env, each distinct combination of package versions and platform with its number of jobs."""
    rows = pd.DataFrame([provenance_row(s) for s in summaries], columns=list(PROVENANCE_COLUMNS[:-1]))
    keys = list(PROVENANCE_COLUMNS[:-1])
    return rows.groupby(keys, sort=True).size().rename("n_jobs").reset_index()[list(PROVENANCE_COLUMNS)]


def provenance_line(table: pd.DataFrame) -> str:
    """The report's one line on ``provenance.csv``."""
    n_jobs = int(table["n_jobs"].sum())
    unrecorded = int(table.loc[table["python"] == NOT_RECORDED, "n_jobs"].sum())
    recorded = table[table["python"] != NOT_RECORDED]
    if recorded.empty:
        return (
            f"Package versions and platform (`provenance.csv`): {NOT_RECORDED} for any of the {n_jobs} jobs "
            "(their summary.json predates summary_version 3)."
        )
    line = (
        f"Package versions and platform (`provenance.csv`): {len(recorded)} distinct combination"
        f"{'' if len(recorded) == 1 else 's'} over {n_jobs - unrecorded} of {n_jobs} jobs"
    )
    if unrecorded:
        line += f"; {unrecorded} jobs ran before summary.json recorded them ({NOT_RECORDED})"
    return line + "."
