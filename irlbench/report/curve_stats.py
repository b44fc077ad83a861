"""Learning-curve statistics: what the paper's curve statements (fastest, dips early, oscillates, low
variance) can be checked against. Per job, the curve is its normalized score at each evaluation,
(return - random) / (expert - random) with the job's own reference levels; then mean and std over seeds.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from irlbench.report.stats import normalized_score, sample_std

THRESHOLD = 0.8  # "has learned": the normalized score a curve must reach
EARLY_FRACTION = 0.25  # "early": the evaluation nearest to this fraction of the budget
CURVE_COLUMNS = [
    "env",
    "method",
    "n",
    "steps_to_threshold_median",
    "n_reached",
    "early_score_mean",
    "early_score_std",
    "early_dip_mean",
    "late_drops_mean",
    "largest_fall_mean",
    "final_below_peak_mean",
    "initial_score_mean",
    "initial_score_min",
    "initial_score_max",
    "initial_reward_per_step_mean",
    "final_reward_per_step_mean",
    "final_score_std",
]


def job_curve_stats(curve: pd.DataFrame, random_level: float, expert_level: float) -> dict:
    """One job's curve (its metrics.csv rows, sorted by timesteps):

    - ``steps_to_threshold``: first evaluation step with normalized score >= THRESHOLD (inf: never);
    - ``early_score``: the score at the evaluation nearest to EARLY_FRACTION of the last step;
    - ``early_dip``: how far the score falls below its start in the first half, max(0, s_0 - min s_t);
    - ``late_drops``: the sum of the score's decreases between consecutive evaluations in the second
      half (0 for a curve that only rises: a measure of oscillation);
    - ``largest_fall``: the largest fall from an earlier peak, max_t (max_{u<=t} s_u - s_t) ("degrades");
    - ``final_below_peak``: max_t s_t - s_last; below ``largest_fall`` means the curve partly recovered;
    - ``initial_score``: the untrained policy's score, the evaluation at step 0 (NaN for a curve without one);
    - the first and last evaluation's mean true reward per step, and the last score.
    """
    curve = curve.sort_values("timesteps")
    steps = curve["timesteps"].to_numpy(np.float64)
    score = normalized_score(curve["eval_return_mean"].to_numpy(np.float64), random_level, expert_level)
    reached = np.flatnonzero(score >= THRESHOLD)
    first_half, second_half = steps <= steps[-1] / 2, steps >= steps[-1] / 2
    late = score[second_half]
    per_step = curve["eval_reward_per_step"].to_numpy(np.float64) if "eval_reward_per_step" in curve else None
    return {
        "steps_to_threshold": steps[reached[0]] if len(reached) else np.inf,
        "early_score": score[np.argmin(np.abs(steps - EARLY_FRACTION * steps[-1]))],
        "early_dip": max(0.0, score[0] - score[first_half].min()),
        "late_drops": float(np.clip(late[:-1] - late[1:], 0.0, None).sum()),
        "largest_fall": float((np.maximum.accumulate(score) - score).max()),
        "final_below_peak": float(score.max() - score[-1]),
        "initial_score": score[0] if steps[0] == 0 else np.nan,
        "initial_reward_per_step": per_step[0] if per_step is not None else np.nan,
        "final_reward_per_step": per_step[-1] if per_step is not None else np.nan,
        "final_score": score[-1],
    }


def steps_text(median: float, n_reached: int, n: int) -> str:
    """A median of steps to THRESHOLD as printed, with how many runs got there: "53,248 (9/10)",
    "never (4/10)" where the median is infinite."""
    return f"{'never' if math.isinf(median) else f'{median:,.0f}'} ({n_reached}/{n})"


def per_job_curve_stats(curves: pd.DataFrame, ok: pd.DataFrame) -> pd.DataFrame:
    """One row per job of ``ok`` with a curve: env, method, path and its ``job_curve_stats``."""
    rows = []
    for job in ok.itertuples():
        curve = curves[curves["path"] == job.path]
        if len(curve):
            stats = job_curve_stats(curve, job.random_return_mean, job.expert_return_mean)
            rows.append({"env": job.env, "method": job.method, "path": job.path, **stats})
    return pd.DataFrame(rows)


def curve_statistics(per_job: pd.DataFrame) -> pd.DataFrame:
    """Per env and method (columns ``CURVE_COLUMNS``) of ``per_job`` (``per_job_curve_stats``): n jobs with a
    curve; ``steps_to_threshold_median``, the median steps to THRESHOLD over every job, a job that never
    reached it counted as infinite (so the column holds inf, written "inf" in the CSV, where at least half
    never did), and ``n_reached``, how many did; the early score (mean, std), the mean early dip, late drops,
    largest fall and final distance below the peak, the mean initial score and its range over jobs, the mean
    initial and final reward per step, and the std of the final score over seeds."""
    if per_job.empty:
        return pd.DataFrame(columns=CURVE_COLUMNS)
    table = per_job.groupby(["env", "method"], sort=True).agg(
        n=("early_score", "size"),
        steps_to_threshold_median=("steps_to_threshold", lambda steps: float(np.median(steps))),
        n_reached=("steps_to_threshold", lambda steps: int(np.isfinite(steps).sum())),
        early_score_mean=("early_score", "mean"),
        early_score_std=("early_score", sample_std),
        early_dip_mean=("early_dip", "mean"),
        late_drops_mean=("late_drops", "mean"),
        largest_fall_mean=("largest_fall", "mean"),
        final_below_peak_mean=("final_below_peak", "mean"),
        initial_score_mean=("initial_score", "mean"),
        initial_score_min=("initial_score", "min"),
        initial_score_max=("initial_score", "max"),
        initial_reward_per_step_mean=("initial_reward_per_step", "mean"),
        final_reward_per_step_mean=("final_reward_per_step", "mean"),
        final_score_std=("final_score", sample_std),
    )
    return table.reset_index()[CURVE_COLUMNS]
