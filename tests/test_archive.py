"""Archiving a sweep: each job keeps what the reports read, its policy as the policy that acts (no optimizer
state, no critic: the same actions from PPO.load) and its demonstrations as the checksum of their file in the
store beside the archive; jobs of a dirty tree only with their diff."""

import io
import shutil
import zipfile
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import torch
from omegaconf import OmegaConf
from stable_baselines3 import PPO

from irlbench.archive import main as archive_main
from irlbench.demos import (
    CHECKSUM_FILE,
    JOB_FILE,
    RERECORDED_FILE,
    STORE,
    Demonstrations,
    Rerecording,
    job_demonstrations,
    record_expert,
)
from irlbench.policy_files import acting_policy
from irlbench.report.provenance import rerecorded_demonstrations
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


def sweep_job(job: Path, seed: int = 2, git_revision: str = "unknown") -> Path:
    """A finished pendulum job as the trainer leaves it, with its scripted demonstrations (3, for ``seed``)."""
    job.mkdir(parents=True)
    config = {"env": {"name": "pendulum"}, "seed": seed, "demos": {"n_trajectories": 3, "path": None}}
    config["demos"]["cache_dir"] = str(job.parent / "cache")
    OmegaConf.save(config, job / "config.yaml")
    record_expert("pendulum", 3, seed=seed).save(job / JOB_FILE)
    JobSummary(
        method="texb",
        env="pendulum",
        gym_id="irlbench/Pendulum-v1",
        seed=seed,
        experiment="paper",
        config_hash="fedcba9876543210",
        overrides=["method=texb", f"seed={seed}"],
        git_revision=git_revision,
        protocol_version=3,
        requested_total_timesteps=4096,
        total_timesteps=4096,
    ).save(job)
    return job


def test_an_archive_keeps_what_reports_read_each_once(trained_policy, tmp_path, capsys):
    job = sweep_job(tmp_path / "sweep" / "method=texb,seed=2")
    (job / ".hydra").mkdir()
    demos = record_expert("pendulum", 3, seed=2)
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
    assert [p.name for p in (tmp_path / STORE).iterdir()] == [f"{demos.checksum()}.npz"]  # beside the archive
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
    assert len(list((tmp_path / STORE).iterdir())) == 1  # each content once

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
    agent_states_only(path)
    with np.load(path) as rollouts:  # fewer episodes than the report reads: all kept, the rewards dropped
        assert rollouts.files == ["observations"]
        np.testing.assert_array_equal(rollouts["observations"], observations)
    before = path.read_bytes()
    agent_states_only(path)
    assert path.read_bytes() == before  # nothing left to cut: byte for byte
    observations = np.arange(23 * 4 * 3, dtype=np.float32).reshape(23, 4, 3)
    np.savez_compressed(path, observations=observations)
    agent_states_only(path)
    with np.load(path) as rollouts:  # short episodes: the first 20
        np.testing.assert_array_equal(rollouts["observations"], observations[:20])
    long = np.arange(6 * 1_000 * 2, dtype=np.float32).reshape(6, 1_000, 2)  # HalfCheetah's 1,000-step episodes
    np.savez_compressed(path, observations=long)
    agent_states_only(path)
    with np.load(path) as rollouts:  # 4,000 states: 4 whole episodes
        np.testing.assert_array_equal(rollouts["observations"], long[:4])


def test_the_report_reads_as_many_episodes_as_an_archive_keeps():
    from irlbench.report.load import agent_state_episodes

    shapes = [(100, 18), (200, 3), (201, 3), (200, 28), (1_000, 2), (1_000, 17), (5_000, 1)]  # steps, obs_dim
    # TIAGo reach, Pendulum, one step more, TIAGo push, 1,000 steps (the steps' cap), HalfCheetah, one long episode
    assert [agent_state_episodes(*shape) for shape in shapes] == [20, 20, 19, 10, 4, 3, 1]


def test_the_report_reads_the_first_episodes_of_the_final_evaluation_without_padding(tmp_path):
    from irlbench.report.load import _agent_states

    observations = np.arange(50 * 4 * 2, dtype=np.float32).reshape(50, 4, 2)
    observations[1, 3] = np.nan  # episode 1 ended a step early: its padding is no state
    np.savez_compressed(tmp_path / "eval_rollouts.npz", observations=observations)
    states = _agent_states(tmp_path)
    assert states.shape == (20 * 4 - 1, 2)
    np.testing.assert_array_equal(states[:7], observations[:2].reshape(-1, 2)[:7])
    np.testing.assert_array_equal(states[-1], observations[19, 3])


def test_pictured_policies_keeps_the_policies_the_reports_pictures_replay_and_no_other(trained_policy, tmp_path):
    """The data budget's rule: per env that renders, the lowest-seed finished oracle and TEXB job."""
    from tests.helpers import standalone_reward

    sweep = tmp_path / "sweep"
    jobs = {}
    for method, seed, status in [
        ("texb", 3, "ok"),
        ("texb", 1, "ok"),
        ("texb", 0, "failed"),
        ("gail", 0, "ok"),
        ("oracle", 2, "ok"),
    ]:
        job = sweep_job(sweep / f"{method}_seed{seed}", seed=seed)
        summary = JobSummary.load(job)
        summary.env, summary.method, summary.status = "tiago_reach", method, status
        summary.overrides = [f"method={method}", f"seed={seed}"]
        summary.save(job)
        standalone_reward(job)
        (job / "policy.zip").write_bytes(trained_policy.read_bytes())
        jobs[method, seed] = job
    archive_main([str(sweep), str(tmp_path / "data" / "archive"), "--pictured-policies"])
    with_policy = {p.parent.name for p in (tmp_path / "data" / "archive").rglob("policy.zip")}
    assert with_policy == {"texb_seed1", "oracle_seed2"}  # not seed 0's failed texb, nor gail's
    # a sweep resumed from its archive (copied back, its demonstrations in the archive's store only) archives again
    shutil.copytree(tmp_path / "data" / "archive", tmp_path / "multirun" / "archive")
    archive_main([str(tmp_path / "multirun" / "archive"), str(tmp_path / "data" / "archive"), "--pictured-policies"])
    assert {p.parent.name for p in (tmp_path / "data" / "archive").rglob("policy.zip")} == with_policy


@pytest.mark.parametrize(
    ("env", "reward_inputs", "kept"),
    [("halfcheetah", None, False), ("pendulum", "state_action", False), ("pendulum", None, True)],
    ids=["no state reward", "r(s, a)", "r(s) with a state reward"],
)
def test_agent_states_are_kept_only_where_a_report_scores_the_reward_on_them(tmp_path, env, reward_inputs, kept):
    job = sweep_job(tmp_path / "sweep" / "job")
    summary = JobSummary.load(job)
    details = {} if reward_inputs is None else {"reward_inputs": reward_inputs}
    replace(summary, env=env, method_details=details).save(job)
    np.savez_compressed(job / "eval_rollouts.npz", observations=np.ones((2, 3, 4)))
    archive_main([str(tmp_path / "sweep"), str(tmp_path / "archive")])
    assert (tmp_path / "archive" / "job" / "eval_rollouts.npz").is_file() == kept
    assert (tmp_path / "archive" / "job" / "summary.json").is_file()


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
    Demonstrations.from_episodes(
        "Pendulum-v1", [np.zeros((3, 3), np.float32)], [np.ones((2, 1), np.float32)], [-1.5], [False]
    ).save(job / "demos.npz")  # recorded by the trainer, read by no report
    archive_main([str(tmp_path / "sweep"), str(tmp_path / "archive")])
    kept = sorted(p.name for p in (tmp_path / "archive" / job.name).iterdir())
    assert kept == ["config.yaml", "metrics.csv", "summary.json"]
    assert not (tmp_path / "demos").exists()  # nothing stored for it


def archive_exit(argv: list[str], capsys) -> tuple[int, str]:
    with pytest.raises(SystemExit) as exit_:
        archive_main(argv)
    return exit_.value.code, capsys.readouterr().err.strip()


def test_jobs_of_a_dirty_tree_are_refused_before_anything_is_copied_unless_allowed_with_their_diff(tmp_path, capsys):
    sweep = tmp_path / "sweep"
    sweep_job(sweep / "clean", seed=1, git_revision="a" * 40)
    dirty = sweep_job(sweep / "dirty", seed=2, git_revision="b" * 40 + "+dirty")
    dest = tmp_path / "archives" / "sweep"
    code, err = archive_exit([str(sweep), str(dest)], capsys)
    assert code == 2 and "\n" not in err and "1 of 2 jobs ran from a dirty tree" in err and str(dirty) in err
    assert not (tmp_path / "archives").exists()
    code, err = archive_exit([str(sweep), str(dest), "--allow-dirty"], capsys)
    assert code == 2 and "\n" not in err and f"hold no git.diff, e.g. {dirty}" in err
    assert not (tmp_path / "archives").exists()
    (dirty / "git.diff").write_text("diff --git a/irlbench/trainer.py b/irlbench/trainer.py\n")
    archive_main([str(sweep), str(dest), "--allow-dirty"])
    assert (dest / "dirty" / "git.diff").read_text() == (dirty / "git.diff").read_text()
    assert not (dest / "clean" / "git.diff").exists()


def test_a_resumed_sweep_archives_into_the_store_that_holds_its_demonstrations(tmp_path, capsys):
    archives = tmp_path / "archives"
    archive_main([str(sweep_job(tmp_path / "sweep" / "a", seed=4).parent), str(archives / "sweep")])
    resumed = tmp_path / "multirun" / "sweep"  # cp -r archives/sweep multirun/sweep, and a new job
    resumed.parent.mkdir()
    (archives / "sweep").rename(resumed)  # moved: its store is no longer above it
    sweep_job(resumed / "b", seed=5)
    archive_main([str(resumed), str(archives / "sweep")])
    assert job_demonstrations(archives / "sweep" / "a").checksum() == record_expert("pendulum", 3, seed=4).checksum()
    assert len(list((archives / STORE).iterdir())) == 2
    archive_main([str(archives / "sweep"), str(tmp_path / "published" / "sweep")])  # another store: copied into it
    assert sorted(p.name for p in (tmp_path / "published" / STORE).iterdir()) == sorted(
        p.name for p in (archives / STORE).iterdir()
    )
    code, err = archive_exit([str(resumed), str(tmp_path / "elsewhere" / "sweep")], capsys)  # its store: not there
    assert code == 2 and "\n" not in err and "1 jobs point to demonstrations stored nowhere above them" in err
    assert str(resumed / "a") in err and not (tmp_path / "elsewhere").exists()


def test_an_archive_without_its_store_is_recorded_again_and_says_where_not_bit_for_bit(tmp_path, capsys):
    archive = tmp_path / "old_archives" / "sweep"
    recovered, rerecorded = sweep_job(archive / "recovered", seed=6), sweep_job(archive / "rerecorded", seed=7)
    shared = sweep_job(archive / "shared", seed=8)  # trained on seed 6's recording (demos.recording_seed)
    config = OmegaConf.load(shared / "config.yaml")
    config.demos.recording_seed = 6
    OmegaConf.save(config, shared / "config.yaml")
    original = "0f" * 32  # what another platform recorded for seed 7
    seed_6 = record_expert("pendulum", 3, seed=6).checksum()
    for job, checksum in ((recovered, seed_6), (rerecorded, original), (shared, seed_6)):
        (job / JOB_FILE).unlink()  # an archive from before the store: the checksum alone
        (job / CHECKSUM_FILE).write_text(checksum + "\n")
        (job / "reward.pt").write_text("a reward")
    archive_main(["--in-place", str(archive), "--record-missing"])
    assert f"{rerecorded}: re-recorded" in capsys.readouterr().out
    assert not (recovered / RERECORDED_FILE).exists() and not (shared / RERECORDED_FILE).exists()
    again = record_expert("pendulum", 3, seed=7).checksum()
    note = Rerecording.load(rerecorded)
    assert (note.original, note.stored) == (original, again) and "numpy" in note.platform
    assert (rerecorded / CHECKSUM_FILE).read_text() == again + "\n"
    assert len(list((tmp_path / "old_archives" / STORE).iterdir())) == 2
    records = [
        SimpleNamespace(expert_states=job_demonstrations(job).states, rerecorded=Rerecording.load(job))
        for job in (recovered, rerecorded)
    ]
    records.append(SimpleNamespace(expert_states=None, rerecorded=note))  # a job whose demonstrations it never reads
    (line,) = rerecorded_demonstrations(records)
    assert line.startswith("Demonstrations re-recorded: 1 of the 2 jobs whose demonstrations this report reads")
    assert note.platform in line and note.code_revision[:7] in line
