"""Reward transfer: the transfer method and ``python -m irlbench.transfer`` on one tiny smoke sweep
(texb and oracle, seed 0), then the report's transfer section."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import torch
import yaml

from irlbench.errors import ConfigError
from irlbench.report import build_report, curve_panels
from irlbench.summary import JobSummary
from tests.conftest import REPO
from tests.helpers import compose_run, standalone_reward
from tests.test_sweep import multirun, summaries

NO_REPORT = "~hydra.callbacks.report"  # the sweeps' own reports are tested elsewhere; here they only cost time


def transfer(sweep: Path, out: Path, *extra: str) -> subprocess.CompletedProcess:
    args = [
        sys.executable,
        "-m",
        "irlbench.transfer",
        str(sweep),
        "--out",
        str(out),
        f"demos.cache_dir={sweep.parent / 'demos'}",
        NO_REPORT,
        *extra,
    ]
    proc = subprocess.run(
        args, cwd=sweep.parent, capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(REPO)}, check=False
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc


@pytest.fixture(scope="module")
def sweeps(tmp_path_factory) -> tuple[Path, Path]:
    """The source sweep (2 methods x 1 seed) and its transfer sweep (default seed 100)."""
    tmp = tmp_path_factory.mktemp("transfer")
    sweep, out = tmp / "sweep", tmp / "sweep-transfer"
    multirun(
        "hydra/launcher=joblib_local",
        "hydra.launcher.n_jobs=2",
        "method=texb,oracle",
        "seed=0",
        NO_REPORT,
        sweep_dir=sweep,
        cwd=tmp,
    )
    transfer(sweep, out)
    return sweep, out


def job_of(sweep: Path, method: str) -> Path:
    return next(p.parent for p in sweep.glob("**/summary.json") if JobSummary.load(p).method == method)


@pytest.mark.slow
def test_one_transfer_job_per_source_with_the_new_seed_and_the_source_settings(sweeps):
    sweep, out = sweeps
    done = summaries(out)
    assert sorted((s["method"], s["method_details"]["source"]["method"], s["seed"]) for s in done) == [
        ("transfer", "oracle", 100),
        ("transfer", "texb", 100),
    ]
    assert all(s["status"] == "ok" for s in done)
    assert sorted(p.parent.name for p in out.glob("*/summary.json")) == ["oracle_src0_seed100", "texb_src0_seed100"]
    source, target = (
        yaml.safe_load((d / "config.yaml").read_text()) for d in (job_of(sweep, "texb"), out / "texb_src0_seed100")
    )
    for group in ("env", "experiment", "ppo"):
        assert target[group] == source[group], group


@pytest.mark.slow
def test_a_rerun_skips_the_finished_transfer_jobs(sweeps):
    sweep, out = sweeps
    before = {p: p.read_text() for p in out.glob("*/summary.json")}
    proc = transfer(sweep, out, "hydra/launcher=basic")  # basic: no worker processes to start for skipped jobs
    assert (proc.stdout + proc.stderr).count("already finished") == 2
    assert {p: p.read_text() for p in out.glob("*/summary.json")} == before


@pytest.mark.slow
def test_methods_selects_the_sources_and_an_absent_one_is_a_one_line_error(sweeps):
    sweep, out = sweeps
    proc = transfer(sweep, out, "--methods", "oracle", "hydra/launcher=basic")
    assert [line.split(" seed")[0] for line in proc.stdout.splitlines() if line.startswith("transfer:")] == [
        "transfer: oracle"
    ]
    assert (proc.stdout + proc.stderr).count("already finished") == 1
    absent = subprocess.run(
        [sys.executable, "-m", "irlbench.transfer", str(sweep), "--methods", "texb", "gail"],
        cwd=sweep.parent,
        capture_output=True,
        text=True,
        check=False,
        env={**os.environ, "PYTHONPATH": str(REPO)},
    )
    assert absent.returncode == 2 and absent.stderr.count("\n") == 1, absent.stderr
    assert "--methods gail: no finished job" in absent.stderr and "its methods: oracle, texb" in absent.stderr


@pytest.mark.slow
def test_summary_names_the_source(sweeps):
    sweep, out = sweeps
    source_dir = job_of(sweep, "texb")
    details = JobSummary.load(out / "texb_src0_seed100").method_details["source"]
    source = JobSummary.load(source_dir).to_dict()
    assert (details["method"], details["seed"], details["env"]) == ("texb", 0, "pendulum")
    assert Path(details["path"]) == source_dir.resolve() and details["config_hash"] == source["config_hash"]


@pytest.mark.slow
def test_the_transferred_reward_is_never_updated(sweeps):
    """The transfer job's saved reward (state_dict and TorchScript) is the source's, bit for bit."""
    sweep, out = sweeps
    source_dir, target_dir = job_of(sweep, "texb"), out / "texb_src0_seed100"
    before, after = (torch.load(d / "reward_model.pt") for d in (source_dir, target_dir))
    assert before.keys() == after.keys() and all(torch.equal(before[k], after[k]) for k in before)
    states = torch.randn(256, 3, generator=torch.Generator().manual_seed(0)) * 4
    with torch.no_grad():
        expected, got = (torch.jit.load(str(d / "reward.pt"))(states) for d in (source_dir, target_dir))
    assert torch.equal(expected, got)


def one_line_error(proc) -> str:
    assert proc.returncode == 2, proc.stderr[-2000:]
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    return lines[0]


@pytest.mark.slow
def test_a_mismatched_source_is_a_one_line_error_before_any_training(sweeps, cli, tmp_path):
    texb = job_of(sweeps[0], "texb")
    run_dir, proc = cli("method=transfer", f"method.reward='{texb}'", "env=tiago_reach", check=False)  # '=' in the path
    assert one_line_error(proc) == "irlbench: invalid config: method.reward comes from env pendulum, not tiago_reach"
    assert not (run_dir / "summary.json").exists()
    wide = standalone_reward(tmp_path / "wide", obs_dim=5)  # no summary beside it: the probe batch decides
    run_dir, proc = cli("method=transfer", f"method.reward={wide}", check=False)
    assert one_line_error(proc).startswith(
        "irlbench: invalid config: method.reward does not take env pendulum's observations of size 3"
    )
    assert not (run_dir / "summary.json").exists()
    _, proc = cli("method=transfer", check=False)
    assert "method.reward must be a job folder or a reward.pt file" in one_line_error(proc)
    corrupt = truncated_reward(tmp_path / "corrupt")
    run_dir, proc = cli("method=transfer", f"method.reward={corrupt}", check=False)
    assert one_line_error(proc).startswith(f"irlbench: invalid config: method.reward {corrupt} is not a TorchScript")
    written = {p.name for p in run_dir.iterdir()} if run_dir.exists() else set()
    assert written <= {".hydra", "run.log"}, written  # Hydra's own record of the run, no job artifact


def truncated_reward(folder: Path) -> Path:
    """A reward.pt cut short, as a copy interrupted half-way leaves it."""
    reward = standalone_reward(folder)
    reward.write_bytes(reward.read_bytes()[:300])
    return reward


def test_a_corrupt_reward_file_is_a_one_line_config_error(tmp_path):
    reward = truncated_reward(tmp_path / "job")
    with pytest.raises(ConfigError) as error:
        compose_run("method=transfer", f"method.reward={reward}")
    message = str(error.value)
    assert (
        message.startswith(f"invalid config: method.reward {reward} is not a TorchScript reward (")
        and "\n" not in message
    )


def test_an_unreadable_source_summary_is_a_one_line_config_error(tmp_path):
    reward = standalone_reward(tmp_path / "job")
    (reward.parent / "summary.json").write_text(json.dumps({"summary_version": 7, "method": "texb"}))
    with pytest.raises(ConfigError) as error:
        compose_run("method=transfer", f"method.reward={reward.parent}")
    message = str(error.value)
    assert message.startswith("invalid config: method.reward's source summary: ") and "\n" not in message
    assert "summary_version 7 is not readable" in message


@pytest.mark.slow
def test_report_section_labels_transfers_by_source_method(sweeps, tmp_path, monkeypatch):
    sweep, out = sweeps
    drawn, draw = {}, curve_panels.plot_curve_panels

    def recording(curves, jobs, env, stem, faint=None):
        drawn[stem.name] = set(curves["method"])
        return draw(curves, jobs, env, stem, faint)

    monkeypatch.setattr(curve_panels, "plot_curve_panels", recording)
    report = build_report([sweep, out], tmp_path / "report", reps=200).read_text()
    assert drawn == {  # section 2's figure shows the trained jobs, section 6's the transfers
        "learning_curves_pendulum": {"oracle", "texb"},
        "transfer_learning_curves_pendulum": {"transfer[oracle]", "transfer[texb]"},
    }
    section = report[report.index("## 6. Reward transfer") :]
    assert "transfer[texb]" in section and "transfer[oracle]" in section
    assert "figures/transfer_learning_curves_pendulum.png" in section
    table = pd.read_csv(tmp_path / "report" / "transfer.csv")
    assert sorted(table["method"]) == ["transfer[oracle]", "transfer[texb]"]
    assert (table["n_source_runs"] == 1).all() and table["learning_iqm_normalized_score"].notna().all()
    jobs = pd.read_csv(tmp_path / "report" / "jobs.csv")
    assert sorted(jobs["method"]) == ["oracle", "texb", "transfer[oracle]", "transfer[texb]"]
    summary = report[report.index("## Summary") : report.index("## 1.")]
    assert "no verdict (fewer than 3 runs): transfer[oracle] (reference), transfer[texb]." in summary
    without = build_report([sweep], tmp_path / "plain", reps=200).read_text()
    assert "_(no transfer jobs among the input folders)_" in without


# --- transfer under a shift (--env-override) ------------------------------------------------------------


def test_env_overrides_are_parsed_apart_from_the_hydra_overrides():
    from irlbench.transfer import env_options, parse_args, shifted_folder

    args, overrides = parse_args(
        ["sweep", "--env-override", "env.kwargs.m=1.2", "seed=3", "--env-override=env.kwargs.g=8", "~hydra.x"]
    )
    assert args.env_override == ["env.kwargs.m=1.2", "env.kwargs.g=8"] and overrides == ["seed=3", "~hydra.x"]
    assert env_options(args.env_override) == {"m": 1.2, "g": 8}
    assert shifted_folder("pendulum-paper-transfer", {"m": 1.2, "g": 8}) == "pendulum-paper-transfer-m-1.2-g-8"


@pytest.mark.parametrize("override", ["m=1.2", "env.kwargs.m", "env.kwargs.=1", "ppo.gamma=0.9", "env.kwargs.a.b=1"])
def test_an_env_override_that_sets_no_env_option_is_a_one_line_error(override):
    from irlbench.errors import InputError
    from irlbench.transfer import env_options

    with pytest.raises(InputError) as raised:
        env_options([override])
    assert str(raised.value) == f"--env-override {override!r}: expected env.kwargs.<option>=<value>"


@pytest.mark.slow
def test_a_shifted_transfer_sets_the_option_labels_it_and_checks_it_first(sweeps, tmp_path):
    sweep, _ = sweeps
    bad = subprocess.run(
        [sys.executable, "-m", "irlbench.transfer", str(sweep), "--env-override", "env.kwargs.m=-1"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        check=False,
        env={**os.environ, "PYTHONPATH": str(REPO)},
    )
    assert one_line_error(bad) == "irlbench.transfer: invalid config: env.kwargs.m must be > 0 (got -1.0)"
    assert not (tmp_path / "multirun").exists()
    out = tmp_path / "shifted"
    transfer(sweep, out, "--env-override", "env.kwargs.m=1.2", "--methods", "oracle", "hydra/launcher=basic")
    job = out / "oracle_src0_seed100"
    kwargs = yaml.safe_load((job / "config.yaml").read_text())["env"]["kwargs"]
    assert kwargs["m"] == 1.2 and kwargs["l"] == 1.0  # the shift, and the other options at their defaults
    from irlbench.report.variant import source_variant, transfer_variant

    summary = JobSummary.load(job)
    variant = transfer_variant(source_variant(summary.method_details["source"]), summary.overrides)
    assert variant.label == "transfer[oracle][env.kwargs.m=1.2]" and variant.env_options == (("env.kwargs.m", "1.2"),)


@pytest.mark.slow
def test_two_calls_on_one_sweep_folder_keep_their_own_options(sweeps, tmp_path, monkeypatch):
    """A --methods split over two processes: the second call's options never replace the first's while the
    first's jobs still compose from them (they used to share one rewritten folder)."""
    from irlbench import transfer as transfer_cli

    sweep, _ = sweeps
    out = tmp_path / "shared"
    calls: list = []

    def multirun_meanwhile(command, **_):
        conf = Path(next(a for a in command if a.startswith("hydra.searchpath=")).split("file://")[1].rstrip("']"))
        names = next(a for a in command if a.startswith("+transfer=")).split("=", 1)[1].split(",")
        if not calls:  # the first call's multirun is running when the second call starts and ends
            calls.append("first started")
            assert transfer_cli.main([str(sweep), "--methods", "texb", "--out", str(out)]) == 0
        assert sorted(p.stem for p in (conf / "transfer").glob("*.yaml")) == sorted(names)
        calls.append(names)
        return subprocess.CompletedProcess(command, 0)

    monkeypatch.setattr(transfer_cli.subprocess, "run", multirun_meanwhile)
    assert transfer_cli.main([str(sweep), "--methods", "oracle", "--out", str(out)]) == 0
    assert calls == ["first started", ["texb_src0_seed100"], ["oracle_src0_seed100"]]
    assert not list(out.glob(".transfer_conf*"))  # each call removes its own options


def test_the_transfer_is_compared_with_the_score_while_learning_by_its_interval():
    from types import SimpleNamespace

    from irlbench.report.transfer import versus_learning

    def row(low, high, n_runs=5, learning=(0.7, 0.6, 0.8)):  # IQM, CI low, CI high while learning
        iqm, learning_low, learning_high = learning
        return SimpleNamespace(
            ci_low=low,
            ci_high=high,
            n_runs=n_runs,
            n_source_runs=5,
            learning_iqm_normalized_score=iqm,
            learning_ci_low=learning_low,
            learning_ci_high=learning_high,
        )

    assert versus_learning(row(0.1, 0.59)) == "below the score while learning"
    assert versus_learning(row(0.81, 0.9)) == "above the score while learning"
    assert versus_learning(row(0.2, 0.6)) == "like while learning (CIs overlap)"  # touching ends overlap
    assert versus_learning(row(0.8, 0.9)) == "like while learning (CIs overlap)"
    assert versus_learning(row(0.1, 0.2, n_runs=4)) == "too few runs (fewer than 5 on a side)"
    assert versus_learning(row(0.1, 0.2, learning=(float("nan"),) * 3)) == "source jobs not found"
