"""What made a job: versions and platform in summary.json (version 3), older summaries still load, the report's
provenance.csv, and a dirty checkout refused or recorded. No training."""

from __future__ import annotations

import importlib.metadata
import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from irlbench import origin
from irlbench.errors import InputError
from irlbench.report.load import load_records
from irlbench.report.provenance import NOT_RECORDED, provenance_table
from irlbench.report.summary import summary_lines
from irlbench.report.tables import compute_tables
from irlbench.summary import JobSummary
from tests.conftest import REPO
from tests.test_report_records import make_job


def test_a_pendulum_job_records_versions_and_platform_without_importing_mujoco(tmp_path):
    probe = (
        "import json, sys\n"
        "from tests.helpers import compose_run\n"
        "from irlbench.trainer import Job\n"
        f"summary = Job(compose_run('demos.cache_dir={tmp_path}'), {str(tmp_path / 'job')!r}).summary\n"
        "print(json.dumps({'mujoco_imported': 'mujoco' in sys.modules, 'packages': summary.packages,"
        " 'platform': summary.platform, 'version': summary.summary_version}))\n"
    )
    proc = subprocess.run([sys.executable, "-c", probe], cwd=REPO, capture_output=True, text=True, check=True)
    recorded = json.loads(proc.stdout.strip().splitlines()[-1])
    assert recorded["version"] == 3 and not recorded["mujoco_imported"]
    assert recorded["packages"]["mujoco"] == importlib.metadata.version("mujoco")
    assert recorded["packages"]["stable-baselines3"] == importlib.metadata.version("stable-baselines3")
    assert set(recorded["packages"]) == {"python", *origin.RESULT_PACKAGES}
    platform = recorded["platform"]
    assert platform["cpu"] and platform["os"] and "openblas_coretype" in platform
    assert platform["blas"] and all(lib["internal_api"] and lib["version"] for lib in platform["blas"])


@pytest.mark.parametrize("version", [1, 2])
def test_summaries_of_versions_1_and_2_load_with_nothing_recorded(tmp_path, version):
    saved = JobSummary.load(make_job(tmp_path / "job", "texb", 0, [-50.0])).to_dict()
    old = {k: v for k, v in saved.items() if k not in ("packages", "platform")} | {"summary_version": version}
    loaded = JobSummary.from_dict(old)
    assert loaded.packages == {} and loaded.platform == {} and loaded.summary_version == version
    assert loaded.status == "ok" and loaded.final_return == -50.0


def test_provenance_csv_counts_each_combination_and_says_not_recorded_for_older_jobs(tmp_path):
    packages = dict.fromkeys(("python", *origin.RESULT_PACKAGES), "1.0") | {"torch": "2.13.0"}
    blas = [{"internal_api": "openblas", "version": "0.3.30", "architecture": "Haswell"}]
    platform = {"cpu": "CPU A", "os": "Linux", "blas": blas, "openblas_coretype": None}
    for seed, coretype in enumerate((None, None, "SandyBridge")):
        job = make_job(tmp_path / f"texb_{seed}", "texb", seed, [-50.0 - seed])
        summary = JobSummary.load(job)
        replace(summary, packages=packages, platform={**platform, "openblas_coretype": coretype}).save(job)
    make_job(tmp_path / "gail_0", "gail", 0, [-70.0])  # as a version-2 job: nothing recorded
    table = provenance_table([r.summary for r in load_records([tmp_path])])
    unrecorded = table[table["python"] == NOT_RECORDED]
    assert unrecorded["n_jobs"].tolist() == [1] and (unrecorded.drop(columns=["env", "n_jobs"]) == NOT_RECORDED).all(
        None
    )
    kernels = dict(zip(table["openblas_coretype"], table["n_jobs"]))
    assert kernels == {NOT_RECORDED: 1, "unset": 2, "SandyBridge": 1}
    assert set(table["blas"]) == {NOT_RECORDED, "openblas 0.3.30 Haswell"}
    assert set(table.loc[table["python"] != NOT_RECORDED, "torch"]) == {"2.13.0"}
    tables = compute_tables(load_records([tmp_path]), reps=200)
    line = next(line for line in summary_lines(tables) if "provenance.csv" in line)
    assert "2 distinct combinations over 3 of 4 jobs" in line and "1 jobs ran before" in line


def test_an_interrupted_job_is_counted_and_listed_among_the_problems(tmp_path):
    make_job(tmp_path / "texb_0", "texb", 0, [-50.0])
    job = make_job(tmp_path / "texb_1", "texb", 1, [-60.0])
    summary = JobSummary.load(job)
    replace(summary, status="interrupted", final=None, error="SIGTERM received at 2048 env steps").save(job)
    (job / "metrics.csv").unlink()
    tables = compute_tables(load_records([tmp_path]), reps=200)
    assert tables.problems["status"].tolist() == ["interrupted"]
    lines = summary_lines(tables)
    assert lines[0] == "2 jobs: 1 ok, 0 diverged, 0 failed, 1 interrupted."
    assert "1 job did not finish (errors in section 1): texb on pendulum, seed 1 (interrupted)." in lines
    assert tables.problems["error"].tolist() == ["SIGTERM received at 2048 env steps"]  # section 1's table
    assert tables.final_performance["n"].tolist() == [1]  # not ok: in no statistic


def git_checkout(root: Path) -> Path:
    def git(*args):
        subprocess.run(["git", *args], cwd=root, check=True, capture_output=True)

    root.mkdir()
    git("init", "-q")
    (root / "a.py").write_text("a = 1\n")
    (root / "b.py").write_text("b = 1\n")
    git("add", ".")
    git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "init")
    return root


def test_a_dirty_checkout_is_refused_in_one_line_unless_recorded(tmp_path, monkeypatch):
    checkout = git_checkout(tmp_path / "repo")
    monkeypatch.setattr(origin, "REPO", checkout)
    origin.check_clean_tree("refuse")  # clean: runs
    assert not origin.git_revision().endswith("+dirty")
    (checkout / "a.py").write_text("a = 2\n")
    (checkout / "b.py").write_text("b = 2\n")
    (checkout / "untracked.py").write_text("")  # not code any job runs: not counted
    with pytest.raises(InputError) as caught:
        origin.check_clean_tree("refuse")
    message = str(caught.value)
    assert "\n" not in message and message.startswith("2 tracked files of ") and "dirty_tree=record" in message
    origin.check_clean_tree("record")
    assert origin.git_revision().endswith("+dirty") and "+a = 2" in origin.git_diff()


def test_an_archived_jobs_rewritten_files_leave_the_checkout_clean_but_what_jobs_read_does_not(tmp_path, monkeypatch):
    """tiago_push.sh archives a sweep into reports/data before its next sweep starts with dirty_tree=refuse."""
    checkout = git_checkout(tmp_path / "repo")
    job, expert = checkout / "reports" / "data" / "sweep" / "env=x,seed=0", checkout / "reports" / "data" / "expert"
    for folder, files in ((job, ("summary.json", "policy.zip", "robustness.csv")), (expert, ("policy.zip",))):
        folder.mkdir(parents=True)
        for name in files:
            (folder / name).write_text("1\n")
    subprocess.run(["git", "add", "."], cwd=checkout, check=True)
    commit = ["git", "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "data"]
    subprocess.run(commit, cwd=checkout, check=True)
    monkeypatch.setattr(origin, "REPO", checkout)
    (job / "policy.zip").unlink()  # the pictured-only archive drops it
    (job / "robustness.csv").write_text("2\n")
    origin.check_clean_tree("refuse")
    assert not origin.git_revision().endswith("+dirty") and origin.git_diff() == ""
    (expert / "policy.zip").write_text("2\n")  # an input of jobs (demos.expert): counted
    (checkout / "a.py").write_text("a = 2\n")
    assert origin.changed_files() == ["a.py", "reports/data/expert/policy.zip"]
    assert "robustness.csv" not in origin.git_diff() and "+a = 2" in origin.git_diff()


def test_a_sweep_from_a_dirty_checkout_stops_before_its_first_job(tmp_path, monkeypatch, capsys):
    from omegaconf import OmegaConf

    checkout = git_checkout(tmp_path / "repo")
    monkeypatch.setattr(origin, "REPO", checkout)
    (checkout / "a.py").write_text("a = 2\n")
    callback = origin.RefuseDirtyTree()
    callback.on_multirun_start(OmegaConf.create({"dirty_tree": "record"}))
    with pytest.raises(SystemExit) as caught:
        callback.on_multirun_start(OmegaConf.create({"dirty_tree": "refuse"}))
    assert caught.value.code == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line.startswith("irlbench: 1 tracked file of ") and "(a.py)" in line


def test_every_sweep_script_that_archives_into_reports_data_refuses_a_dirty_tree():
    for script in sorted((REPO / "multirun_scripts").glob("*.sh")):
        text = script.read_text()
        for command in ("python -m irlbench.run -m ", "python -m irlbench.transfer "):
            if "reports/data" in text and command in text:
                assert text.count(command) == text.count(command + "dirty_tree=refuse "), script.name
