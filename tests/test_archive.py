"""Archiving a sweep: each job keeps what the reports read, its policy as the policy that acts (no optimizer
state, no critic: the same actions from PPO.load) and its scripted demonstrations as their checksum."""

import io
import zipfile

import numpy as np
import pytest
import torch
from omegaconf import OmegaConf
from stable_baselines3 import PPO

from irlbench.archive import acting_policy
from irlbench.archive import main as archive_main
from irlbench.demos import CHECKSUM_FILE, JOB_FILE, job_demonstrations, record_expert
from irlbench.summary import JobSummary


@pytest.fixture(scope="module")
def trained_policy(tmp_path_factory):
    """policy.zip of a PPO that took optimizer steps (Adam's moments are in the file)."""
    model = PPO("MlpPolicy", "Pendulum-v1", n_steps=128, batch_size=64, n_epochs=2, seed=11, device="cpu")
    model.learn(total_timesteps=128)
    path = tmp_path_factory.mktemp("policy") / "policy.zip"
    model.save(path)
    return path


def optimizer_state(policy_zip):
    with zipfile.ZipFile(policy_zip) as archive:
        return torch.load(io.BytesIO(archive.read("policy.optimizer.pth")), weights_only=True)


def policy_weights(policy_zip):
    with zipfile.ZipFile(policy_zip) as archive:
        return torch.load(io.BytesIO(archive.read("policy.pth")), weights_only=True)


def test_the_acting_policy_acts_as_trained_without_adam_moments_or_critic(trained_policy, tmp_path):
    slim = tmp_path / "slim.zip"
    acting_policy(trained_policy, slim)
    assert optimizer_state(trained_policy)["state"] and not optimizer_state(slim)["state"]
    assert slim.stat().st_size < 0.45 * trained_policy.stat().st_size
    full, kept = PPO.load(trained_policy, device="cpu"), PPO.load(slim, device="cpu")
    for name, weights in full.policy.state_dict().items():
        critic = name.startswith(("mlp_extractor.value_net.", "value_net."))
        expected = torch.zeros_like(weights) if critic else weights
        torch.testing.assert_close(kept.policy.state_dict()[name], expected, rtol=0, atol=0)
    assert any(name.startswith("mlp_extractor.value_net.") for name in policy_weights(slim))
    observations = np.random.default_rng(3).uniform(-1, 1, size=(9, 3)).astype(np.float32)
    np.testing.assert_array_equal(
        kept.predict(observations, deterministic=True)[0], full.predict(observations, deterministic=True)[0]
    )
    torch.manual_seed(5)
    stochastic = full.predict(observations, deterministic=False)[0]
    torch.manual_seed(5)
    np.testing.assert_array_equal(kept.predict(observations, deterministic=False)[0], stochastic)


def test_an_archive_keeps_what_reports_read_each_once(trained_policy, tmp_path, capsys):
    job = tmp_path / "sweep" / "method=texb,seed=2"
    (job / ".hydra").mkdir(parents=True)
    config = {"env": {"name": "pendulum"}, "seed": 2, "demos": {"n_trajectories": 3, "path": None}}
    config["demos"]["cache_dir"] = str(tmp_path / "cache")
    OmegaConf.save(config, job / "config.yaml")
    demos = record_expert("pendulum", 3, seed=2)
    demos.save(job / JOB_FILE)
    JobSummary(
        method="texb",
        env="pendulum",
        gym_id="irlbench/Pendulum-v1",
        seed=2,
        experiment="paper",
        config_hash="fedcba9876543210",
        overrides=["method=texb", "seed=2"],
        git_revision="unknown",
        protocol_version=3,
        requested_total_timesteps=4096,
        total_timesteps=4096,
    ).save(job)
    for name in ("metrics.csv", "reward.pt", "reward_model.pt", "vecnormalize.pkl"):
        (job / name).write_text(name)
    observations = np.arange(50 * 3 * 2, dtype=np.float32).reshape(50, 3, 2)  # 50 episodes of 3 steps
    np.savez_compressed(job / "eval_rollouts.npz", observations=observations, successes=np.arange(50) % 3 == 0)
    (job / ".hydra" / "config.yaml").write_text("hydra")
    (job / "policy.zip").write_bytes(trained_policy.read_bytes())

    archive_main([str(tmp_path / "sweep"), str(tmp_path / "archive")])
    archived = tmp_path / "archive" / job.name
    assert sorted(p.name for p in archived.iterdir()) == [
        "config.yaml",
        CHECKSUM_FILE,
        "eval_rollouts.npz",
        "metrics.csv",
        "policy.zip",
        "reward.pt",
        "summary.json",
        "vecnormalize.pkl",
    ]
    assert not optimizer_state(archived / "policy.zip")["state"] and (job / JOB_FILE).is_file()  # the sweep: as it was
    assert job_demonstrations(archived).checksum() == demos.checksum()
    with np.load(archived / "eval_rollouts.npz") as rollouts:  # the states the report reads, and no more
        assert rollouts.files == ["observations"]
        np.testing.assert_array_equal(rollouts["observations"], observations[:20])
    assert "archived 1 jobs in" in capsys.readouterr().out

    # An archive is a sweep folder too (a sweep resumed from its archive): archived again, nothing is lost.
    archive_main([str(tmp_path / "archive"), str(tmp_path / "again")])
    again = tmp_path / "again" / job.name
    assert sorted(p.name for p in again.iterdir()) == sorted(p.name for p in archived.iterdir())
    assert job_demonstrations(again).checksum() == demos.checksum()

    archive_main([str(tmp_path / "sweep"), str(tmp_path / "archive"), "--policies", "oracle", "gail"])
    kept = {p.name for p in archived.iterdir()}
    assert "summary.json" in kept and not kept & {"policy.zip", "vecnormalize.pkl"}  # texb's policy: not asked for

    archive_main([str(tmp_path / "sweep"), str(tmp_path / "archive"), "--no-policies"])
    kept = {p.name for p in archived.iterdir()}
    assert {"summary.json", "reward.pt"} <= kept and not kept & {"policy.zip", "vecnormalize.pkl"}


def test_rollouts_keep_the_observations_of_the_episodes_the_report_reads(tmp_path):
    from irlbench.archive import agent_states_only

    path = tmp_path / "eval_rollouts.npz"
    observations = np.arange(9 * 4 * 3, dtype=np.float32).reshape(9, 4, 3)
    np.savez_compressed(path, observations=observations, rewards=np.zeros((9, 4), np.float32))
    agent_states_only(path, 20)
    with np.load(path) as rollouts:  # fewer episodes than the report reads: all kept, the rewards dropped
        assert rollouts.files == ["observations"]
        np.testing.assert_array_equal(rollouts["observations"], observations)
    before = path.read_bytes()
    agent_states_only(path, 9)
    assert path.read_bytes() == before  # nothing left to cut: byte for byte
    agent_states_only(path, 7)
    with np.load(path) as rollouts:
        np.testing.assert_array_equal(rollouts["observations"], observations[:7])


def test_the_report_reads_the_first_episodes_of_the_final_evaluation_without_padding(tmp_path):
    from irlbench.report.load import _agent_states

    observations = np.arange(50 * 4 * 2, dtype=np.float32).reshape(50, 4, 2)
    observations[1, 3] = np.nan  # episode 1 ended a step early: its padding is no state
    np.savez_compressed(tmp_path / "eval_rollouts.npz", observations=observations)
    states = _agent_states(tmp_path)
    assert states.shape == (20 * 4 - 1, 2)
    np.testing.assert_array_equal(states[:7], observations[:2].reshape(-1, 2)[:7])
    np.testing.assert_array_equal(states[-1], observations[19, 3])


def test_a_transfer_job_keeps_neither_its_sources_reward_its_rollouts_nor_its_policy(trained_policy, tmp_path):
    job = tmp_path / "sweep" / "transfer=texb_src0"
    job.mkdir(parents=True)
    JobSummary(
        method="transfer",
        env="pendulum",
        gym_id="irlbench/Pendulum-v1",
        seed=100,
        experiment="paper",
        config_hash="0123456789abcdef",
        overrides=["method=transfer"],
        git_revision="unknown",
        protocol_version=3,
        requested_total_timesteps=4096,
        total_timesteps=4096,
    ).save(job)
    for name in ("config.yaml", "metrics.csv", "reward.pt", "vecnormalize.pkl", "eval_rollouts.npz"):
        (job / name).write_text(name)
    (job / "policy.zip").write_bytes(trained_policy.read_bytes())
    archive_main([str(tmp_path / "sweep"), str(tmp_path / "archive")])
    kept = sorted(p.name for p in (tmp_path / "archive" / job.name).iterdir())
    assert kept == ["config.yaml", "metrics.csv", "summary.json"]
