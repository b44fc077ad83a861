"""Sweeps: parallel (joblib) and submitit launchers, the report at the end, failed jobs, resuming."""

import os
import subprocess
import sys

import pandas as pd
import pytest

from irlbench.summary import JobSummary
from tests.conftest import REPO

pytestmark = pytest.mark.slow  # multirun sweeps of CLI training jobs
UPDATE_STATS = {"texb": "loss_total", "gail": "loss_disc", "exbal": "exbal_iteration", "twcirl": "loss_mse"}


def multirun(*overrides: str, sweep_dir, cwd) -> subprocess.CompletedProcess:
    args = [
        sys.executable,
        "-m",
        "irlbench.run",
        "-m",
        "experiment=smoke",
        f"hydra.sweep.dir={sweep_dir}",
        f"demos.cache_dir={sweep_dir.parent / 'demos'}",
        *overrides,
    ]
    proc = subprocess.run(
        args, cwd=cwd, check=False, capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(REPO)}
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc


def summaries(sweep_dir) -> list[dict]:
    """Every job's summary.json below ``sweep_dir``, loaded through its typed record, as dicts."""
    return [JobSummary.load(p).to_dict() for p in sorted(sweep_dir.glob("**/summary.json"))]


def test_submitit_local_launcher_runs_a_job(tmp_path):
    sweep = tmp_path / "sweep"
    multirun("hydra/launcher=submitit_local", "method=oracle", "seed=0", sweep_dir=sweep, cwd=tmp_path)
    assert [s["status"] for s in summaries(sweep)] == ["ok"]


def test_a_failed_job_neither_stops_the_sweep_nor_the_report_and_reruns_resume(tmp_path):
    sweep, missing = tmp_path / "sweep", tmp_path / "missing.npz"
    # Two jobs: one records its own demos, the other is pointed at a file that does not exist.
    multirun("hydra/launcher=basic", "method=oracle", f"demos.path=null,{missing}", sweep_dir=sweep, cwd=tmp_path)
    by_status = {s["status"]: s for s in summaries(sweep)}
    assert set(by_status) == {"ok", "failed"}
    assert "missing.npz" in by_status["failed"]["error"]
    assert "failed" in (sweep / "report" / "report.md").read_text()

    finished = next(p for p in sweep.glob("**/summary.json") if JobSummary.load(p).ok)
    before = finished.read_text()
    proc = multirun(
        "hydra/launcher=basic", "method=oracle", f"demos.path=null,{missing}", sweep_dir=sweep, cwd=tmp_path
    )
    assert "already finished" in proc.stdout + proc.stderr
    assert finished.read_text() == before  # the finished job was kept, not redone


def test_all_five_methods_in_one_parallel_sweep_write_every_artifact_and_its_report(tmp_path):
    from irlbench.trainer import ARTIFACTS

    sweep = tmp_path / "sweep"
    multirun(
        "hydra/launcher=joblib_local",
        "hydra.launcher.n_jobs=2",
        "method=texb,gail,exbal,twcirl,oracle",
        "env=pendulum",
        "seed=0",
        sweep_dir=sweep,
        cwd=tmp_path,
    )
    report = (sweep / "report" / "report.md").read_text()
    assert all(name in report for name in ("texb", "gail", "exbal", "twcirl", "oracle"))
    assert (sweep / "report" / "final_performance.csv").is_file()
    done = {s["method"]: s for s in summaries(sweep)}
    assert sorted(done) == ["exbal", "gail", "oracle", "texb", "twcirl"]
    assert all(s["status"] == "ok" for s in done.values())
    for job in sweep.glob("**/summary.json"):
        assert all((job.parent / name).is_file() for name in ARTIFACTS), job.parent
    # The smoke budget updates each learned reward at least twice (conf/experiment/smoke.yaml): the rows
    # at 4,096 and 8,192 hold the stats of two different updates.
    for method, column in UPDATE_STATS.items():
        rows = pd.read_csv(next(sweep.glob(f"**/*method={method}*/metrics.csv")))
        assert rows["timesteps"].tolist() == [0, 4096, 8192], method
        first, second = rows[column].iloc[1], rows[column].iloc[2]
        assert pd.notna(first) and pd.notna(second) and first != second, (method, rows[column].tolist())
