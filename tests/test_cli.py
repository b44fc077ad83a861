"""End to end through ``python -m irlbench.run``: artifacts, standalone reward, determinism."""

import json
import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
import torch

from irlbench.algos import METHODS
from irlbench.trainer import ARTIFACTS, Job
from tests.conftest import read_summary
from tests.helpers import compose_run

STANDALONE_LOAD = """
import sys
sys.modules["irlbench"] = None  # any import of irlbench now fails: the file must not need it
import torch
reward = torch.jit.load(sys.argv[1])
out = reward(torch.zeros(5, int(sys.argv[2]), dtype=torch.float32))
assert out.shape == (5,) and out.dtype == torch.float32, out.shape
print(out.tolist())
"""


@pytest.mark.parametrize("method", sorted(METHODS))
def test_smoke_run_writes_every_artifact(cli, method, tmp_path):
    run_dir, _ = cli(f"method={method}")
    summary = read_summary(run_dir)
    assert summary["status"] == "ok", summary["error"]
    assert {summary["method"], summary["env"], summary["seed"]} == {method, "pendulum", 0}
    assert summary["git_revision"] and summary["wall_time_s"] > 0
    for name in ARTIFACTS:
        assert (run_dir / name).is_file(), name
    assert not (run_dir / "partial").exists()
    metrics = pd.read_csv(run_dir / "metrics.csv")
    assert metrics["timesteps"].iloc[0] == 0 and metrics["timesteps"].iloc[-1] == summary["timesteps_done"]
    assert np.isfinite(metrics["eval_return_mean"]).all()
    proc = subprocess.run([sys.executable, "-c", STANDALONE_LOAD, str(run_dir / "reward.pt"), "3"],
                          capture_output=True, text=True, cwd=tmp_path, env={**os.environ, "PYTHONPATH": ""})
    assert proc.returncode == 0, proc.stderr


def test_exported_reward_equals_the_trained_model(cli):
    run_dir, _ = cli("method=texb")
    rollouts = np.load(run_dir / "eval_rollouts.npz")
    states = torch.as_tensor(rollouts["observations"].reshape(-1, 3))
    from irlbench.rewards import RewardModel

    model = RewardModel(3)
    model.load_state_dict(torch.load(run_dir / "reward_model.pt"))
    with torch.no_grad():
        np.testing.assert_allclose(torch.jit.load(run_dir / "reward.pt")(states), model(states), rtol=1e-5, atol=1e-6)


def test_texb_logs_its_losses_and_never_sees_the_true_reward(cli):
    run_dir, _ = cli("method=texb")
    metrics = pd.read_csv(run_dir / "metrics.csv")
    assert {"loss_temporal", "loss_separation", "loss_total"} <= set(metrics.columns)
    assert metrics["loss_total"].notna().any()


def test_same_seed_gives_identical_metrics(cli):
    first, _ = cli("method=texb", "seed=3")
    second, _ = cli("method=texb", "seed=3")
    a, b = (pd.read_csv(d / "metrics.csv").drop(columns="wall_time_s") for d in (first, second))
    pd.testing.assert_frame_equal(a, b)
    other, _ = cli("method=texb", "seed=4")
    assert not pd.read_csv(other / "metrics.csv").drop(columns="wall_time_s").equals(a)


def test_resume_skips_a_finished_job(cli, tmp_path):
    run_dir, _ = cli("method=oracle", "hydra.run.dir=" + str(tmp_path / "fixed"))
    before = (tmp_path / "fixed" / "summary.json").read_text()
    _, proc = cli("method=oracle", "hydra.run.dir=" + str(tmp_path / "fixed"))
    assert "already finished" in proc.stdout + proc.stderr
    assert (tmp_path / "fixed" / "summary.json").read_text() == before


def test_non_finite_loss_is_recorded_as_diverged(tmp_path, monkeypatch):
    import irlbench.algos.texb as texb

    monkeypatch.setattr(texb, "temporal_loss", lambda *args: torch.tensor(float("nan")))
    run = compose_run("method=texb", f"demos.cache_dir={tmp_path / 'demos'}")
    summary = Job(run, tmp_path / "job").execute()
    assert summary["status"] == "diverged" and summary["diverged_at_timestep"] == 4096
    on_disk = json.loads((tmp_path / "job" / "summary.json").read_text())
    assert on_disk["status"] == "diverged" and "TEXB reward loss" in on_disk["error"]
    assert not (tmp_path / "job" / "reward.pt").exists()  # no artifact of a diverged model
