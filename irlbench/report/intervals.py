"""Stratified percentile-bootstrap intervals that depend on the data alone.

Each stratum (one method's runs on one env) is resampled with replacement, independently of the
others, as in rliable's stratified bootstrap. Where the resamples are few enough (``EXACT_LIMIT``
distinct multisets over all strata), all of them are enumerated, each weighted by how many of the
n^n ordered resamples it stands for: the interval is the exact bootstrap interval, the same on every
run. Otherwise ``draws`` resamples are drawn from a generator seeded by the scores themselves (never
by the report, its other methods or the order of its inputs), so the same data give the same interval
in every table and every report.

The interval: the 2.5th and 97.5th percentiles of the statistic over the (enumerated or drawn)
resamples, each ordered resample equally likely.

- Every stratum with at least ``SMALL_N + 1`` runs: numpy's default linear interpolation between order
  statistics.
- A stratum of at most ``SMALL_N`` runs: no interpolation (the inverted CDF, ``outer_percentiles``). The
  low end is the largest attainable resample value with at most 2.5 % of the resamples below it, the high
  end the smallest with at most 2.5 % above it, so at least 95 % of the resamples lie inside. With so few
  runs the statistic takes few values, each with a large share of the resamples (at n = 3 the extremes
  carry 1/27 each): interpolating between them puts both ends at values no resample attains, inside
  [min, max] and narrower than a drawn bootstrap gives. At n = 3 the interval is the range of the
  statistic over the resamples. No interval is also an option there; this one is kept because it is
  conservative, and every verdict that compares two intervals needs ``stats.MIN_INTERVAL_RUNS`` runs anyway.
"""

from __future__ import annotations

import hashlib
import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache

import numpy as np

EXACT_LIMIT = 100_000  # distinct resamples (multisets over all strata) enumerated exactly; beyond, seeded draws
DRAWS = 50_000  # resamples drawn beyond EXACT_LIMIT: enough that the reported two decimals do not move
CONFIDENCE = 0.95
SMALL_N = 4  # strata of at most this many runs: percentiles without interpolation (module docstring)


def method_note(draws: int = DRAWS) -> str:
    """The interval method in words, as a report names it."""
    return (
        f"stratified percentile bootstrap, exact (every resample of each method's runs per env enumerated) "
        f"where at most {EXACT_LIMIT:,} distinct resamples exist, else {draws:,} resamples drawn with a seed "
        f"computed from the scores compared; 2.5th and 97.5th percentiles interpolated linearly, except where a "
        f"method has at most {SMALL_N} runs on an env: there without interpolation (inverted CDF: each end is a "
        "value some resample attains, with at most 2.5% of the resamples beyond it)"
    )


# statistic(resampled strata) -> one value per resample; stratum s arrives as [B, n_s]
Statistic = Callable[[list[np.ndarray]], np.ndarray]


@dataclass(frozen=True)
class Interval:
    point: float  # the statistic on the data
    low: float
    high: float
    exact: bool  # every resample enumerated (else seeded draws)


@cache
def multisets(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Every multiset of ``n`` indices out of ``range(n)`` as sorted rows [M, n], and how many of the n^n
    ordered resamples each stands for (n! / prod of the multiplicities' factorials) [M]."""
    rows = np.array(list(itertools.combinations_with_replacement(range(n), n)), dtype=np.int64).reshape(-1, n)
    counts = [np.bincount(row, minlength=n) for row in rows]
    weights = np.array([math.factorial(n) // math.prod(math.factorial(int(c)) for c in row) for row in counts])
    return rows, weights.astype(np.int64)


def n_multisets(n: int) -> int:
    return math.comb(2 * n - 1, n)


def _seed(strata: list[np.ndarray]) -> int:
    """A generator seed from the strata's (sorted) values: what is compared, and nothing else."""
    digest = hashlib.sha256()
    for stratum in strata:
        digest.update(stratum.tobytes())
        digest.update(b"|")
    return int.from_bytes(digest.digest()[:8], "little")


def weighted_percentile(values: np.ndarray, counts: np.ndarray, q: float) -> float:
    """``np.percentile(np.repeat(values, counts), q)`` (linear interpolation) without the repeat."""
    order = np.argsort(values, kind="stable")
    values, cumulative = values[order], np.cumsum(counts[order])
    position = q / 100.0 * (cumulative[-1] - 1)
    below = math.floor(position)

    def at(index: int) -> float:
        return float(values[np.searchsorted(cumulative, index, side="right")])

    low = at(below)
    return low + (position - below) * (at(min(below + 1, int(cumulative[-1]) - 1)) - low)


def outer_percentiles(values: np.ndarray, counts: np.ndarray, tail: float) -> tuple[float, float]:
    """The percentiles ``tail`` and ``100 - tail`` of ``np.repeat(values, counts)`` without interpolation:
    the largest value with at most ``tail`` % of the counts below it, and the smallest with at most
    ``tail`` % above it (both values of ``values``)."""
    order = np.argsort(values, kind="stable")
    values, counts = values[order], counts[order]
    allowed = tail / 100.0 * counts.sum() * (1 + 1e-12)  # a share of exactly ``tail`` % is allowed
    below = np.cumsum(counts) - counts  # counts strictly below each value (ties: at the first of them)
    above = counts.sum() - np.cumsum(counts)  # counts strictly above (ties: at the last of them)
    return float(values[below <= allowed].max()), float(values[above <= allowed].min())


def _exact_resamples(strata: list[np.ndarray]) -> tuple[list[np.ndarray], np.ndarray]:
    tables = [multisets(len(s)) for s in strata]
    grid = np.indices([len(rows) for rows, _ in tables]).reshape(len(strata), -1)
    resampled = [s[rows[grid[i]]] for i, (s, (rows, _)) in enumerate(zip(strata, tables))]
    counts = np.prod([weights[grid[i]] for i, (_, weights) in enumerate(tables)], axis=0)
    return resampled, counts


def _drawn_resamples(strata: list[np.ndarray], draws: int) -> tuple[list[np.ndarray], np.ndarray]:
    rng = np.random.default_rng(_seed(strata))
    resampled = [s[rng.integers(0, len(s), (draws, len(s)))] for s in strata]
    return resampled, np.ones(draws, dtype=np.int64)


def bootstrap_interval(strata: list[np.ndarray], statistic: Statistic, draws: int = DRAWS) -> Interval:
    """The statistic on ``strata`` (each a 1-D array of scores, at least one) and its interval (module
    docstring). ``statistic`` takes the strata as [B, n_s] arrays and returns [B]."""
    strata = [np.sort(np.asarray(s, np.float64)) for s in strata]  # runs of a stratum are exchangeable
    point = float(statistic([s[None, :] for s in strata])[0])
    exact = math.prod(n_multisets(len(s)) for s in strata) <= EXACT_LIMIT
    resampled, counts = _exact_resamples(strata) if exact else _drawn_resamples(strata, draws)
    values = statistic(resampled)
    tail = (1.0 - CONFIDENCE) / 2 * 100
    if min(len(s) for s in strata) <= SMALL_N:
        low, high = outer_percentiles(values, counts, tail)
    else:
        low, high = weighted_percentile(values, counts, tail), weighted_percentile(values, counts, 100 - tail)
    return Interval(point, low, high, exact)
