"""Labels and the job table: what each job is called in the report, and one row per job.

A job's label is its method plus every setting that can change a result (``variant.variant_label``), so the
variants of a sweep are compared, never pooled. Rows come from ``load.JobRecord`` (never from files).
"""

from __future__ import annotations

import math
import re
from typing import TYPE_CHECKING

import pandas as pd

from irlbench.algos.transfer import TRANSFER
from irlbench.report.paths import readable

if TYPE_CHECKING:
    from irlbench.report.load import JobRecord

REFERENCE_KEYS = ("expert_return_mean", "expert_success_rate", "random_return_mean", "random_success_rate")
SUMMARY_KEYS = (
    "method",
    "env",
    "seed",
    "experiment",
    "status",
    "error",
    "diverged_at_timestep",
    "timesteps_done",
    "total_timesteps",
    "wall_time_s",
    "config_hash",
    "git_revision",
    "protocol_version",
)
SOURCE_COLUMNS = ("source", "source_config_hash", "source_path")  # transfer jobs: the job whose reward they train on
JOB_COLUMNS = (
    *SUMMARY_KEYS,
    "algorithm",
    *REFERENCE_KEYS,
    "final_return",
    "final_return_std",
    "final_success_rate",
    "path",
    *SOURCE_COLUMNS,
)
REFERENCE_METHOD = "oracle"  # PPO on the true reward: a reference level, not a baseline
TRANSFER_REFERENCE = f"{TRANSFER}[{REFERENCE_METHOD}]"  # a fresh agent on the oracle's reward.pt: the true reward
REFERENCE_LABELS = (REFERENCE_METHOD, TRANSFER_REFERENCE)  # references in every table, figure and sentence
PROTOCOL_SUFFIX = re.compile(r" \(protocol \d+\)$")  # the label of jobs of an older protocol in a report


def is_reference(label: str) -> bool:
    """Whether a label is a reference, never a learned reward: the oracle in any variant, and the transfer
    of the oracle's reward (any source variant, any setting of its own, e.g. a shifted env), of any protocol."""
    base = PROTOCOL_SUFFIX.sub("", label)
    variants = (f"{REFERENCE_METHOD}[", f"{TRANSFER_REFERENCE}[", f"{TRANSFER}[{REFERENCE_METHOD}[")
    return base in REFERENCE_LABELS or base.startswith(variants)


ENV_OPTIONS_GROUP = re.compile(r"^(?P<base>.+)\[(?P<settings>env\.kwargs\.[^\[\]]*)\]$")  # "<label>[env.kwargs...]"


def split_env_variant(label: str) -> tuple[str, str | None]:
    """(the label this one differs from by env options alone, those options): ``transfer[texb][env.kwargs.m=1.2]``
    -> (``transfer[texb]``, ``env.kwargs.m=1.2``), ``texb[env.kwargs.obs_noise_std=0.1]`` -> (``texb``, ...), the
    protocol suffix kept on the base; (label, None) where the last settings are not all env options
    (``texb[alpha=0.2, env.kwargs.m=1.2]``) or there are none."""
    suffix = PROTOCOL_SUFFIX.search(label)
    match = ENV_OPTIONS_GROUP.match(PROTOCOL_SUFFIX.sub("", label))
    if match is None or not all(s.startswith("env.kwargs.") for s in match["settings"].split(", ")):
        return label, None
    return match["base"] + (suffix.group() if suffix else ""), match["settings"]


def is_transfer(label: str) -> bool:
    """Whether a label is a reward-transfer job's: a fresh agent on another job's frozen reward."""
    return label.startswith(f"{TRANSFER}[")


def named(label: str) -> str:
    """A label as a summary sentence or ranking names it: references say so."""
    return f"{label} (reference)" if is_reference(label) else label


def job_row(record: JobRecord) -> dict:
    """One row of the jobs table (columns ``JOB_COLUMNS``): ``method`` is the label, ``algorithm`` the
    registry name."""
    summary = record.summary
    row = {key: getattr(summary, key) for key in SUMMARY_KEYS}
    final = summary.final or {}
    row.update(
        method=record.label,
        algorithm=summary.method,
        **{key: getattr(summary.reference, key) if summary.reference else math.nan for key in REFERENCE_KEYS},
        final_return=final.get("eval_return_mean", math.nan),
        final_return_std=final.get("eval_return_std", math.nan),
        final_success_rate=final.get("eval_success_rate", math.nan),
        path=readable(record.path),
        source=record.source.label if record.source else None,
        source_config_hash=record.source.config_hash if record.source else None,
        source_path=record.source.path if record.source else None,
    )
    return row


def jobs_table(records: list[JobRecord]) -> pd.DataFrame:
    """One row per record, in the records' order (env, label, seed, path)."""
    jobs = pd.DataFrame([job_row(r) for r in records], columns=list(JOB_COLUMNS))
    return jobs.astype({"seed": int, "wall_time_s": float, **{key: float for key in REFERENCE_KEYS}})


def ok_jobs(jobs: pd.DataFrame) -> pd.DataFrame:
    """Only finished jobs enter statistics: diverged/failed ones have no final result."""
    return jobs[jobs["status"] == "ok"].reset_index(drop=True)


def curves_table(records: list[JobRecord]) -> pd.DataFrame:
    """Long table of every evaluation of ``records``: metrics.csv rows + method (the label), env, seed, path."""
    frames = [
        r.metrics.assign(method=r.label, env=r.summary.env, seed=r.summary.seed, path=readable(r.path))
        for r in records
        if not r.metrics.empty
    ]
    if not frames:
        return pd.DataFrame(columns=["method", "env", "seed", "path", "timesteps", "eval_return_mean"])
    return pd.concat(frames, ignore_index=True)
