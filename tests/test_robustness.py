"""python -m irlbench.robustness: each finished job's saved policy at the grid's perturbation levels."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest
import yaml
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv

from irlbench import robustness
from irlbench.envs import ENVS
from irlbench.evaluation import Evaluator, evaluation_seeds, saved_policy
from irlbench.summary import JobSummary

PENDULUM = ENVS["pendulum"]


def fake_job(
    job_dir: Path,
    *,
    seed: int = 2,
    n_final: int = 2,
    env_kwargs: dict | None = None,
    protocol: int = 3,
    env: str = "pendulum",
    expert: str | None = None,
):
    """A finished Pendulum job folder (``env``: its summary's and config's name): an untrained PPO policy, its
    config and its summary; ``expert``: its demos.expert."""
    job_dir.mkdir(parents=True)
    PPO("MlpPolicy", gym.make(PENDULUM.gym_id), seed=seed, device="cpu").save(job_dir / "policy.zip")
    config = {
        "env": {"name": env, "kwargs": env_kwargs or {}},
        "experiment": {"name": "smoke", "n_eval_episodes": 1, "n_final_eval_episodes": n_final},
        "seed": seed,
        "demos": {"expert": expert, "expert_algo": None},
    }
    (job_dir / "config.yaml").write_text(yaml.safe_dump(config))
    JobSummary(
        method="oracle",
        env=env,
        gym_id=PENDULUM.gym_id,
        seed=seed,
        experiment="smoke",
        config_hash="0123456789abcdef",
        overrides=[],
        git_revision="test",
        protocol_version=protocol,
        requested_total_timesteps=64,
        total_timesteps=64,
        status="ok",
    ).save(job_dir)
    return job_dir


def test_the_grid_scales_the_jobs_own_dynamics_values():
    levels = robustness.grid("pendulum", {"g": 9.0})
    assert [(lv.perturbation, lv.level) for lv in levels[:6]] == [
        ("none", 0.0),
        ("obs_noise_std", 0.01),
        ("obs_noise_std", 0.03),
        ("obs_noise_std", 0.1),
        ("action_noise_std", 0.1),
        ("action_noise_std", 0.3),
    ]
    values = {(lv.perturbation, lv.level): lv.value for lv in levels[6:]}
    assert values == pytest.approx(
        {("m", 0.8): 0.8, ("m", 1.2): 1.2, ("l", 0.8): 0.8, ("l", 1.2): 1.2, ("g", 0.8): 7.2, ("g", 1.2): 10.8}
    )
    assert levels[7].env_kwargs({"g": 9.0}) == {"g": 9.0, "m": 1.2}


def test_the_nominal_dynamics_values_are_the_envs_defaults():
    from gymnasium.envs.classic_control.pendulum import PendulumEnv

    pendulum = PendulumEnv()
    assert ENVS["pendulum"].dynamics_options() == {"m": pendulum.m, "l": pendulum.l, "g": pendulum.g}


@pytest.mark.slow  # over ~5 s (pyproject.toml: the fast subset stays under a minute)
def test_robustness_writes_every_grid_row_and_a_rerun_skips_the_job(tmp_path):
    job = fake_job(tmp_path / "sweep" / "job")
    assert robustness.main([str(tmp_path / "sweep"), "--no-progress-bar"]) == 0
    table = pd.read_csv(job / "robustness.csv")
    assert tuple(table.columns) == robustness.COLUMNS
    assert len(table) == 12 * 3  # nominal, 3 + 2 noise levels, 3 dynamics options x 2 factors; 3 policies each
    assert (table["n_episodes"] == 2).all()
    by_policy = table.set_index(["perturbation", "level", "policy"])
    assert (by_policy.xs("expert", level="policy")["normalized_score"] == 1.0).all()
    assert (by_policy.xs("random", level="policy")["normalized_score"] == 0.0).all()

    # the nominal level is the saved policy on the job's own final-evaluation episodes
    agent = saved_policy(job, DummyVecEnv([lambda: gym.make(PENDULUM.gym_id)]))
    expected = Evaluator(PENDULUM.gym_id, {}, evaluation_seeds(2, 2)).evaluate(agent).metrics()
    assert by_policy.loc[("none", 0.0, "agent"), "return_mean"] == pytest.approx(expected["eval_return_mean"])
    # the random policy ignores observations: observation noise leaves its episodes as they were
    random = by_policy.xs("random", level="policy")["return_mean"]
    assert random[("obs_noise_std", 0.1)] == pytest.approx(random[("none", 0.0)])
    # a shifted dynamics changes the expert's episodes
    expert = by_policy.xs("expert", level="policy")["return_mean"]
    assert expert[("g", 1.2)] != pytest.approx(expert[("none", 0.0)])

    written = (job / "robustness.csv").stat().st_mtime_ns
    assert robustness.run([tmp_path / "sweep"], progress_bar=False) == (0, 1)
    assert (job / "robustness.csv").stat().st_mtime_ns == written


@pytest.mark.slow  # over ~5 s (pyproject.toml: the fast subset stays under a minute)
def test_a_file_of_another_grid_or_episode_count_is_rewritten(tmp_path):
    job = fake_job(tmp_path / "sweep" / "job", n_final=1)
    robustness.run([tmp_path / "sweep"], progress_bar=False)
    table = pd.read_csv(job / "robustness.csv")
    table.iloc[:-3].to_csv(job / "robustness.csv", index=False)  # a level missing
    assert robustness.run([tmp_path / "sweep"], progress_bar=False) == (1, 0)
    table.assign(n_episodes=2).to_csv(job / "robustness.csv", index=False)
    assert robustness.run([tmp_path / "sweep"], progress_bar=False) == (1, 0)
    np.testing.assert_array_equal(pd.read_csv(job / "robustness.csv")["return_mean"], table["return_mean"])


@pytest.mark.slow  # over ~5 s (pyproject.toml: the fast subset stays under a minute)
def test_expert_and_random_levels_are_shared_by_jobs_of_the_same_episodes(tmp_path, monkeypatch):
    fake_job(tmp_path / "sweep" / "a", seed=1, n_final=1)
    fake_job(tmp_path / "sweep" / "b", seed=1, n_final=1)
    fake_job(tmp_path / "sweep" / "c", seed=3, n_final=1)
    evaluated = []
    original = Evaluator.evaluate
    monkeypatch.setattr(Evaluator, "evaluate", lambda self, policy: evaluated.append(1) or original(self, policy))
    robustness.run([tmp_path / "sweep"], progress_bar=False)
    assert len(evaluated) == 12 * (3 + 2 + 2)  # per level: 3 agents; expert and random once per seed (1, 3)


@pytest.mark.slow  # worker processes
def test_jobs_in_parallel_share_their_references_per_group_and_give_the_serial_numbers(tmp_path):
    import shutil

    for name, seed in (("a", 1), ("b", 1), ("c", 3)):
        fake_job(tmp_path / "serial" / name, seed=seed, n_final=1)
    shutil.copytree(tmp_path / "serial", tmp_path / "parallel")
    jobs, _ = robustness.finished_jobs([tmp_path / "parallel"])
    groups = robustness._sharing_references(jobs)
    assert [[job.job_dir.name for job in group] for group in groups] == [["a", "b"], ["c"]]
    assert robustness.run([tmp_path / "serial"], progress_bar=False) == (3, 0)
    assert robustness.main([str(tmp_path / "parallel"), "--no-progress-bar", "--jobs", "2"]) == 0
    for name in "abc":
        serial, parallel = (pd.read_csv(tmp_path / side / name / "robustness.csv") for side in ("serial", "parallel"))
        pd.testing.assert_frame_equal(parallel, serial, check_exact=True)


def test_fewer_than_one_process_is_a_one_line_error(tmp_path, capsys):
    fake_job(tmp_path / "sweep" / "job")
    assert robustness.main([str(tmp_path / "sweep"), "--jobs", "0"]) == 2
    assert capsys.readouterr().err.strip() == "irlbench.robustness: --jobs must be >= 1 (got 0)"
    assert not (tmp_path / "sweep" / "job" / "robustness.csv").exists()


@pytest.mark.slow  # over ~5 s (pyproject.toml: the fast subset stays under a minute)
def test_the_reference_expert_is_the_jobs_own_demos_expert_where_it_had_one(tmp_path):
    expert_zip = tmp_path / "expert.zip"
    PPO("MlpPolicy", gym.make(PENDULUM.gym_id), seed=11, device="cpu").save(expert_zip)
    given = fake_job(tmp_path / "sweep" / "given", seed=1, n_final=1, expert=str(expert_zip))
    scripted = fake_job(tmp_path / "sweep" / "scripted", seed=1, n_final=1)  # same episodes, not the same expert
    robustness.run([tmp_path / "sweep"], progress_bar=False)
    nominal = {}
    for job in (given, scripted):
        table = pd.read_csv(job / "robustness.csv")
        (nominal[job.name],) = table.loc[
            (table["perturbation"] == "none") & (table["policy"] == "expert"), "return_mean"
        ]
    evaluator = Evaluator(PENDULUM.gym_id, {}, evaluation_seeds(1, 1))
    from irlbench.expert import load_policy

    expected = evaluator.evaluate(load_policy(expert_zip, None, evaluator.envs[0])).metrics()["eval_return_mean"]
    assert nominal["given"] == pytest.approx(expected)
    assert nominal["scripted"] > expected + 100  # the scripted expert swings up; the untrained PPO not


def test_an_env_without_a_scripted_expert_needs_the_jobs_demos_expert(tmp_path, capsys):
    job = fake_job(tmp_path / "sweep" / "job", env="halfcheetah")
    assert robustness.main([str(tmp_path / "sweep")]) == 2
    assert capsys.readouterr().err.strip() == (
        f"irlbench.robustness: {job}: env halfcheetah has no scripted expert (EnvInfo.make_expert) and the job had "
        "no demos.expert: an expert's score at each level normalizes the grid"
    )


def test_protocol_2_jobs_run_their_own_episodes_and_protocol_1_jobs_are_refused(tmp_path, capsys):
    job = fake_job(tmp_path / "old" / "job", seed=4, protocol=2)
    loaded = robustness.RobustnessJob.load(job, JobSummary.load(job))
    assert loaded.seeds == (1_000_004,)  # seed + 1,000,000 + i, n_eval_episodes of them
    fake_job(tmp_path / "oldest" / "job", protocol=1)
    assert robustness.main([str(tmp_path / "oldest")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("irlbench.robustness: ") and "evaluation protocol 1" in err and "\n" not in err


def test_no_folder_and_no_finished_job_are_one_line_errors(tmp_path, capsys):
    assert robustness.main([str(tmp_path / "missing")]) == 2
    assert capsys.readouterr().err.strip() == f"irlbench.robustness: not a folder: {tmp_path / 'missing'}"
    job = fake_job(tmp_path / "sweep" / "job")
    (job / "policy.zip").unlink()
    assert robustness.main([str(tmp_path / "sweep")]) == 2
    assert capsys.readouterr().err.strip() == (
        f"irlbench.robustness: no finished job with a policy.zip below {tmp_path / 'sweep'} "
        "(1 finished jobs have no policy.zip)"
    )


def test_a_job_with_invalid_env_options_is_refused_before_any_evaluation(tmp_path, capsys):
    good = fake_job(tmp_path / "sweep" / "a", n_final=1)
    fake_job(tmp_path / "sweep" / "b", env_kwargs={"g": -1.0})
    assert robustness.main([str(tmp_path / "sweep")]) == 2
    assert capsys.readouterr().err.strip() == "irlbench.robustness: invalid config: env.kwargs.g must be > 0 (got -1.0)"
    assert not (good / "robustness.csv").exists()  # the good job, first in order, was not evaluated either


@pytest.mark.slow
def test_robustness_of_a_smoke_sweep_repeats_its_final_evaluation(cli, tmp_path):
    """A real job: its nominal level is its final evaluation and its reference levels, bit for bit."""
    run_dir, _ = cli("method=oracle", "experiment.n_eval_episodes=5", "experiment.n_final_eval_episodes=5")
    assert robustness.run([run_dir], progress_bar=False) == (1, 0)
    table = pd.read_csv(run_dir / "robustness.csv")
    nominal = table[table["perturbation"] == "none"].set_index("policy")["return_mean"]
    summary = JobSummary.load(run_dir)
    assert nominal["agent"] == pytest.approx(summary.final["eval_return_mean"], rel=1e-6)
    assert nominal["expert"] == pytest.approx(summary.reference.expert_return_mean, rel=1e-6)
    assert nominal["random"] == pytest.approx(summary.reference.random_return_mean, rel=1e-6)
