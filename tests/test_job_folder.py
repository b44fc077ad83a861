"""A job folder is never overwritten or left half written by accident: another config's finished job is refused,
an interrupted job (Ctrl-C, SIGTERM) records why and leaves no result file, and a resumed sweep reruns it."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest
from omegaconf import OmegaConf

from irlbench.errors import InputError
from irlbench.summary import JobSummary
from irlbench.trainer import Job, JobInterrupted, config_hash, finished_summary
from tests.conftest import REPO
from tests.helpers import compose_run


def finished_job(job_dir, run, status="ok"):
    """A job folder as a finished ``run`` leaves it (summary and config.yaml), without training."""
    job = Job(run, job_dir)
    job.summary.status = status
    job_dir.mkdir(parents=True)
    (job_dir / "config.yaml").write_text(OmegaConf.to_yaml(OmegaConf.structured(run)))
    job.summary.save(job_dir)
    return job.summary


@pytest.mark.parametrize("status", ["ok", "diverged"])
def test_a_finished_job_of_another_config_is_refused_in_one_line_naming_both(tmp_path, status):
    earlier = compose_run("seed=3", "method.alpha=0.3")
    finished_job(tmp_path / "job", earlier, status)
    run = compose_run("seed=4")
    with pytest.raises(InputError) as caught:
        finished_summary(tmp_path / "job", run)
    message = str(caught.value)
    assert "\n" not in message and "overwrite=true" in message
    assert config_hash(earlier) in message and config_hash(run) in message
    assert "(they differ in method.alpha, seed)" in message
    assert finished_summary(tmp_path / "job", compose_run("seed=4", "overwrite=true")) is None


def test_the_same_config_is_skipped_and_an_unfinished_job_of_another_is_replaced(tmp_path):
    run = compose_run("seed=3")
    finished_job(tmp_path / "same", run)
    assert finished_summary(tmp_path / "same", compose_run("seed=3", "progress_bar=true")).ok  # neutral keys
    for status in ("failed", "interrupted"):
        finished_job(tmp_path / status, run, status)
        assert finished_summary(tmp_path / status, compose_run("seed=4")) is None
        assert finished_summary(tmp_path / status, run) is None  # not a result: a resumed sweep reruns it


def interrupt_at_first_rollout_end(monkeypatch, how: str) -> None:
    def on_rollout_end(self):
        if how == "sigterm":
            os.kill(os.getpid(), signal.SIGTERM)  # as a launcher stops a job; the handler raises right here
        raise KeyboardInterrupt

    monkeypatch.setattr(Job, "on_rollout_end", on_rollout_end)


@pytest.mark.slow
@pytest.mark.parametrize("how", ["ctrl-c", "sigterm"])
def test_an_interrupted_job_records_why_and_leaves_no_result_file(tmp_path, monkeypatch, how):
    job_dir = tmp_path / "job"
    job_dir.mkdir()
    for name in ("metrics.csv", "policy.zip", "reward.pt"):  # an earlier run's results
        (job_dir / name).write_text("earlier")
    interrupt_at_first_rollout_end(monkeypatch, how)
    before = signal.getsignal(signal.SIGTERM)
    run = compose_run(f"demos.cache_dir={tmp_path / 'demos'}")
    with pytest.raises(JobInterrupted if how == "sigterm" else KeyboardInterrupt):
        Job(run, job_dir).execute()
    assert signal.getsignal(signal.SIGTERM) == before
    summary = JobSummary.load(job_dir)
    assert summary.status == "interrupted" and not summary.ok and summary.final is None
    expected = "SIGTERM received" if how == "sigterm" else "KeyboardInterrupt"
    assert summary.error.startswith(expected) and "at 1024 env steps" in summary.error, summary.error
    left = {p.name for p in job_dir.iterdir()}
    assert {"summary.json", "config.yaml"} <= left <= {"summary.json", "config.yaml", "git.diff"}, left
    assert finished_summary(job_dir, run) is None  # a resumed sweep reruns it


@pytest.mark.slow
def test_ctrl_c_on_the_cli_exits_130_in_one_line_with_the_job_recorded_as_interrupted(tmp_path):
    job_dir = tmp_path / "job"
    args = [sys.executable, "-m", "irlbench.run", "experiment=smoke", "progress_bar=false", f"hydra.run.dir={job_dir}"]
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    # SIGINT's default action in the job, whatever the test runner's: a shell's background job ignores SIGINT, its
    # children inherit an ignored signal, and Python then raises no KeyboardInterrupt; a handled one is reset by exec
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        proc = subprocess.Popen(args, cwd=tmp_path, env=env, stderr=subprocess.PIPE, text=True)
    finally:
        signal.signal(signal.SIGINT, previous)
    deadline = time.monotonic() + 120
    while not (job_dir / "partial" / "metrics.csv").is_file() and time.monotonic() < deadline:
        time.sleep(0.2)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr[-2000:]
    assert (
        stderr.strip().splitlines()[-1]
        == f"irlbench: interrupted (KeyboardInterrupt): recorded in {job_dir}/summary.json"
    )
    summary = JobSummary.load(job_dir)
    assert summary.status == "interrupted" and summary.error.startswith("KeyboardInterrupt")
    assert not (job_dir / "metrics.csv").exists() and not (job_dir / "partial").exists()
