"""Studies: an interrupted study resumes with no trial lost or run twice, two workers share one study
to exactly n_trials, failed jobs are FAIL trials (never scores), and the export is a Hydra option."""

from __future__ import annotations

import dataclasses
import math
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import optuna
import pytest
from hydra import compose, initialize_config_dir
from optuna.trial import TrialState

import irlbench.tune.objective as objective_module
from irlbench.config import to_run_config
from irlbench.errors import ConfigError
from irlbench.evaluation import PROTOCOL_VERSION
from irlbench.run import config_dir
from irlbench.summary import JobSummary, ReferenceLevels
from irlbench.tune.budget import JOB_STATUS, counts_in_budget
from irlbench.tune.export import export
from irlbench.tune.study import open_storage, run_study
from tests.conftest import REPO
from tests.test_tune import compose_tune

# A trial: one twcirl job of one PPO rollout (1,024 env steps) on one seed, 2 evaluation episodes (~2 s).
TINY = (
    "method=twcirl",
    "experiment=smoke",
    "experiment.total_timesteps=1024",
    "experiment.eval_every=1024",
    "experiment.n_eval_episodes=2",
    "experiment.n_final_eval_episodes=2",
    "method.update_every=1024",
)
optuna.logging.set_verbosity(optuna.logging.WARNING)


# ``python -m irlbench.tune`` whose process kills itself (SIGKILL, as a node that dies) once trial
# ``sys.argv[1]`` has drawn its parameters and is RUNNING in the storage, before its job starts.
DIES_AT_TRIAL = """
import os, runpy, signal, sys
import irlbench.tune.objective as objective
die_at, run_job = int(sys.argv.pop(1)), objective.Objective.run_job
def run_job_or_die(self, trial, *args, **kwargs):
    if trial.number == die_at:
        os.kill(os.getpid(), signal.SIGKILL)
    return run_job(self, trial, *args, **kwargs)
objective.Objective.run_job = run_job_or_die
runpy.run_module("irlbench.tune", run_name="__main__", alter_sys=True)
"""


def start_tune(tmp_path: Path, *overrides: str, worker: int = 0, dies_at_trial: int | None = None) -> subprocess.Popen:
    entry = ["-m", "irlbench.tune"] if dies_at_trial is None else ["-c", DIES_AT_TRIAL, str(dies_at_trial)]
    args = [
        sys.executable,
        *entry,
        *TINY,
        "tune.seeds=[100]",
        f"tune.storage=sqlite:///{tmp_path / 'study.db'}",
        f"demos.cache_dir={tmp_path / 'demos'}",
        f"tune.worker={worker}",
        *overrides,
    ]
    log = open(tmp_path / f"worker{worker}.log", "a")  # noqa: SIM115  (closed with the process)
    return subprocess.Popen(
        args, cwd=tmp_path, stdout=log, stderr=subprocess.STDOUT, env={**os.environ, "PYTHONPATH": str(REPO)}
    )


def finish(proc: subprocess.Popen, tmp_path: Path, worker: int = 0, status: int = 0) -> None:
    assert proc.wait(timeout=600) == status, (tmp_path / f"worker{worker}.log").read_text()[-3000:]


def load(tmp_path: Path, name: str = "pendulum-twcirl") -> optuna.Study:
    return optuna.load_study(study_name=name, storage=f"sqlite:///{tmp_path / 'study.db'}")


@pytest.mark.slow
def test_an_interrupted_study_resumes_with_no_trial_lost_or_repeated(tmp_path):
    settings = ("tune.n_trials=3", "tune.heartbeat_interval=1", "tune.grace_period=2")
    finish(start_tune(tmp_path, *settings, dies_at_trial=1), tmp_path, status=-signal.SIGKILL)
    first = {t.number: t for t in load(tmp_path).trials}
    assert sorted(first) == [0, 1] and first[0].state == TrialState.COMPLETE
    interrupted = 1
    assert first[interrupted].state == TrialState.RUNNING and first[interrupted].params  # what a dead process leaves
    time.sleep(2.5)  # past the grace period since the dead process's last heartbeat: trial 1 is stale

    finish(start_tune(tmp_path, *settings), tmp_path)
    trials = load(tmp_path).trials
    kept = trials[0]
    assert (kept.state, kept.value, kept.datetime_complete) == (
        TrialState.COMPLETE,
        first[0].value,
        first[0].datetime_complete,
    )
    killed = trials[interrupted]
    assert killed.state == TrialState.FAIL and JOB_STATUS not in killed.user_attrs  # interrupted: not in the budget
    retries = [t for t in trials if t.system_attrs.get("failed_trial") == interrupted]
    assert len(retries) == 1 and retries[0].params == killed.params and retries[0].state == TrialState.COMPLETE
    counted = [t for t in trials if counts_in_budget(t)]
    assert len(counted) == 3 and all(t.state == TrialState.COMPLETE for t in counted)
    assert not [t for t in trials if t.state in (TrialState.RUNNING, TrialState.WAITING)]
    assert len({tuple(sorted(t.params.items())) for t in counted}) == 3  # three different configurations
    # the retry reused its original's folder; every counted trial has its own finished job
    folders = {
        t.number: tmp_path / "tuning" / "pendulum-twcirl" / f"trial{t.system_attrs.get('failed_trial', t.number)}"
        for t in counted
    }
    assert len(set(folders.values())) == 3 and all((f / "seed100" / "summary.json").is_file() for f in folders.values())


@pytest.mark.slow
def test_two_workers_share_one_study_and_stop_at_n_trials(tmp_path):
    # n_trials odd: workers that run in step both ask for the last trial at once, and only one may have it
    workers = [
        start_tune(tmp_path, "tune.n_trials=3", f"demos.cache_dir={tmp_path / f'demos{w}'}", worker=w) for w in (0, 1)
    ]
    for w, proc in enumerate(workers):
        finish(proc, tmp_path, w)
    trials = load(tmp_path).trials
    complete = [t for t in trials if t.state == TrialState.COMPLETE]
    assert len(complete) == 3 and sum(counts_in_budget(t) for t in trials) == 3
    assert len({tuple(sorted(t.params.items())) for t in complete}) == 3  # the workers sampled apart
    others = [t for t in trials if t.state != TrialState.COMPLETE]  # at most surplus trials, which drew nothing
    assert all(t.state == TrialState.PRUNED and t.user_attrs.get("surplus") and not t.params for t in others)


class FakeJob:
    """Stands in for irlbench.trainer.Job: a diverged job where method.alpha > 0.05, else a return growing
    with alpha (expert -100, random -1100: normalized score = alpha * 10)."""

    def __init__(self, run, out_dir, overrides=None):
        self.run = run

    def execute(self) -> JobSummary:
        alpha = self.run.method.alpha
        summary = JobSummary(
            method="twcirl",
            env="pendulum",
            gym_id="Pendulum-v1",
            seed=self.run.seed,
            experiment="smoke",
            config_hash="0123456789abcdef",
            overrides=[],
            git_revision="unknown",
            protocol_version=PROTOCOL_VERSION,
            requested_total_timesteps=1024,
            total_timesteps=1024,
        )
        if alpha > 0.05:
            return dataclasses.replace(
                summary, status="diverged", error="non-finite TW-CIRL reward loss at timestep 1024"
            )
        return dataclasses.replace(
            summary,
            status="ok",
            final={"eval_return_mean": -1100 + 10_000 * alpha},
            reference=ReferenceLevels(
                expert_return_mean=-100.0,
                expert_success_rate=math.nan,
                random_return_mean=-1100.0,
                random_success_rate=math.nan,
            ),
        )


@pytest.fixture(scope="module")
def fake_study(tmp_path_factory):
    """A study of 8 trials in this process, on FakeJob (no training)."""
    folder = tmp_path_factory.mktemp("fake_study")
    tuning = compose_tune(
        *TINY,
        "tune.n_trials=8",
        "tune.n_startup_trials=8",
        "tune.seeds=[100,101]",
        f"tune.storage=sqlite:///{folder / 'study.db'}",
        f"tune.output_dir={folder / 'trials'}",
    )
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(objective_module, "Job", FakeJob)
        return run_study(tuning, overrides=list(TINY), command="python -m irlbench.tune (test)"), tuning


@pytest.mark.slow  # the 8-trial fake study (its fixture) takes over ~5 s
def test_diverged_jobs_are_failed_trials_and_scores_are_mean_normalized(fake_study):
    study, _ = fake_study
    assert len(study.trials) == 8 and all(counts_in_budget(t) for t in study.trials)
    for t in study.trials:
        alpha = t.params["method.alpha"]
        if alpha > 0.05:
            assert t.state == TrialState.FAIL and t.value is None
            assert t.user_attrs[JOB_STATUS] == "diverged" and "non-finite" in t.user_attrs["job_error"]
            assert t.user_attrs["job_seed"] == 100  # the first seed's job: the trial stops there
        else:
            assert t.state == TrialState.COMPLETE and t.value == pytest.approx(10 * alpha)
            assert t.user_attrs["score_seed100"] == t.user_attrs["score_seed101"] == pytest.approx(t.value)
    assert {t.state for t in study.trials} == {TrialState.FAIL, TrialState.COMPLETE}  # TPE's seed 0 draws both


@pytest.mark.slow  # the 8-trial fake study (its fixture) takes over ~5 s
def test_the_export_is_a_method_option_that_composes(fake_study, tmp_path):
    study, tuning = fake_study
    tuned, summary = export(study, tuning.tune.storage, conf_root=tmp_path / "conf", report_dir=tmp_path / "report")
    assert tuned == tmp_path / "conf" / "method" / "tuned" / "pendulum" / "twcirl.yaml"
    text = tuned.read_text()
    assert "defaults:\n  - twcirl_config\n  - _self_\n" in text and study.study_name in text and "git " in text
    # compose it inside a copy of conf/, as the committed tuned configs are (those take precedence over a searchpath)
    shutil.copytree(config_dir(), tmp_path / "repo_conf")
    shutil.copy(tuned, tmp_path / "repo_conf" / "method" / "tuned" / "pendulum" / "twcirl.yaml")
    with initialize_config_dir(config_dir=str(tmp_path / "repo_conf"), version_base="1.3"):
        cfg = compose("config", overrides=["method=tuned/pendulum/twcirl", "experiment=smoke"])
    method = to_run_config(cfg).method
    best = study.best_trial.params
    assert type(method).__name__ == "TwcirlConfig"
    assert {f"method.{k}": getattr(method, k) for k in tuning.tune.space} == best
    assert method.update_every == 1024  # the study's own (non-default) base value, kept
    report = summary.read_text()
    assert f"{study.best_value:.4f}" in report and "python -m irlbench.tune (test)" in report
    assert (summary.parent / "trials.csv").is_file() and (summary.parent / "param_importances.png").is_file()


@pytest.mark.slow
def test_the_export_goes_to_a_new_folder_unless_told_to_replace_the_committed_files(fake_study, tmp_path):
    tune = fake_study[1].tune
    committed_conf, committed_report = tmp_path / "conf", tmp_path / "reports" / "tuning"
    args = [
        sys.executable,
        "-m",
        "irlbench.tune.export",
        *TINY,
        "tune.seeds=[100,101]",
        f"tune.storage={tune.storage}",
        f"tune.output_dir={tune.output_dir}",
        f"tune.export_dir={tmp_path / 'export'}",
        f"tune.tuned_config_dir={committed_conf}",  # stand-ins for conf/ and reports/tuning/<study>
        f"tune.report_dir={committed_report}",
    ]
    tuned = Path("method") / "tuned" / "pendulum" / "twcirl.yaml"
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    subprocess.run(args, cwd=tmp_path, env=env, check=True, capture_output=True)
    assert (tmp_path / "export" / "conf" / tuned).is_file() and (
        tmp_path / "export" / "summary" / "summary.md"
    ).is_file()
    assert not committed_conf.exists() and not committed_report.exists()
    subprocess.run([*args, "tune.replace_committed=true"], cwd=tmp_path, env=env, check=True, capture_output=True)
    assert (committed_conf / tuned).is_file() and (committed_report / "summary.md").is_file()


def free_local_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on (bound, then released)."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def test_a_driverless_postgresql_storage_names_the_package_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "psycopg", None)  # as where the driver is not installed
    tuning = compose_tune(*TINY, "tune.storage=postgresql://tuner:s3cret@127.0.0.1:5433/studies")
    with pytest.raises(ConfigError) as caught:
        open_storage(tuning)
    message = str(caught.value)
    assert message.startswith("invalid config: tune.storage postgresql://tuner:***@127.0.0.1:5433/studies ")
    assert 'pip install "irlbench[postgres]"' in message and "s3cret" not in message and "\n" not in message


def test_an_unreachable_server_is_one_line_naming_the_url_without_its_password():
    port = free_local_port()
    tuning = compose_tune(*TINY, f"tune.storage=postgresql+psycopg://tuner:s3cret@127.0.0.1:{port}/studies")
    with pytest.raises(ConfigError, match=r"cannot connect: .*refused") as caught:
        open_storage(tuning)
    assert f"tune.storage postgresql+psycopg://tuner:***@127.0.0.1:{port}/studies: " in str(caught.value)
    assert "s3cret" not in str(caught.value) and "\n" not in str(caught.value)


@pytest.mark.slow
def test_the_cli_refuses_an_unreachable_storage_before_any_trial(tmp_path):
    port = free_local_port()
    proc = start_tune(tmp_path, f"tune.storage=postgresql://tuner@127.0.0.1:{port}/studies")
    finish(proc, tmp_path, status=2)
    output = (tmp_path / "worker0.log").read_text()
    assert output.count("\n") == 1 and f"postgresql://tuner@127.0.0.1:{port}/studies: cannot connect" in output
    assert not list(tmp_path.glob("tuning/*/trial*"))  # no trial folder: nothing ran
