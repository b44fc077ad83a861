"""What made a job: the irlbench checkout's git revision and diff, package versions and the platform.

Recorded in every ``summary.json`` (``packages``, ``platform``; summary version 3) so that a result that
does not reproduce can be traced to a library or a BLAS kernel. Versions are read from the installed
distributions' metadata: nothing here imports MuJoCo or any other package it names.
"""

from __future__ import annotations

import importlib.metadata
import os
import platform
import subprocess
from pathlib import Path

import threadpoolctl
from hydra.experimental.callback import Callback
from omegaconf import DictConfig

from irlbench.errors import InputError, fail

REPO = Path(__file__).resolve().parents[1]
# The distributions whose versions can change a job's numbers (constraints/reports-data.txt pins them).
RESULT_PACKAGES = (
    "torch",
    "numpy",
    "mujoco",
    "mink",
    "daqp",
    "stable-baselines3",
    "imitation",
    "gymnasium",
)
NOT_INSTALLED = "not installed"
GIT_DIFF = "git.diff"  # beside a job's summary.json where its checkout had uncommitted changes


def _git(*args: str) -> str:
    return subprocess.run(["git", *args], cwd=REPO, capture_output=True, text=True, check=True).stdout


def git_revision() -> str:
    """HEAD of the irlbench checkout, ``+dirty`` where tracked files differ from it; ``unknown`` without git."""
    try:
        revision = _git("rev-parse", "HEAD").strip()
        dirty = bool(changed_files())
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return revision + ("+dirty" if dirty else "")


ARCHIVES = "reports"  # where sweep scripts archive their jobs (reports/data/<sweep>/<job>/)


def changed_files() -> list[str]:
    """Tracked files of the irlbench checkout that differ from HEAD, except archived jobs' files: untracked files
    are no code a job runs, and a job folder below ``ARCHIVES`` (one whose ``summary.json`` is tracked) holds
    results, which a sweep script's own archive rewrites between its sweeps (tiago_push.sh archives each sweep
    before the next one starts). What jobs read from there stays counted: the demonstrations store (new files,
    named by their checksum, which each job records) and experts' folders hold no ``summary.json``."""
    changed = _git("diff", "HEAD", "--name-only").splitlines()
    summaries = _git("ls-files", "--", f"{ARCHIVES}/*summary.json").splitlines()
    job_dirs = {Path(summary).parent for summary in summaries}
    return [path for path in changed if not job_dirs.intersection(Path(path).parents)]


def git_diff() -> str:
    """``git diff HEAD`` of the irlbench checkout's ``changed_files``: what a ``+dirty`` revision held beyond its
    commit."""
    changed = changed_files()
    return _git("diff", "HEAD", "--", *changed) if changed else ""


def check_clean_tree(dirty_tree: str) -> None:
    """With ``dirty_tree=refuse`` (the scripts whose sweeps go to reports/data), a one-line ``InputError`` where
    tracked files of the checkout differ from HEAD; ``record`` lets such a job run and store its ``git.diff``."""
    if dirty_tree != "refuse":
        return
    try:
        changed = changed_files()
    except (OSError, subprocess.CalledProcessError):
        raise InputError(
            f"dirty_tree=refuse, but {REPO} is not a git checkout (or git is missing): its code cannot be recorded; "
            "pass dirty_tree=record to run anyway"
        ) from None
    if changed:
        raise InputError(
            f"{len(changed)} tracked file{'s' if len(changed) > 1 else ''} of {REPO} differ from HEAD "
            f"({', '.join(changed[:3])}{', ...' if len(changed) > 3 else ''}) and dirty_tree=refuse: commit them, "
            f"or pass dirty_tree=record to run anyway and store each job's {GIT_DIFF}"
        )


def package_versions() -> dict[str, str]:
    """Python's and each of ``RESULT_PACKAGES``' installed version (``NOT_INSTALLED`` where absent)."""
    versions = {"python": platform.python_version()}
    for name in RESULT_PACKAGES:
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = NOT_INSTALLED
    return versions


def cpu_model() -> str:
    """The CPU's model name (Linux's /proc/cpuinfo), else what the platform module knows."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def blas_libraries() -> list[dict[str, str | None]]:
    """The BLAS libraries loaded in this process (threadpoolctl): library, version and the kernel it chose.
    Call after numpy and torch are imported, so that theirs are loaded."""
    return [
        {key: info.get(key) for key in ("internal_api", "version", "architecture")}
        for info in threadpoolctl.threadpool_info()
        if info.get("user_api") == "blas"
    ]


def platform_info() -> dict:
    """CPU model, OS, the loaded BLAS libraries and ``OPENBLAS_CORETYPE`` (the kernel override) if set."""
    return {
        "cpu": cpu_model(),
        "os": platform.platform(),
        "blas": blas_libraries(),
        "openblas_coretype": os.environ.get("OPENBLAS_CORETYPE"),
    }


class RefuseDirtyTree(Callback):
    """Hydra callback (conf/config.yaml): a sweep with ``dirty_tree=refuse`` from a checkout with uncommitted
    changes stops with one line and exit 2 before its first job, in the launching process."""

    def on_multirun_start(self, config: DictConfig, **kwargs) -> None:
        try:
            check_clean_tree(config.dirty_tree)
        except InputError as exc:
            fail(exc)
