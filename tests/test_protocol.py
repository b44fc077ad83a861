"""One loop and one evaluation protocol for every method: fixed evaluation episodes, the trainer's
rollout-end hook, budgets rounded alike, raw states for methods, and what a method may see."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv

from irlbench.algos.base import EpisodeBatcher, MethodContext
from irlbench.envs import ENVS
from irlbench.errors import ConfigError
from irlbench.evaluation import (
    PROTOCOL_VERSION,
    Evaluator,
    evaluation_seed,
    evaluation_seeds,
    expert_policy,
    saved_policy,
)
from irlbench.registry import METHODS
from irlbench.rollouts import RolloutRecorder
from irlbench.summary import JobSummary
from irlbench.trainer import Job, RolloutEndHook, rounded_budget
from tests.helpers import SMOKE_OVERRIDES, compose_run, method_overrides


def test_every_evaluation_runs_the_same_episodes():
    info = ENVS["pendulum"]
    evaluator = Evaluator(info.gym_id, {}, evaluation_seeds(7, 5))
    expert = expert_policy(info.make_expert(gym.make(info.gym_id)))
    first, second = evaluator.evaluate(expert), evaluator.evaluate(expert)
    np.testing.assert_array_equal(first.observations[:, 0], second.observations[:, 0])  # same initial states
    np.testing.assert_array_equal(first.returns, second.returns)
    other = Evaluator(info.gym_id, {}, evaluation_seeds(8, 5)).evaluate(expert)
    assert not np.array_equal(other.observations[:, 0], first.observations[:, 0])


def test_protocol_3_gives_every_seed_its_own_episodes():
    assert evaluation_seed(3, 17) == 1_003_017 and evaluation_seeds(2, 3) == [1_002_000, 1_002_001, 1_002_002]
    seeds = [set(evaluation_seeds(seed, 1000)) for seed in range(6)]
    assert all(not seeds[a] & seeds[b] for a in range(6) for b in range(a))
    with pytest.raises(ValueError, match=r"evaluation episode must be in \[0, 1000\), got 1000"):
        evaluation_seed(0, 1000)


@pytest.mark.parametrize(
    "overrides, message",
    [
        (
            ["experiment.n_final_eval_episodes=1001", "experiment.n_eval_episodes=20"],
            "experiment.n_final_eval_episodes must be <= 1000 (the evaluation episodes of one seed) (got 1001)",
        ),
        (
            ["experiment.n_final_eval_episodes=30", "experiment.n_eval_episodes=31"],
            "experiment.n_eval_episodes must be <= experiment.n_final_eval_episodes (30) (got 31)",
        ),
    ],
)
def test_evaluation_episode_counts_are_checked_in_one_line(overrides, message):
    with pytest.raises(ConfigError) as raised:
        compose_run(*overrides)
    assert str(raised.value) == f"invalid config: {message}"


@pytest.fixture(scope="module")
def smoke_jobs(tmp_path_factory):
    """Oracle smoke jobs of seeds 0 and 1 on Pendulum (50 final episodes, 10 per periodic evaluation)."""
    tmp = tmp_path_factory.mktemp("protocol3")
    jobs = {}
    for seed in (0, 1):
        run = compose_run(
            "method=oracle",
            f"seed={seed}",
            "experiment.n_final_eval_episodes=50",  # the protocol's counts (smoke's are fewer)
            "experiment.n_eval_episodes=10",
            f"demos.cache_dir={tmp / 'demos'}",
        )
        job = Job(run, tmp / f"s{seed}")
        job.execute()
        jobs[seed] = job
    return jobs


def final_starts(job: Job) -> np.ndarray:
    with np.load(job.out_dir / "eval_rollouts.npz") as final:
        return final["observations"][:, 0]


@pytest.mark.slow
def test_two_seeds_share_no_final_evaluation_state_and_summaries_say_protocol_3(smoke_jobs):
    assert PROTOCOL_VERSION == 3
    starts = {seed: final_starts(job) for seed, job in smoke_jobs.items()}
    assert starts[0].shape == starts[1].shape == (50, 3)
    assert not {tuple(s) for s in starts[0]} & {tuple(s) for s in starts[1]}
    for job in smoke_jobs.values():
        summary = JobSummary.load(job.out_dir)
        assert summary.ok and summary.protocol_version == 3


@pytest.mark.slow
def test_the_final_row_averages_the_final_episodes_and_periodic_rows_the_first(smoke_jobs):
    job = smoke_jobs[1]
    info = ENVS["pendulum"]
    policy = saved_policy(job.out_dir, DummyVecEnv([lambda: gym.make(info.gym_id)]))
    replay = Evaluator(info.gym_id, {}, evaluation_seeds(1, 50)).evaluate(policy)
    metrics = pd.read_csv(job.out_dir / "metrics.csv")
    assert metrics["timesteps"].tolist() == [0, 4096, 8192]
    assert metrics["eval_return_mean"].iloc[-1] == pytest.approx(replay.returns.mean(), rel=1e-6)
    assert job.run.experiment.n_eval_episodes == 10 and len(job.last_result.returns) == 50
    np.testing.assert_array_equal(final_starts(job), replay.observations[:, 0])


@pytest.mark.slow
def test_reference_levels_and_final_evaluation_share_the_episodes(smoke_jobs):
    job = smoke_jobs[0]
    info = ENVS["pendulum"]
    expert = expert_policy(info.make_expert(gym.make(info.gym_id)))
    replayed = Evaluator(info.gym_id, {}, evaluation_seeds(0, 50)).evaluate(expert)
    np.testing.assert_array_equal(replayed.observations[:, 0], final_starts(job))
    assert replayed.returns.mean() == pytest.approx(JobSummary.load(job.out_dir).reference.expert_return_mean, rel=1e-6)


@pytest.mark.slow
def test_the_summary_splits_the_job_time_by_part(smoke_jobs):
    summary = JobSummary.load(smoke_jobs[0].out_dir)
    parts = ("ppo_rollouts", "ppo_updates", "reward_updates", "evaluations", "final_evaluation", "reference_levels")
    assert all(summary.timings[part] > 0 for part in parts), summary.timings
    assert sum(summary.timings.values()) < summary.wall_time_s
    # the final evaluation runs 50 episodes, a periodic one 10: two periodic ones cost less than it
    assert summary.timings["evaluations"] < summary.timings["final_evaluation"]


@pytest.fixture(scope="module")
def uneven_budget_runs(tmp_path_factory):
    """Every registered method on a budget that is not a multiple of the rollout (1024 env steps)."""
    tmp = tmp_path_factory.mktemp("uneven")
    metrics = {}
    for name in sorted(METHODS):
        run = compose_run(
            f"method={name}",
            *SMOKE_OVERRIDES.get(name, []),
            *method_overrides(name, tmp),
            "experiment.total_timesteps=2500",
            "experiment.eval_every=1500",
            "experiment.n_eval_episodes=2",  # the evaluations' timesteps are what these tests read
            "experiment.n_final_eval_episodes=2",
            f"demos.cache_dir={tmp / 'demos'}",
        )
        summary = Job(run, tmp / name).execute()
        assert summary.ok, summary.error
        metrics[name] = (summary, pd.read_csv(tmp / name / "metrics.csv"))
    return metrics


@pytest.mark.slow
def test_budgets_are_rounded_up_to_whole_rollouts_alike(uneven_budget_runs):
    assert rounded_budget(2500, 1024) == 3072 and rounded_budget(3072, 1024) == 3072
    for name, (summary, metrics) in uneven_budget_runs.items():
        assert summary.total_timesteps == summary.timesteps_done == 3072, name
        assert summary.requested_total_timesteps == 2500


@pytest.mark.slow
def test_every_method_is_evaluated_at_the_same_timesteps(uneven_budget_runs):
    columns = {name: list(metrics["timesteps"]) for name, (_, metrics) in uneven_budget_runs.items()}
    # eval_every=1500: rollout ends at 1024, 2048, 3072 -> 2048 is the first >= 1500 after 0; then the final policy
    assert all(steps == [0, 2048, 3072] for steps in columns.values()), columns


def ppo_buffer_states(ppo: PPO) -> np.ndarray:
    """The last rollout's observations as SB3 stored them, time-major [n_steps * n_envs, obs_dim] like a
    Rollout's states (after PPO's update SB3 has flattened its buffer env-major)."""
    buffer = ppo.rollout_buffer
    obs = (
        buffer.observations.reshape(buffer.n_envs, buffer.buffer_size, -1)
        if buffer.generator_ready
        else buffer.observations.transpose(1, 0, 2)
    )
    return obs.transpose(1, 0, 2).reshape(-1, obs.shape[-1])


class SpyMethod:
    """Wraps a method's on_rollout_end to keep every Rollout it receives."""

    def __init__(self, method):
        self.rollouts, self._update = [], method.on_rollout_end
        method.on_rollout_end = self

    def __call__(self, rollout):
        self.rollouts.append(rollout)
        return self._update(rollout)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["texb", "gail"])
def test_methods_receive_the_rollout_before_ppo_updates_on_it(tmp_path, name):
    job = Job(compose_run(f"method={name}", f"demos.cache_dir={tmp_path / 'demos'}"), tmp_path / "job")
    job.setup()
    spy = SpyMethod(job.method)
    updates_seen, update = [], spy._update

    def update_noting_ppo_updates(rollout):
        updates_seen.append(job.ppo._n_updates)
        return update(rollout)

    spy._update = update_noting_ppo_updates
    job.ppo.learn(2048, callback=RolloutEndHook(job))
    assert [r.num_timesteps for r in spy.rollouts] == [1024, 2048]
    assert updates_seen == [0, job.ppo.n_epochs]  # before PPO's update on each rollout (SB3 counts epochs)
    # the states are the very ones PPO's buffer holds for the last rollout (no normalization here)
    np.testing.assert_array_equal(spy.rollouts[-1].states, ppo_buffer_states(job.ppo))


@pytest.mark.slow
def test_methods_learn_from_raw_states_when_the_policy_sees_normalized_ones(tmp_path):
    run = compose_run(
        "method=texb",
        "ppo.normalize_observations=true",
        "ppo.normalize_rewards=true",
        f"demos.cache_dir={tmp_path / 'demos'}",
    )
    job = Job(run, tmp_path / "job")
    job.setup()
    spy = SpyMethod(job.method)
    job.ppo.learn(2048, callback=RolloutEndHook(job))
    states = spy.rollouts[-1].states
    buffer = ppo_buffer_states(job.ppo)
    assert not np.allclose(states, buffer, atol=1e-2)  # PPO's buffer holds normalized observations
    np.testing.assert_allclose(states[:, 0] ** 2 + states[:, 1] ** 2, 1.0, atol=1e-5)  # raw (cos, sin, theta_dot)
    # raw Pendulum dynamics hold between consecutive states of each env: theta' = theta + theta_dot' dt
    per_env = states.reshape(-1, run.ppo.n_envs, 3)  # [n_steps, n_envs, 3]; this rollout: env steps 256..511
    theta = np.arctan2(per_env[..., 1], per_env[..., 0])
    gap = np.angle(np.exp(1j * (theta[1:] - theta[:-1] - 0.05 * per_env[1:, :, 2])))
    gap = np.delete(gap, 400 - 256 - 1, axis=0)  # the auto-reset after the first 200-step episode ... at 400
    np.testing.assert_allclose(gap, 0, atol=1e-4)


@pytest.mark.slow
def test_saved_normalization_reproduces_the_final_evaluation(tmp_path):
    run = compose_run("method=oracle", "ppo.normalize_observations=true", f"demos.cache_dir={tmp_path / 'demos'}")
    job = Job(run, tmp_path / "job")
    summary = job.execute()
    info = ENVS["pendulum"]
    policy = saved_policy(tmp_path / "job", DummyVecEnv([lambda: gym.make(info.gym_id)]))  # PPO.load + frozen stats
    replay = Evaluator(info.gym_id, {}, evaluation_seeds(run.seed, run.experiment.n_final_eval_episodes)).evaluate(
        policy
    )
    assert replay.returns.mean() == pytest.approx(summary.final_return, rel=1e-6)


@pytest.mark.slow
def test_a_method_sees_no_true_reward_unless_it_declares_it(tmp_path):
    assert {f.name for f in dataclasses.fields(MethodContext)} >= {"true_state_reward"}
    for name, method_class in METHODS.items():
        run = compose_run(f"method={name}", *method_overrides(name, tmp_path), f"demos.cache_dir={tmp_path / 'demos'}")
        job = Job(run, tmp_path / name)
        job.setup()
        assert (job.method.context.true_state_reward is not None) == (name == "oracle"), name
        assert method_class.uses_true_reward == (name == "oracle")
        job.evaluator.close()


def test_episodes_are_assembled_across_rollouts_and_handed_over_when_due():
    venv = RolloutRecorder(make_vec_env("irlbench/Pendulum-v1", n_envs=2, seed=0))
    batcher, handed = EpisodeBatcher(every=500), []

    class Feed(BaseCallback):
        def _on_step(self):
            return True

        def _on_rollout_end(self):
            episodes = batcher.add(venv.pop_rollout(self.model.num_timesteps))
            handed.append((self.model.num_timesteps, None if episodes is None else len(episodes)))
            for episode in episodes or []:
                # consecutive Pendulum states: theta_{t+1} = theta_t + theta_dot_{t+1} dt (none lost or doubled)
                assert episode.states.shape == (200, 3) and isinstance(episode.success, bool)
                theta = np.arctan2(episode.states[:, 1], episode.states[:, 0])
                gap = np.angle(np.exp(1j * (theta[1:] - theta[:-1] - 0.05 * episode.states[1:, 2])))
                np.testing.assert_allclose(gap, 0, atol=1e-4)

    ppo = PPO("MlpPolicy", venv, n_steps=150, batch_size=100, n_epochs=1, seed=0)
    ppo.learn(1200, callback=Feed())  # rollouts of 300 steps end mid-episode
    # per env, episodes end at its steps 200, 400, 600. 300 total: none yet, not due; 600: due, 2 episodes
    # (step 200 of each env); 900: not due (300 < 500); 1200: due, the 4 ended at steps 400 and 600.
    assert handed == [(300, None), (600, 2), (900, None), (1200, 4)]
