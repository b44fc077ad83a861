"""The job table: one row per job, from ``load.JobRecord`` (never from files).

Its ``method`` column is the job's label, the display of its ``variant.Variant`` (the method plus every setting
that can change a result), so the variants of a sweep are compared, never pooled; the ``variant`` column, never
written, carries the Variant itself for the tables that group or compare by its fields.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import pandas as pd

from irlbench.algos.transfer import TRANSFER
from irlbench.report.paths import readable
from irlbench.report.variant import REFERENCE_METHOD, Variant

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
VARIANT = "variant"  # an internal column of the jobs table: each job's ``Variant``, never written
TRANSFER_REFERENCE = Variant(TRANSFER, source=Variant(REFERENCE_METHOD)).label  # a fresh agent on the oracle's reward
REFERENCE_LABELS = (REFERENCE_METHOD, TRANSFER_REFERENCE)  # references in every table, figure and sentence


def variants_of(jobs: pd.DataFrame) -> dict[str, Variant]:
    """label -> its ``Variant``, over rows of the jobs table: how a table keyed by label finds its fields."""
    return dict(zip(jobs["method"], jobs[VARIANT]))


def job_row(record: JobRecord) -> dict:
    """One row of the jobs table (columns ``JOB_COLUMNS`` and ``VARIANT``): ``method`` is the label, ``algorithm``
    the registry name."""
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
        **{VARIANT: record.variant},
    )
    return row


def jobs_table(records: list[JobRecord]) -> pd.DataFrame:
    """One row per record, in the records' order (env, label, seed, path)."""
    jobs = pd.DataFrame([job_row(r) for r in records], columns=[*JOB_COLUMNS, VARIANT])
    return jobs.astype({"seed": int, "wall_time_s": float, **{key: float for key in REFERENCE_KEYS}})


def learned_jobs(jobs: pd.DataFrame) -> pd.DataFrame:
    """The learned-reward methods' rows (``Variant.is_learned``): references and transfer jobs never compete."""
    return jobs[jobs[VARIANT].map(lambda variant: variant.is_learned).astype(bool)]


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
