"""Reading jobs: every job folder below the sweep folders, loaded once into a typed ``JobRecord``.

This is the only module of the report that opens a job's files; every table is a function of the
records (``tables.compute_tables``). Folder names are never parsed (Hydra's override_dirname is not a
stable format): what a job is comes from its ``summary.json`` (``irlbench.summary.JobSummary``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from irlbench.demos import Rerecording, job_demonstrations
from irlbench.report.paths import readable
from irlbench.report.variant import Variant, summary_variant, with_protocols
from irlbench.robustness import FILENAME as ROBUSTNESS
from irlbench.summary import JobSummary, find_job_dirs

METRICS = "metrics.csv"
REWARD = "reward.pt"
EVAL_ROLLOUTS = "eval_rollouts.npz"
POLICY = "policy.zip"
VECNORMALIZE = "vecnormalize.pkl"
# The report's agent-visited states: the first episodes of the final evaluation (all 20 of protocol 2,
# 20 of protocol 3's 50), fewer where 20 would hold more than AGENT_STATE_STEPS states or AGENT_STATE_VALUES
# observation values, so that an archive keeps only those (irlbench.archive) and stays within its data budget
# (docs/reports.md): Pendulum and TIAGo reach all 20, TIAGo push 10 (28 dimensions), HalfCheetah 3 (1,000 steps).
AGENT_STATE_EPISODES = 20
AGENT_STATE_STEPS = 4_000  # 20 episodes of Pendulum's 200 steps
AGENT_STATE_VALUES = 60_000  # 240 KB of float32; TIAGo reach's 20 x 100 x 18 = 36,000


def agent_state_episodes(episode_steps: int, obs_dim: int) -> int:
    """How many of the first final-evaluation episodes, each padded to ``episode_steps`` states of ``obs_dim``
    values, the report reads."""
    return max(
        1,
        min(AGENT_STATE_EPISODES, AGENT_STATE_STEPS // episode_steps, AGENT_STATE_VALUES // (episode_steps * obs_dim)),
    )


@dataclass(frozen=True)
class SourceRef:
    """What a transfer job's ``method_details["source"]`` says of the job whose reward it trains on."""

    variant: Variant  # the source's (``variant.source_variant``)
    config_hash: str | None
    path: str | None  # as recorded by the transfer job

    @property
    def label(self) -> str:
        return self.variant.label


@dataclass(frozen=True, eq=False)
class JobRecord:
    """One job folder, every file the report uses read once. Absent files are ``None`` (an empty
    DataFrame for ``metrics``): a failed job may have left nothing but its summary."""

    path: Path  # the job folder, resolved
    summary: JobSummary
    variant: Variant  # what every table groups by (``variant.job_variant``, ``transfer_variant``)
    source: SourceRef | None  # transfer jobs only
    metrics: pd.DataFrame  # metrics.csv: one row per evaluation
    reward: torch.jit.ScriptModule | None  # reward.pt, in float64 (recovery.py says why): [B, obs_dim] -> [B]; None
    # also where it is r(s, a) (``JobSummary.reward_takes_actions``): every table and figure of it evaluates r(s)
    expert_states: np.ndarray | None  # the job's demonstrations, [N * (T+1), obs_dim]
    rerecorded: Rerecording | None  # where the demonstrations read are a re-recording of the lost originals
    agent_states: np.ndarray | None  # eval_rollouts.npz, its first episodes' states (agent_state_episodes)
    policy: Path | None  # policy.zip, for replays (pictures)
    vecnormalize: Path | None  # vecnormalize.pkl, beside the policy when it was trained with one
    robustness: pd.DataFrame | None  # robustness.csv (python -m irlbench.robustness): the policy under perturbations

    @property
    def label(self) -> str:
        """The variant's label, for display."""
        return self.variant.label

    @property
    def ok(self) -> bool:
        return self.summary.ok


def _optional(path: Path) -> Path | None:
    return path if path.is_file() else None


def _csv(path: Path) -> pd.DataFrame | None:
    return pd.read_csv(path) if path.is_file() and path.stat().st_size > 0 else None


def _metrics(job_dir: Path) -> pd.DataFrame:
    metrics = _csv(job_dir / METRICS)
    return pd.DataFrame() if metrics is None else metrics


def _states(array: np.ndarray) -> np.ndarray:
    """[episodes, T, obs_dim] -> [visited states, obs_dim]: the NaN padding after a short episode dropped."""
    states = array.reshape(-1, array.shape[-1])
    return states[~np.isnan(states).any(axis=1)]


def _expert_states(job_dir: Path) -> np.ndarray:
    """The job's demonstrations: its demos.npz, or the file of the archive's store its demos.sha256 names."""
    return job_demonstrations(job_dir).states


def _agent_states(job_dir: Path) -> np.ndarray | None:
    if not (job_dir / EVAL_ROLLOUTS).is_file():
        return None
    with np.load(job_dir / EVAL_ROLLOUTS) as rollouts:
        observations = rollouts["observations"]
        return _states(observations[: agent_state_episodes(*observations.shape[1:])])


def load_record(job_dir: Path) -> JobRecord:
    """The record of the job in ``job_dir``; demonstrations and eval rollouts only where a reward.pt
    makes them useful (reward recovery and landscapes)."""
    job_dir = Path(job_dir).resolve()
    summary = JobSummary.load(job_dir)
    variant = summary_variant(summary)
    recorded = summary.method_details.get("source")
    source = None if recorded is None else SourceRef(variant.source, recorded.get("config_hash"), recorded.get("path"))
    reward_path = job_dir / REWARD
    has_reward = reward_path.is_file() and not summary.reward_takes_actions
    return JobRecord(
        path=job_dir,
        summary=summary,
        variant=variant,
        source=source,
        metrics=_metrics(job_dir),
        reward=torch.jit.load(str(reward_path)).double() if has_reward else None,
        expert_states=_expert_states(job_dir) if has_reward else None,
        rerecorded=Rerecording.load(job_dir) if has_reward else None,
        agent_states=_agent_states(job_dir) if has_reward else None,
        policy=_optional(job_dir / POLICY),
        vecnormalize=_optional(job_dir / VECNORMALIZE),
        robustness=_csv(job_dir / ROBUSTNESS),
    )


def _sort_key(record: JobRecord) -> tuple:
    return record.summary.env, record.label, record.summary.seed, readable(record.path)


def protocol_labelled(records: list[JobRecord]) -> list[JobRecord]:
    """``records`` with the protocol of each job older than the newest in its variant (``with_protocols``)."""
    variants = with_protocols([r.variant for r in records], [r.summary.protocol_version for r in records])
    return [r if v == r.variant else replace(r, variant=v) for r, v in zip(records, variants, strict=True)]


def load_records(sweep_dirs: list[Path]) -> list[JobRecord]:
    """Every job below ``sweep_dirs``, each once (``protocol_labelled``), sorted by env, label, seed and path."""
    return sorted(protocol_labelled([load_record(d) for d in find_job_dirs(sweep_dirs)]), key=_sort_key)


def source_records(records: list[JobRecord]) -> dict[str, JobRecord]:
    """For each transfer job (by path) the finished job whose reward it trains on: among ``records`` (same
    config hash), else loaded from the path the transfer job recorded; sources found nowhere, or not
    finished, are left out."""
    by_hash = {r.summary.config_hash: r for r in records if r.ok}
    found = {}
    for record in records:
        if record.source is None or not record.ok:
            continue
        source = by_hash.get(record.source.config_hash)
        if source is None and record.source.path and (Path(record.source.path) / "summary.json").is_file():
            source = load_record(Path(record.source.path))
        if source is not None and source.ok:
            found[str(record.path)] = source
    return found
