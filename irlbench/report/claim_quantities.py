"""The quantities a claim is checked on: one value per label, from the per-job curve statistics, the aggregate
table (``final_iqm``), the per-job reward-recovery table (``reward_recovery_epic``, on the env's coverage states;
an env without them gives no value) or the jobs table (``final_return``)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy import stats as scipy_stats

from irlbench.report.curve_stats import EARLY_FRACTION, THRESHOLD, steps_text
from irlbench.report.recovery import STATE_SETS
from irlbench.report.stats import sample_std

COVERAGE = STATE_SETS[0]  # the env's uniform coverage states (recovery.py): the state space a landscape spans


@dataclass(frozen=True)
class Quantity:
    """A number per method computed from its jobs' curves (``curve_stats.per_job_curve_stats``)."""

    description: str
    column: str  # of the per-job curve statistics, or (by summary) of the aggregate, recovery or jobs table
    summary: str  # "mean" (std over seeds as spread), "median_reached", "std", "iqm", "recovery", "return"


QUANTITIES = {
    "early_score": Quantity(f"mean normalized score at {EARLY_FRACTION:.0%} of the budget", "early_score", "mean"),
    "early_dip": Quantity("mean early dip", "early_dip", "mean"),
    "late_drops": Quantity("mean late drops", "late_drops", "mean"),
    "largest_fall": Quantity("mean largest fall below an earlier peak", "largest_fall", "mean"),
    "final_below_peak": Quantity("mean final distance below the peak", "final_below_peak", "mean"),
    "initial_reward_per_step": Quantity(
        "mean true reward per step, first evaluation", "initial_reward_per_step", "mean"
    ),
    "final_reward_per_step": Quantity("mean true reward per step, last evaluation", "final_reward_per_step", "mean"),
    "steps_to_threshold": Quantity(
        f"median env steps to a score of {THRESHOLD:g} (never: infinite)", "steps_to_threshold", "median_reached"
    ),
    "final_score_std": Quantity("std of the final normalized score over seeds", "final_score", "std"),
    "final_iqm": Quantity("IQM final normalized score, 95% CI", "iqm_normalized_score", "iqm"),
    "reward_recovery_epic": Quantity(
        "mean EPIC distance of the learned reward to the true one on the coverage states", "epic", "recovery"
    ),
    "final_return": Quantity("mean final true return over seeds, 95% t-interval", "final_return", "return"),
}
SPREAD_SUMMARIES = ("mean", "recovery")  # quantities with a std over seeds: the ones ``exceeds`` compares
OTHER_TABLES = ("recovery", "return")  # quantities from tables ``method_values`` does not read (``quantity_values``)


@dataclass(frozen=True)
class Value:
    value: float
    spread: float = math.nan  # std over seeds of the per-job values (``mean`` quantities)
    ci_low: float = math.nan
    ci_high: float = math.nan
    reached: tuple[int, int] | None = None  # (jobs that reached the threshold, jobs): ``median_reached``


def method_values(quantity: str, per_job: pd.DataFrame, aggregate: pd.DataFrame) -> dict[str, Value]:
    """label -> its value of ``quantity`` (``per_job``: one env's per-job curve statistics; ``aggregate``:
    that env's rows of the aggregate table)."""
    spec = QUANTITIES[quantity]
    if spec.summary == "iqm":
        return {
            r.method: Value(r.iqm_normalized_score, ci_low=r.ci_low, ci_high=r.ci_high) for r in aggregate.itertuples()
        }
    values = {}
    for label, rows in per_job.groupby("method", sort=True):
        column = rows[spec.column].to_numpy(np.float64)
        if spec.summary == "mean":
            values[label] = Value(float(np.mean(column)), spread=sample_std(column))
        elif spec.summary == "std":
            values[label] = Value(sample_std(column))
        else:  # median over every job, one that never reached it infinite (as curve_stats.curve_statistics)
            values[label] = Value(float(np.median(column)), reached=(int(np.isfinite(column).sum()), len(column)))
    return values


def quantity_values(
    quantity: str,
    per_job: pd.DataFrame,
    aggregate: pd.DataFrame,
    recovery: pd.DataFrame | None = None,
    jobs: pd.DataFrame | None = None,
) -> dict[str, Value]:
    """label -> its value of ``quantity``, from the table the quantity comes from: ``method_values``' two, or
    ``recovery`` (per-job reward-recovery rows, ``recovery.recovery_table``) or ``jobs`` (ok rows of the jobs
    table); each one env's rows of the compared labels. A missing table gives no values."""
    summary = QUANTITIES[quantity].summary
    if summary == "recovery":
        return {} if recovery is None else recovery_values(recovery, QUANTITIES[quantity].column)
    if summary == "return":
        return {} if jobs is None else return_values(jobs)
    return method_values(quantity, per_job, aggregate)


def recovery_values(recovery: pd.DataFrame, metric: str) -> dict[str, Value]:
    """label -> mean and std over seeds of ``metric`` on the coverage states, over the jobs where it is defined
    (a constant reward has none); an env without coverage states has no such rows."""
    rows = recovery[recovery["state_set"] == COVERAGE].dropna(subset=[metric])
    return {
        label: Value(float(np.mean(group[metric])), spread=sample_std(group[metric]))
        for label, group in rows.groupby("method", sort=True)
    }


def mean_interval(values: np.ndarray, level: float = 0.95) -> tuple[float, float]:
    """Student-t interval of the mean of ``values`` (NaN under two values): valid at a handful of seeds where a
    bootstrap's percentiles are too narrow."""
    n = len(values)
    if n < 2:
        return math.nan, math.nan
    half = scipy_stats.t.ppf(0.5 + level / 2, n - 1) * sample_std(values) / math.sqrt(n)
    mean = float(np.mean(values))
    return mean - half, mean + half


def return_values(jobs: pd.DataFrame) -> dict[str, Value]:
    """label -> mean final true return over its jobs, std over seeds as spread, 95% t-interval of the mean."""
    values = {}
    for label, rows in jobs.dropna(subset=["final_return"]).groupby("method", sort=True):
        returns = rows["final_return"].to_numpy(np.float64)
        low, high = mean_interval(returns)
        values[label] = Value(float(np.mean(returns)), spread=sample_std(returns), ci_low=low, ci_high=high)
    return values


def value_text(value: Value) -> str:
    if value.reached is not None:
        return steps_text(value.value, *value.reached)
    if not math.isnan(value.ci_low):
        return f"{value.value:.2f} [{value.ci_low:.2f}, {value.ci_high:.2f}]"
    return f"{value.value:,.0f}" if abs(value.value) >= 1000 else f"{value.value:.3g}"
