"""Every table of the report, computed from the loaded jobs (``load.JobRecord``): no table opens a file."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from irlbench.report import (
    claim_rules,
    claims,
    curve_stats,
    env_variants,
    headline,
    intervals,
    plots,
    provenance,
    recovery,
    robustness,
    stats,
    transfer,
)
from irlbench.report.collect import curves_table, jobs_table, ok_jobs
from irlbench.report.load import JobRecord
from irlbench.report.variant import Variant

PROBLEM_COLUMNS = ["method", "env", "seed", "status", "diverged_at_timestep", "error", "path"]


@dataclass
class Tables:
    """Everything the report states, computed from the loaded jobs alone."""

    records: list[JobRecord]  # every job, sorted as ``jobs``
    jobs: pd.DataFrame
    final_performance: pd.DataFrame
    aggregate: pd.DataFrame
    probability_of_improvement: pd.DataFrame
    recovery_per_job: pd.DataFrame
    reward_recovery: pd.DataFrame
    landscape_jobs: list[JobRecord]  # per env with a landscape, the job per method its figure shows
    transfer: pd.DataFrame  # reward transfer: transfer[<source>] jobs vs their sources (transfer.transfer_table)
    curve_stats: pd.DataFrame  # per env and method: learning-curve statistics (curve_stats.curve_statistics)
    claims: pd.DataFrame  # the paper's claims, one verdict per rule and variant set (claims.claims_table)
    claims_files: list[tuple[str, Path, str]]  # per env with a rules file: env, file, its git revision
    robustness_scores: pd.DataFrame  # per job, perturbation and level: scores (robustness.robustness_scores)
    robustness: pd.DataFrame  # per env, label, perturbation and level: IQM score with CI (robustness.robustness_table)
    env_variants: pd.DataFrame  # trained in a changed env vs nominal, same seeds (env_variants.variant_table)
    provenance: pd.DataFrame  # per env, each combination of package versions and platform (provenance.provenance_table)
    target: str  # the method whose probability of improvement over the others is reported
    headline_labels: dict[str, list[str]]  # per env: the defaults set and the references (headline.headline_labels)
    improvement_matrix: pd.DataFrame  # P(row > column) over headline_labels (stats.probability_of_improvement_matrix)
    variants: dict[str, Variant]  # label -> Variant of every label a table holds: the jobs' and the experts'
    headline: pd.DataFrame | None = None  # the first screen's table (headline.headline_table), from the tables above

    @property
    def problems(self) -> pd.DataFrame:
        return self.jobs[self.jobs["status"] != "ok"][PROBLEM_COLUMNS]

    @property
    def ok_records(self) -> list[JobRecord]:
        return [r for r in self.records if r.ok]


def compute_tables(
    records: list[JobRecord],
    reps: int = intervals.DRAWS,
    target: str = stats.TARGET_METHOD,
    claims_dir: Path | None = None,
) -> Tables:
    """Every table of the report from ``records``; ``claims_dir``: the folder of ``<env>.yaml`` claims files
    (default: the packaged conf/claims)."""
    claims_dir = claims_dir or claim_rules.claims_dir()
    jobs = jobs_table(records)
    ok = ok_jobs(jobs)
    finished = [r for r in records if r.ok]
    per_job = recovery.recovery_table(finished)
    per_job_curves = curve_stats.per_job_curve_stats(curves_table(finished), ok)
    aggregate = stats.aggregate_iqm(ok, reps)
    robustness_scores = robustness.robustness_scores(finished)
    headline_labels = headline.headline_labels(ok, aggregate)
    tables = Tables(
        records=records,
        jobs=jobs,
        final_performance=stats.final_performance(ok),
        aggregate=aggregate,
        probability_of_improvement=stats.probability_of_improvement(ok, target, reps=reps),
        recovery_per_job=per_job,
        reward_recovery=recovery.recovery_summary(per_job),
        landscape_jobs=plots.landscape_records(finished),
        transfer=transfer.transfer_table(ok, transfer.source_jobs(records), reps),
        curve_stats=curve_stats.curve_statistics(per_job_curves),
        claims=claims.claims_table(ok, per_job_curves, aggregate, claims_dir, recovery=per_job),
        claims_files=claims.rules_files(list(ok["env"].unique()), claims_dir),
        robustness_scores=robustness_scores,
        robustness=robustness.robustness_table(robustness_scores, reps),
        env_variants=env_variants.variant_table(ok, reps),
        provenance=provenance.provenance_table([r.summary for r in records]),
        target=target,
        headline_labels=headline_labels,
        improvement_matrix=stats.probability_of_improvement_matrix(ok, headline_labels, reps),
        variants={**robustness.variants(records), **{r.label: r.variant for r in records}},
    )
    tables.headline = headline.headline_table(
        ok, aggregate, tables.transfer, tables.robustness, tables.claims, tables.variants, reps
    )
    return tables
