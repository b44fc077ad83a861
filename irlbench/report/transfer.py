"""Reward transfer: the normalized score of fresh agents trained on a learned reward, never updated
(``transfer[<source>]`` jobs, ``irlbench.transfer``) beside the score their source jobs reached while
learning it. The oracle's transfer, ``transfer[oracle]``, is PPO on the true state reward: the reference.

Verdict rule (``verdict``): a reward *transfers* when the transfer IQM normalized score's 95% CI lower
bound is above 0 (fresh agents clearly beat the random policy), and *does not transfer* otherwise;
no verdict with fewer than ``stats.MIN_RUNS`` transfer runs. Against the score while learning: *below* /
*above* when the two CIs do not overlap, else *like while learning*; *too few runs* with fewer than
``stats.MIN_INTERVAL_RUNS`` transfer or source runs.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import pandas as pd

from irlbench.algos.transfer import TRANSFER
from irlbench.report import stats
from irlbench.report.collect import JOB_COLUMNS, VARIANT, job_row
from irlbench.report.load import source_records

if TYPE_CHECKING:
    from irlbench.report.load import JobRecord
    from irlbench.report.variant import Variant

COLUMNS = [
    "env",
    "method",
    "source",
    "n_runs",
    "iqm_normalized_score",
    "ci_low",
    "ci_high",
    "n_source_runs",
    "learning_iqm_normalized_score",
    "learning_ci_low",
    "learning_ci_high",
    "verdict",
    "versus_learning",
]


def transfer_jobs(ok: pd.DataFrame) -> pd.DataFrame:
    return ok[ok["algorithm"] == TRANSFER].reset_index(drop=True)


def source_jobs(records: list[JobRecord]) -> pd.DataFrame:
    """The finished source job of each finished transfer job (``load.source_records``), as rows of the jobs
    table labelled with the transfer's label."""
    transfers = {str(r.path): r for r in records if r.ok and r.source is not None}
    rows = [
        {**job_row(source), "method": transfers[path].label, VARIANT: transfers[path].variant}
        for path, source in source_records(records).items()
    ]
    sources = pd.DataFrame(rows, columns=[*JOB_COLUMNS, VARIANT])
    return sources.drop_duplicates(["method", "config_hash"]).reset_index(drop=True)


def verdict(row) -> str:
    if row.n_runs < stats.MIN_RUNS:
        return f"no verdict (fewer than {stats.MIN_RUNS} runs)"
    return "transfers" if row.ci_low > 0 else "does not transfer"


def versus_learning(row) -> str:
    if pd.isna(row.learning_iqm_normalized_score):
        return "source jobs not found"
    if min(row.n_runs, row.n_source_runs) < stats.MIN_INTERVAL_RUNS:
        return f"{stats.TOO_FEW_RUNS} (fewer than {stats.MIN_INTERVAL_RUNS} on a side)"
    side = stats.interval_side(row.ci_low, row.ci_high, row.learning_ci_low, row.learning_ci_high)
    return "like while learning (CIs overlap)" if side is None else f"{side} the score while learning"


def transfer_table(ok: pd.DataFrame, sources: pd.DataFrame, reps: int = stats.DRAWS) -> pd.DataFrame:
    """Per env (and ``all``) and transfer label: transfer IQM normalized score with its CI, the source
    jobs' IQM while learning with its CI (``sources``: from ``source_jobs``), the verdict and the comparison
    (module docstring)."""
    transfer = transfer_jobs(ok)
    if transfer.empty:
        return pd.DataFrame(columns=COLUMNS)
    table = stats.aggregate_iqm(transfer, reps).drop(columns="n_envs")
    learning = stats.aggregate_iqm(sources, reps).drop(columns="n_envs")
    learning.columns = ["env", "method", "n_source_runs", *(f"learning_{c}" for c in learning.columns[3:])]
    table = table.merge(learning, on=["env", "method"], how="left")
    # object dtype where no source job is in the input
    table["n_source_runs"] = pd.to_numeric(table["n_source_runs"]).fillna(0).astype(int)
    table["source"] = table["method"].map(dict(zip(transfer["method"], transfer["source"])))
    table["verdict"] = [verdict(r) for r in table.itertuples()]
    table["versus_learning"] = [versus_learning(r) for r in table.itertuples()]
    return table[COLUMNS]


def summary_lines(table: pd.DataFrame, variants: dict[str, Variant]) -> list[str]:
    """The transfer part of the generated summary, one bullet: which rewards transfer, which do not, which fall below
    their score while learning (the module's verdict rule); ``variants``: label -> Variant."""
    if table.empty:
        return ["No reward-transfer jobs (python -m irlbench.transfer <sweep>): no statement on reward transfer."]
    parts = []
    for env, rows in table.groupby("env", sort=True):
        kinds = [
            ("rewards that transfer", rows["verdict"] == "transfers"),
            ("do not transfer", rows["verdict"] == "does not transfer"),
            ("below the score while learning", rows["versus_learning"].str.startswith("below")),
            (f"no verdict (fewer than {stats.MIN_RUNS} runs)", rows["verdict"].str.startswith("no verdict")),
        ]
        said = [
            f"{name}: {', '.join(variants[label].named() for label in rows.loc[which, 'method'])}"
            for name, which in kinds
            if which.any()
        ]
        parts.append(f"{'over all envs' if env == stats.ALL_ENVS else f'on {env}'}: {'; '.join(said)}")
    return [f"Reward transfer (fresh agents on the frozen reward, section 6) {'; '.join(parts)}."]
