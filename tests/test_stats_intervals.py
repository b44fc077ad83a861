"""Bootstrap intervals that depend on the data alone: exact where the resamples are few, seeded by the
scores otherwise; hand values."""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd
import pytest

from irlbench.report import intervals
from irlbench.report.intervals import bootstrap_interval, multisets, outer_percentiles, weighted_percentile
from irlbench.report.stats import aggregate_iqm, improvement_of_resamples, iqm_of_resamples


def mean_of_resamples(strata):
    return np.concatenate(strata, axis=1).mean(axis=1)


def test_exact_bootstrap_of_two_runs_by_hand():
    # resamples of (1, 4): (1,1) (1,4) (4,1) (4,4), means 1, 2.5, 2.5, 4, N = 4 equally likely; 1 and 4 carry
    # 25 % each, more than the 2.5 % tail, so no end moves inside them (interpolated: 1.1125 and 3.8875)
    interval = bootstrap_interval([np.array([4.0, 1.0])], mean_of_resamples)
    assert interval.exact and interval.point == pytest.approx(2.5)
    assert (interval.low, interval.high) == (1.0, 4.0)


def test_outer_percentiles_stop_at_attainable_values_with_at_most_the_tail_beyond():
    # sorted: -1 (count 5), 2 (1), 3 (2), 7 (3), 11 in all: 5 lie below 2 and 6 below 3; 3 lie above 3, 5 above 2
    values, counts = np.array([3.0, -1.0, 2.0, 7.0]), np.array([2, 5, 1, 3])
    assert outer_percentiles(values, counts, 2.5) == (-1.0, 7.0)
    assert outer_percentiles(values, counts, 40.0) == (-1.0, 3.0)  # 4.4 allowed beyond each end
    assert outer_percentiles(values, counts, 100 * 5 / 11) == (2.0, 2.0)  # exactly the tail beyond: allowed


def test_an_interval_of_three_runs_is_at_least_as_wide_as_a_drawn_bootstrap():
    scores = np.array([0.42, 0.61, 0.55])
    rng = np.random.default_rng(0)
    drawn = scores[rng.integers(0, 3, (200_000, 3))].mean(axis=1)
    drawn_low, drawn_high = np.percentile(drawn, [2.5, 97.5])
    every = np.array([scores[list(idx)] for idx in itertools.product(range(3), repeat=3)]).mean(axis=1)
    interpolated_low, interpolated_high = np.percentile(every, [2.5, 97.5])  # the former exact interval
    interval = bootstrap_interval([scores], mean_of_resamples)
    tolerance = 1e-3  # the drawn ends' own noise is far smaller: min and max carry 1/27 each, beyond 2.5 %
    assert interval.exact and interval.low <= drawn_low + tolerance and interval.high >= drawn_high - tolerance
    assert interpolated_low > drawn_low + 0.01 and interpolated_high < drawn_high - 0.01
    assert (interval.low, interval.high) == pytest.approx((0.42, 0.61))  # the range of the resample means


def test_multisets_weigh_the_ordered_resamples_they_stand_for():
    rows, weights = multisets(3)
    assert len(rows) == 10 and weights.sum() == 27  # C(5, 3) multisets of the 3^3 ordered resamples
    assert dict(zip(map(tuple, rows), weights))[(0, 1, 2)] == 6 and dict(zip(map(tuple, rows), weights))[(1, 1, 1)] == 1


def test_exact_interval_equals_the_brute_force_over_every_ordered_resample():
    scores = np.array([0.1, 0.9, 0.35, -0.2, 0.6])
    every = np.array([scores[list(idx)] for idx in itertools.product(range(5), repeat=5)])  # 3,125 resamples
    brute = iqm_of_resamples([every])
    interval = bootstrap_interval([scores], iqm_of_resamples)
    assert interval.exact
    assert interval.low == pytest.approx(np.percentile(brute, 2.5), abs=1e-12)
    assert interval.high == pytest.approx(np.percentile(brute, 97.5), abs=1e-12)


def test_weighted_percentile_is_the_percentile_of_the_repeated_values():
    values, counts = np.array([3.0, -1.0, 2.0, 7.0]), np.array([2, 5, 1, 3])
    for q in (0.0, 2.5, 40.0, 97.5, 100.0):
        assert weighted_percentile(values, counts, q) == pytest.approx(np.percentile(np.repeat(values, counts), q))


def test_drawn_intervals_are_seeded_by_the_scores_alone(monkeypatch):
    monkeypatch.setattr(intervals, "EXACT_LIMIT", 1)  # force the drawn path on small data
    scores = np.array([0.3, 0.8, 0.1, 0.55, 0.9, -0.2, 0.45, 0.6])
    first = bootstrap_interval([scores], iqm_of_resamples, draws=500)
    shuffled = bootstrap_interval([scores[[3, 7, 0, 5, 1, 6, 2, 4]]], iqm_of_resamples, draws=500)
    assert not first.exact and (first.low, first.high) == (shuffled.low, shuffled.high)
    np.random.seed(123)  # numpy's global generator plays no part
    assert bootstrap_interval([scores], iqm_of_resamples, draws=500) == first


def test_probability_of_improvement_by_hand():
    # x = (1, 0.8, 0), y = (0.5): point 2/3. Over the 27 resamples of x, P = (picks from {1, 0.8}) / 3:
    # 0 once (3.7 % of them, more than the 2.5 % tail), ..., 1 eight times: the interval [0, 1]
    interval = bootstrap_interval([np.array([1.0, 0.8, 0.0]), np.array([0.5])], improvement_of_resamples)
    assert interval.point == pytest.approx(2 / 3)
    assert (interval.low, interval.high) == (0.0, 1.0)
    ties = bootstrap_interval([np.array([0.5, 0.5])], lambda strata: improvement_of_resamples([strata[0], strata[0]]))
    assert ties.point == pytest.approx(0.5)  # a tie counts one half


def test_aggregate_rows_do_not_depend_on_the_other_methods_or_the_row_order(monkeypatch):
    monkeypatch.setattr(intervals, "EXACT_LIMIT", 1)  # the drawn path: the exact one cannot depend on them
    rows = [
        {"env": "e", "method": m, "seed": s, "final_return": r}
        for m, returns in (("a", [1.0, 7.0, 3.0, 9.0, 4.0]), ("b", [2.0, 8.0, 6.0]))
        for s, r in enumerate(returns)
    ]
    ok = pd.DataFrame(rows).assign(random_return_mean=0.0, expert_return_mean=10.0)
    alone = aggregate_iqm(ok[ok["method"] == "a"], reps=20).set_index("method")
    together = aggregate_iqm(ok.iloc[::-1], reps=20).set_index("method")
    assert alone.loc["a"].equals(together.loc["a"])
