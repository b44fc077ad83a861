"""Final-performance statistics: normalized scores, IQM, probability of improvement, with stratified
bootstrap CIs that depend on the data alone (``intervals``). Only jobs with status ok come in (see
``collect.ok_jobs``)."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from rliable import metrics
from scipy import stats as scipy_stats

from irlbench.report.collect import variants_of
from irlbench.report.intervals import DRAWS, bootstrap_interval

TARGET_METHOD = "texb"
MIN_RUNS = 3  # below this many runs of a method, no verdict is stated (claims, summary): docs/protocol.md
# below this many runs on either side, no verdict compares two intervals: with fewer the bootstrap interval
# understates the uncertainty (at n = 3 it is the range of the statistic over the resamples)
MIN_INTERVAL_RUNS = 5
TOO_FEW_RUNS = "too few runs"
ALL_ENVS = "all"
STD_DDOF = 1  # every std over seeds in tables and figures is the sample standard deviation
STD_NOTE = f"std: sample standard deviation over seeds, ddof = {STD_DDOF}"


def sample_std(values, axis=None):
    """Standard deviation with ddof = STD_DDOF, NaN values ignored; NaN where fewer than 2 values remain."""
    values = np.asarray(values, np.float64)
    count = np.sum(~np.isnan(values), axis=axis, keepdims=True)
    mean = np.nansum(values, axis=axis, keepdims=True) / np.maximum(count, 1)
    squares = np.nansum((values - mean) ** 2, axis=axis, keepdims=True)
    std = np.where(count > STD_DDOF, np.sqrt(squares / np.maximum(count - STD_DDOF, 1)), np.nan)
    return float(std.item()) if axis is None else np.squeeze(std, axis=axis)


def interval_side(low: float, high: float, other_low: float, other_high: float) -> str | None:
    """Where the interval [low, high] lies against [other_low, other_high]: "below" or "above" where the two do
    not overlap, None where they do (touching ends overlap). A verdict drawn from it needs
    ``MIN_INTERVAL_RUNS`` runs behind each interval."""
    if high < other_low:
        return "below"
    if low > other_high:
        return "above"
    return None


def iqm(scores) -> float:
    """Interquartile mean (25% trimmed mean), rliable's definition."""
    scores = np.asarray(scores, np.float64)
    return float(metrics.aggregate_iqm(scores)) if scores.size else math.nan


def normalized_score(ret, random, expert):
    """(return - random) / (expert - random): 0 at the random policy, 1 at the expert."""
    ret, random, expert = (np.asarray(x, np.float64) for x in (ret, random, expert))
    gap = expert - random
    return np.where(gap != 0, (ret - random) / np.where(gap != 0, gap, 1.0), np.nan)


def with_normalized_scores(ok: pd.DataFrame) -> pd.DataFrame:
    return ok.assign(
        normalized_score=normalized_score(ok["final_return"], ok["random_return_mean"], ok["expert_return_mean"])
    )


def final_performance(ok: pd.DataFrame) -> pd.DataFrame:
    """Per env and method: n, final true return (mean, std, IQM over seeds), normalized score
    (mean, IQM), success rate (NaN where the env has none), wall time. std: see ``sample_std``."""
    scored = with_normalized_scores(ok)
    grouped = scored.groupby(["env", "method"], sort=True)
    table = grouped.agg(
        n=("seed", "size"),
        return_mean=("final_return", "mean"),
        return_std=("final_return", sample_std),
        return_iqm=("final_return", iqm),
        normalized_score_mean=("normalized_score", "mean"),
        normalized_score_iqm=("normalized_score", lambda s: iqm(s.dropna())),
        success_rate_mean=("final_success_rate", "mean"),
        expert_return_mean=("expert_return_mean", "mean"),
        random_return_mean=("random_return_mean", "mean"),
        wall_time_s_mean=("wall_time_s", "mean"),
    )
    return table.reset_index()


def iqm_of_resamples(strata: list[np.ndarray]) -> np.ndarray:
    """IQM over the runs of every env together, per resample: strata [B, n] -> [B]."""
    return scipy_stats.trim_mean(np.concatenate(strata, axis=1), 0.25, axis=1)


def improvement_of_resamples(strata: list[np.ndarray]) -> np.ndarray:
    """P(X > Y) per resample, averaged over envs: strata are X's envs, then Y's, each [B, n]."""
    half = len(strata) // 2
    per_env = [
        np.mean((x[:, :, None] > y[:, None, :]) + 0.5 * (x[:, :, None] == y[:, None, :]), axis=(1, 2))
        for x, y in zip(strata[:half], strata[half:])
    ]
    return np.mean(per_env, axis=0)


def score_matrices(ok: pd.DataFrame, envs: list[str]) -> dict[str, np.ndarray]:
    """method -> normalized scores [n_runs, n_envs], for methods with runs on every env; runs are
    cut to the method's smallest per-env count (lowest seeds first) so the matrix is rectangular."""
    scored = with_normalized_scores(ok).dropna(subset=["normalized_score"]).sort_values("seed")
    matrices = {}
    for method, rows in scored.groupby("method", sort=True):
        columns = [rows.loc[rows["env"] == env, "normalized_score"].to_numpy() for env in envs]
        n = min(len(c) for c in columns)
        if n:
            matrices[method] = np.stack([c[:n] for c in columns], axis=1)
    return matrices


def _scopes(ok: pd.DataFrame) -> list[tuple[str, list[str]]]:
    envs = sorted(ok["env"].unique())
    return [(env, [env]) for env in envs] + ([(ALL_ENVS, envs)] if len(envs) > 1 else [])


def aggregate_iqm(ok: pd.DataFrame, reps: int = DRAWS) -> pd.DataFrame:
    """IQM of normalized score with 95% stratified-bootstrap CIs (``intervals``; ``reps``: resamples drawn where
    they are too many to enumerate), per env and over all envs."""
    rows = []
    for scope, envs in _scopes(ok):
        for method, matrix in score_matrices(ok, envs).items():
            interval = bootstrap_interval(list(matrix.T), iqm_of_resamples, reps)
            rows.append(
                {
                    "env": scope,
                    "method": method,
                    "n_runs": matrix.shape[0],
                    "n_envs": len(envs),
                    "iqm_normalized_score": interval.point,
                    "ci_low": interval.low,
                    "ci_high": interval.high,
                }
            )
    return pd.DataFrame(
        rows, columns=["env", "method", "n_runs", "n_envs", "iqm_normalized_score", "ci_low", "ci_high"]
    )


def probability_of_improvement(ok: pd.DataFrame, target: str = TARGET_METHOD, reps: int = DRAWS) -> pd.DataFrame:
    """P(target > other) on normalized scores (Mann-Whitney, averaged over envs) with 95% CIs (``intervals``),
    for every other method (the references included, marked as such)."""
    rows, variants = [], variants_of(ok)
    for scope, envs in _scopes(ok):
        matrices = score_matrices(ok, envs)
        if target not in matrices:
            continue
        for other, matrix in matrices.items():
            if other == target:
                continue
            interval = bootstrap_interval([*matrices[target].T, *matrix.T], improvement_of_resamples, reps)
            rows.append(
                {
                    "env": scope,
                    "method": target,
                    "over": other,
                    "over_is_reference": variants[other].is_reference,
                    "n_runs": matrices[target].shape[0],
                    "n_runs_over": matrix.shape[0],
                    "probability_of_improvement": interval.point,
                    "ci_low": interval.low,
                    "ci_high": interval.high,
                }
            )
    return pd.DataFrame(
        rows,
        columns=[
            "env",
            "method",
            "over",
            "over_is_reference",
            "n_runs",
            "n_runs_over",
            "probability_of_improvement",
            "ci_low",
            "ci_high",
        ],
    )


def pair_improvement(x: np.ndarray, y: np.ndarray, reps: int = DRAWS):
    """P(x > y) with its interval (``intervals.Interval``): ``x``, ``y`` from ``score_matrices``, [n_runs, n_envs]."""
    return bootstrap_interval([*x.T, *y.T], improvement_of_resamples, reps)


MATRIX_COLUMNS = ["env", "method", "over", "n_runs", "n_runs_over", "probability_of_improvement", "ci_low", "ci_high"]


def probability_of_improvement_matrix(
    ok: pd.DataFrame, labels: dict[str, list[str]], reps: int = DRAWS
) -> pd.DataFrame:
    """P(row > column) for every ordered pair of ``labels[env]`` present in ``ok`` (the diagonal included: 0.5),
    per env, on normalized scores, with the bootstrap of ``probability_of_improvement`` (the same pair gives
    the same numbers in both tables). Rows in the order of ``labels[env]``, then of ``over``."""
    rows = []
    for env in sorted(labels):
        matrices = score_matrices(ok[ok["env"] == env], [env])
        present = [label for label in labels[env] if label in matrices]
        for method in present:
            for over in present:
                x, y = matrices[method], matrices[over]
                interval = pair_improvement(x, y, reps)
                rows.append(
                    {
                        "env": env,
                        "method": method,
                        "over": over,
                        "n_runs": x.shape[0],
                        "n_runs_over": y.shape[0],
                        "probability_of_improvement": interval.point,
                        "ci_low": interval.low,
                        "ci_high": interval.high,
                    }
                )
    return pd.DataFrame(rows, columns=MATRIX_COLUMNS)
