"""``python -m irlbench.robustness <sweep dir> [<sweep dir> ...]``: finished jobs' saved policies under
perturbations.

For each finished job (status ok, with ``policy.zip``) below the sweep folders, the saved final policy
(with its frozen observation normalization, as the final evaluation ran it) runs the job's final
evaluation episodes (evaluation protocol 3: ``experiment.n_final_eval_episodes`` of the job's seed;
protocol 2: its ``n_eval_episodes``, seeded as then) at each level of ``grid``: observation noise,
action noise and each dynamics shift alone (``irlbench.envs.perturbations``, the envs' dynamics options),
on top of the job's own env options. The expert (the job's own reference expert: its ``demos.expert``, else the
env's scripted expert) and a uniform random policy run the same episodes under
the same perturbation, so each level has its own normalized score ``(agent - random) / (expert - random)``
(computed once per seed, env options and level, and shared by the jobs that have them in common).

Each job gets ``robustness.csv`` (``COLUMNS``, one row per level and policy), written atomically once its
levels are all done; a job whose file holds every row of the current grid is skipped (resumable).
The cost, the grid's reasons and the columns' meaning: docs/robustness.md.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import pandas as pd
import torch
import yaml
from stable_baselines3.common.vec_env import DummyVecEnv
from tqdm.auto import tqdm

from irlbench.envs import ENVS
from irlbench.errors import InputError
from irlbench.evaluation import (
    EVAL_SEED_BASE,
    Evaluator,
    evaluation_seeds,
    expert_policy,
    random_policy,
    saved_policy,
)
from irlbench.summary import JobSummary, find_job_dirs

FILENAME = "robustness.csv"
COLUMNS = (
    "perturbation",  # the env.kwargs option the level sets, or NOMINAL
    "level",  # the grid level: a noise std (fraction of the spread / of the action range) or a dynamics factor
    "value",  # the env.kwargs value set: the level, or for a dynamics shift level x the job's own value
    "policy",  # one of POLICIES
    "return_mean",  # true env return over the episodes
    "return_std",
    "success_rate",  # NaN where the env reports no success
    "normalized_score",  # (return_mean - random's) / (expert's - random's) at the same level; NaN if they tie
    "n_episodes",
)
NOMINAL = "none"  # the job's own env options, unperturbed: the job's final evaluation again
POLICIES = ("agent", "expert", "random")
NOISE_OPTIONS = ("obs_noise_std", "action_noise_std")  # the env options of the noise levels; the rest are dynamics
OBS_NOISE_LEVELS = (0.01, 0.03, 0.1)  # env.kwargs.obs_noise_std (0 is the nominal level)
ACTION_NOISE_LEVELS = (0.1, 0.3)  # env.kwargs.action_noise_std
DYNAMICS_FACTORS = (0.8, 1.2)  # times the job's own value of each dynamics option


@dataclass(frozen=True)
class Level:
    """One perturbation of the grid: ``env.kwargs.<perturbation> = value`` (NOMINAL: none)."""

    perturbation: str
    level: float
    value: float

    def env_kwargs(self, job_kwargs: dict) -> dict:
        return dict(job_kwargs) if self.perturbation == NOMINAL else {**job_kwargs, self.perturbation: self.value}


def grid(env_name: str, job_kwargs: dict) -> list[Level]:
    """The nominal level, each noise level (where the env takes the noise options), and each of its dynamics
    options (``EnvInfo.dynamics_options``) at each factor of the job's value."""
    info, levels = ENVS[env_name], [Level(NOMINAL, 0.0, 0.0)]
    if set(NOISE_OPTIONS) <= set(info.option_rules()):
        for option, stds in zip(NOISE_OPTIONS, (OBS_NOISE_LEVELS, ACTION_NOISE_LEVELS)):
            levels += [Level(option, std, std) for std in stds]
    for option, default in info.dynamics_options().items():
        own = float(job_kwargs.get(option, default))
        levels += [Level(option, factor, factor * own) for factor in DYNAMICS_FACTORS]
    return levels


def final_episode_seeds(summary: JobSummary, experiment: dict, where: Path) -> list[int]:
    """The reset seeds of the job's final evaluation episodes, as its evaluation protocol drew them."""
    if summary.protocol_version == 3:
        return evaluation_seeds(summary.seed, int(experiment["n_final_eval_episodes"]))
    if summary.protocol_version == 2:  # episode i of seed s reset with s + 1,000,000 + i, n_eval_episodes of them
        return [summary.seed + EVAL_SEED_BASE + i for i in range(int(experiment["n_eval_episodes"]))]
    raise InputError(
        f"{where}: evaluation protocol {summary.protocol_version} drew new episodes at every evaluation, so its "
        "final episodes are unknown; rerun the job"
    )


@dataclass(frozen=True)
class RobustnessJob:
    """A finished job, what its robustness evaluation needs, and its grid."""

    job_dir: Path
    summary: JobSummary
    env_kwargs: dict  # the job's own env.kwargs
    seeds: tuple[int, ...]  # its final evaluation episodes' reset seeds
    levels: tuple[Level, ...]
    # the expert of its reference levels, as the trainer chose it: its demos.expert (path, algorithm), else None
    # for the env's scripted expert
    given_expert: tuple[str, str | None] | None = None

    @classmethod
    def load(cls, job_dir: Path, summary: JobSummary) -> RobustnessJob:
        config = yaml.safe_load((job_dir / "config.yaml").read_text())
        env_kwargs = dict(config["env"].get("kwargs") or {})
        demos = config.get("demos") or {}
        given = (demos["expert"], demos.get("expert_algo")) if demos.get("expert") else None
        if given is None and not ENVS[summary.env].has_expert:
            raise InputError(
                f"{job_dir}: env {summary.env} has no scripted expert (EnvInfo.make_expert) and the job had no "
                "demos.expert: an expert's score at each level normalizes the grid"
            )
        levels = tuple(grid(summary.env, env_kwargs))
        if len(levels) == 1:
            raise InputError(
                f"{job_dir}: env {summary.env} has no robustness grid: its make_env takes no noise options "
                "(irlbench.envs.perturbations.with_noise) and it declares no EnvInfo.dynamics_options"
            )
        for level in levels:  # every level's options, checked before any evaluation runs
            ENVS[summary.env].check_options(level.env_kwargs(env_kwargs))
        seeds = tuple(final_episode_seeds(summary, config["experiment"], job_dir))
        return cls(job_dir, summary, env_kwargs, seeds, levels, given)

    @property
    def csv_path(self) -> Path:
        return self.job_dir / FILENAME

    def is_done(self) -> bool:
        """Whether ``robustness.csv`` holds every row of the current grid, each on all the job's episodes."""
        if not self.csv_path.is_file():
            return False
        try:
            done = pd.read_csv(self.csv_path)
        except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError):
            return False
        if tuple(done.columns) != COLUMNS or not (done["n_episodes"] == len(self.seeds)).all():
            return False
        expected = {
            _row_key(level.perturbation, level.level, level.value, p) for level in self.levels for p in POLICIES
        }
        found = {_row_key(*row) for row in done[["perturbation", "level", "value", "policy"]].itertuples(index=False)}
        return found == expected and len(done) == len(expected)


def _row_key(perturbation: str, level: float, value: float, policy: str) -> tuple:
    return perturbation, round(float(level), 9), round(float(value), 9), policy


def finished_jobs(sweep_dirs: list[Path]) -> tuple[list[RobustnessJob], int]:
    """The finished jobs with a saved policy below the folders, and how many finished jobs lack one."""
    jobs, without_policy = [], 0
    for job_dir in find_job_dirs(sweep_dirs):
        summary = JobSummary.load(job_dir)
        if not summary.ok:
            continue
        if (job_dir / "policy.zip").is_file() and (job_dir / "config.yaml").is_file():
            jobs.append(RobustnessJob.load(job_dir, summary))
        else:
            without_policy += 1
    return jobs, without_policy


def _scores(result, n_episodes: int) -> dict[str, float]:
    metrics = result.metrics()
    return {
        "return_mean": metrics["eval_return_mean"],
        "return_std": metrics["eval_return_std"],
        "success_rate": metrics["eval_success_rate"],
        "n_episodes": n_episodes,
    }


class RobustnessEvaluator:
    """Evaluates jobs at their grid levels; keeps the expert's and random policy's scores per (env,
    env options, episodes), which every job of the same seed and options shares."""

    def __init__(self, progress: tqdm):
        self.progress = progress
        self.references: dict[tuple, dict[str, dict[str, float]]] = {}

    def evaluate(self, job: RobustnessJob) -> pd.DataFrame:
        info = ENVS[job.summary.env]
        spaces = DummyVecEnv([lambda: gym.make(info.gym_id, **job.env_kwargs)])  # VecNormalize.load needs spaces
        agent = saved_policy(job.job_dir, spaces)
        spaces.close()
        rows = []
        for level in job.levels:
            kwargs = level.env_kwargs(job.env_kwargs)
            evaluator = Evaluator(info.gym_id, kwargs, job.seeds)
            try:
                scores = {"agent": _scores(evaluator.evaluate(agent), len(job.seeds))}
                key = _reference_key(job, kwargs)
                if key not in self.references:
                    env = evaluator.envs[0]
                    self.references[key] = {
                        "expert": _scores(evaluator.evaluate(_reference_expert(job, env)), len(job.seeds)),
                        "random": _scores(
                            evaluator.evaluate(random_policy(env.action_space, job.seeds[0])), len(job.seeds)
                        ),
                    }
                scores.update(self.references[key])
            finally:
                evaluator.close()
            expert, random = scores["expert"]["return_mean"], scores["random"]["return_mean"]
            for policy in POLICIES:
                score = scores[policy]
                normalized = (score["return_mean"] - random) / (expert - random) if expert != random else math.nan
                rows.append(
                    {
                        "perturbation": level.perturbation,
                        "level": level.level,
                        "value": level.value,
                        "policy": policy,
                        **score,
                        "normalized_score": normalized,
                    }
                )
            self.progress.update()
        return pd.DataFrame(rows, columns=list(COLUMNS))


def _reference_key(job: RobustnessJob, env_kwargs: dict) -> tuple:
    """What the expert's and random policy's scores depend on: the env, its options, the episodes, the expert."""
    gym_id = ENVS[job.summary.env].gym_id
    return gym_id, json.dumps(env_kwargs, sort_keys=True, default=str), job.seeds, job.given_expert


def _reference_expert(job: RobustnessJob, env: gym.Env):
    """The job's reference expert, as its trainer's (``demo_sources.reference_expert``): its demos.expert, else the
    env's scripted expert."""
    if job.given_expert is None:
        return expert_policy(ENVS[job.summary.env].make_expert(env))
    from irlbench.expert import load_policy  # SB3's loading only where a job names its expert

    return load_policy(*job.given_expert, env)


def write_atomically(table: pd.DataFrame, path: Path) -> None:
    tmp = path.with_name(path.name + ".tmp")
    table.to_csv(tmp, index=False)
    tmp.replace(path)


def _sharing_references(jobs: list[RobustnessJob]) -> list[list[RobustnessJob]]:
    """``jobs`` grouped by what their expert's and random policy's levels depend on (env, env options, episodes,
    expert), the largest group first: a group's references are computed once, in one process."""
    groups: dict[tuple, list[RobustnessJob]] = {}
    for job in jobs:  # a job's grid is a function of its env and options: the same key at every level
        groups.setdefault(_reference_key(job, job.env_kwargs), []).append(job)
    return sorted(groups.values(), key=len, reverse=True)


def _evaluate_group(jobs: list[RobustnessJob]) -> int:
    """In a worker process: each job's ``robustness.csv``, written as it is done; returns the levels evaluated."""
    torch.set_num_threads(1)
    with tqdm(disable=True) as progress:
        evaluator = RobustnessEvaluator(progress)
        for job in jobs:
            write_atomically(evaluator.evaluate(job), job.csv_path)
    return sum(len(job.levels) for job in jobs)


def run(sweep_dirs: list[Path], *, progress_bar: bool = True, n_jobs: int = 1) -> tuple[int, int]:
    """Writes each finished job's ``robustness.csv``; returns (jobs evaluated, jobs already done). With ``n_jobs``
    > 1, groups of jobs that share their reference levels run in that many processes (the same numbers: each
    evaluation is seeded by its episodes alone)."""
    for folder in sweep_dirs:
        if not folder.is_dir():
            raise InputError(f"not a folder: {folder}")
    if n_jobs < 1:
        raise InputError(f"--jobs must be >= 1 (got {n_jobs})")
    jobs, without_policy = finished_jobs(sweep_dirs)
    if not jobs:
        lacking = f" ({without_policy} finished jobs have no policy.zip)" if without_policy else ""
        raise InputError(f"no finished job with a policy.zip below {', '.join(map(str, sweep_dirs))}{lacking}")
    todo = [job for job in jobs if not job.is_done()]
    with tqdm(
        total=sum(len(job.levels) for job in todo), desc="robustness", unit="level", disable=not progress_bar
    ) as progress:
        if n_jobs > 1 and todo:
            from joblib import Parallel, delayed

            groups = _sharing_references(todo)
            workers = Parallel(n_jobs=min(n_jobs, len(groups)), return_as="generator_unordered")
            for levels in workers(delayed(_evaluate_group)(group) for group in groups):
                progress.update(levels)
        else:
            evaluator = RobustnessEvaluator(progress)
            for job in todo:
                progress.set_postfix_str(f"{job.summary.method} {job.summary.env} seed {job.summary.seed}")
                write_atomically(evaluator.evaluate(job), job.csv_path)
    return len(todo), len(jobs) - len(todo)


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="python -m irlbench.robustness",
        description="Evaluate every finished job's saved policy under observation noise, action noise and "
        f"dynamics shifts; writes {FILENAME} beside each job (docs/robustness.md).",
    )
    parser.add_argument("sweep_dirs", nargs="+", type=Path, help="sweep folders (searched for **/summary.json)")
    parser.add_argument("--no-progress-bar", action="store_true", help="no progress bar (e.g. in batch logs)")
    parser.add_argument(
        "--jobs",
        type=int,
        default=1,
        help="processes (default 1); jobs sharing their expert's and random levels (env, options, episodes) run "
        "in one, which computes those levels once",
    )
    return parser.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    torch.set_num_threads(1)  # small policies: one thread is fastest, and jobs may share the machine
    try:
        evaluated, done = run(args.sweep_dirs, progress_bar=not args.no_progress_bar, n_jobs=args.jobs)
    except InputError as exc:
        print(f"irlbench.robustness: {exc}", file=sys.stderr)
        return 2
    print(f"irlbench.robustness: wrote {FILENAME} for {evaluated} jobs ({done} already done)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
