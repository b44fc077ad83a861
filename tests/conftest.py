"""Shared test setup: one torch thread, the local menagerie, and a CLI runner with tiny budgets.

Without the TIAGo++ model on this machine (no ``MENAGERIE_ROOT`` tree holding it, not in
mujoco-menagerie's download cache), nothing downloads it: ``MENAGERIE_BASE_URL`` points to a folder that
does not exist, so a load fails at once (mujoco-menagerie would otherwise try the network, up to 3 x 60 s),
and a test that fails on that missing model, in-process or in a child process, is reported as skipped
with the reason.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import torch

REPO = Path(__file__).resolve().parents[1]
LOCAL_MENAGERIE = REPO.parent / "shared" / "menagerie"
if LOCAL_MENAGERIE.is_dir():
    os.environ.setdefault("MENAGERIE_ROOT", str(LOCAL_MENAGERIE))
TIAGO_MODEL = "pal_tiago_dual"
TIAGO_UNAVAILABLE = "the TIAGo++ model could not be loaded"  # irlbench.envs.tiago_reach.TiagoModelUnavailableError


def tiago_model_available() -> bool:
    """Whether mujoco-menagerie finds the TIAGo++ model without any download (its ``Cache.resolve`` order:
    the ``MENAGERIE_ROOT`` tree where set, else the published download cache)."""
    import mujoco_menagerie

    cache = mujoco_menagerie.Cache()
    if cache.root is not None:
        return (cache.root / TIAGO_MODEL).is_dir()
    return cache.is_cached(mujoco_menagerie.get(TIAGO_MODEL))


TIAGO_MODEL_AVAILABLE = tiago_model_available()
TIAGO_SKIP_REASON = (
    f"the TIAGo++ model ({TIAGO_MODEL}) is not on this machine and tests never download it: set MENAGERIE_ROOT "
    "to a mujoco-menagerie tree holding it, or fetch it once (python -m mujoco_menagerie prefetch pal_tiago_dual)"
)
if not TIAGO_MODEL_AVAILABLE:
    os.environ["MENAGERIE_BASE_URL"] = (REPO / ".no-menagerie-downloads-in-tests").as_uri()
os.environ.setdefault("WANDB_MODE", "offline")
os.environ.setdefault("OMP_NUM_THREADS", "1")
torch.set_num_threads(1)


def pytest_configure(config):
    config.addinivalue_line("markers", "needs_tiago_model: skipped (naming why) where the TIAGo++ model is not here")


def pytest_collection_modifyitems(config, items):
    """Tests that cannot show the model's absence in their failure (an entry point that reports it as
    its one-line error and exit 2) say they need it."""
    if not TIAGO_MODEL_AVAILABLE:
        for item in items:
            if item.get_closest_marker("needs_tiago_model"):
                item.add_marker(pytest.mark.skip(reason=TIAGO_SKIP_REASON))


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """A failure caused by the missing TIAGo model (its one-line error: raised, in the failure's text, or
    printed by an entry point) is a skip naming why; with the model present every failure stays a failure."""
    outcome = yield
    report = outcome.get_result()
    if TIAGO_MODEL_AVAILABLE or not report.failed or call.excinfo is None:
        return
    if any(TIAGO_UNAVAILABLE in text for text in (str(call.excinfo.value), str(report.longrepr), report.capstderr)):
        report.outcome = "skipped"
        report.longrepr = (str(item.path), item.location[1] or 0, f"Skipped: {TIAGO_SKIP_REASON}")


def run_cli(*overrides: str, cwd: Path, check: bool = True) -> subprocess.CompletedProcess:
    """``python -m irlbench.run`` as a user would type it, smoke budget unless overridden."""
    args = [sys.executable, "-m", "irlbench.run", "experiment=smoke", "progress_bar=false", *overrides]
    proc = subprocess.run(
        args, cwd=cwd, check=False, capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(REPO)}
    )
    if check and proc.returncode != 0:
        raise AssertionError(f"{' '.join(args)} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}")
    return proc


@pytest.fixture
def cli(tmp_path):
    """Run the CLI in a temp folder; each call gets its own run dir, returned with the result."""
    counter = iter(range(1000))

    def _run(*overrides: str, check: bool = True):
        run_dir = tmp_path / f"run{next(counter)}"
        proc = run_cli(
            f"hydra.run.dir={run_dir}", f"demos.cache_dir={tmp_path / 'demos'}", *overrides, cwd=tmp_path, check=check
        )
        return run_dir, proc

    return _run


def read_summary(run_dir: Path) -> dict:
    """The job's summary.json through its typed record (``irlbench.summary.JobSummary``), as a dict."""
    from irlbench.summary import JobSummary

    return JobSummary.load(run_dir).to_dict()
