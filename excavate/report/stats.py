"""Small statistics for the report, each returning NaN and a note instead of failing.

* Mean and sample standard deviation (``ddof=1``, as the paper's "± std").
* A percentile-bootstrap confidence interval of the mean, seeded so that the same values always
  give the same interval (:data:`BOOTSTRAP_SEED`, :data:`BOOTSTRAP_RESAMPLES`).
* Two-sided Mann-Whitney U test of two volume samples and Fisher's exact test of two P-stop
  counts, as ``scipy.stats`` computes them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

BOOTSTRAP_SEED = 20240517
BOOTSTRAP_RESAMPLES = 10_000
CONFIDENCE = 0.95
NAN = float("nan")


@dataclass(frozen=True)
class Interval:
    """A confidence interval; NaN bounds and a note when it is undefined."""

    low: float
    high: float
    note: str | None = None


@dataclass(frozen=True)
class PValue:
    """A test's two-sided p-value; NaN and a note when the test is undefined."""

    p: float
    note: str | None = None


def mean_std(values: Sequence[float]) -> tuple[float, float]:
    """Mean and sample standard deviation.

    Args:
        values: the sample.

    Returns:
        (mean, std with ddof=1); the mean is NaN for no values, the std NaN for fewer than two.
    """
    x = np.asarray(values, dtype=float)
    mean = float(np.mean(x)) if x.size else NAN
    std = float(np.std(x, ddof=1)) if x.size > 1 else NAN
    return mean, std


def bootstrap_ci(
    values: Sequence[float],
    confidence: float = CONFIDENCE,
    n_resamples: int = BOOTSTRAP_RESAMPLES,
    seed: int = BOOTSTRAP_SEED,
) -> Interval:
    """Percentile-bootstrap confidence interval of the mean.

    The values are sorted first and the generator is seeded afresh for every call, so the interval
    depends on the multiset of values only (not on their order or on other cells).

    Args:
        values: the sample.
        confidence: the interval's level.
        n_resamples: bootstrap resamples.
        seed: seed of ``numpy.random.default_rng``.

    Returns:
        The interval, or NaN bounds with a note for fewer than two values or all values equal.
    """
    x = np.sort(np.asarray(values, dtype=float))
    if x.size < 2:
        return Interval(NAN, NAN, f"n={x.size}: no bootstrap interval")
    if np.all(x == x[0]):
        return Interval(NAN, NAN, "all values equal: bootstrap interval undefined")
    res = stats.bootstrap(
        (x,),
        np.mean,
        confidence_level=confidence,
        n_resamples=n_resamples,
        method="percentile",
        vectorized=True,
        rng=np.random.default_rng(seed),
    )
    return Interval(float(res.confidence_interval.low), float(res.confidence_interval.high))


def mann_whitney_p(x: Sequence[float], y: Sequence[float]) -> PValue:
    """Two-sided Mann-Whitney U test (``scipy.stats.mannwhitneyu`` with its default method).

    Args:
        x: one sample (the condition).
        y: the other (the baseline).

    Returns:
        The p-value; NaN with a note when a sample has fewer than two values or all values of both
        samples are equal.
    """
    a = np.asarray(x, dtype=float)
    b = np.asarray(y, dtype=float)
    if a.size < 2 or b.size < 2:
        return PValue(NAN, f"n={a.size} vs n={b.size}: too few volumes to test")
    if np.all(np.concatenate([a, b]) == a[0]):
        return PValue(NAN, "identical volumes in both samples: no test")
    return PValue(float(stats.mannwhitneyu(a, b, alternative="two-sided").pvalue))


def fisher_p(events_a: int, n_a: int, events_b: int, n_b: int) -> PValue:
    """Two-sided Fisher exact test of two event counts (P-stops out of scoops).

    Args:
        events_a: P-stops of the condition.
        n_a: its scoops.
        events_b: P-stops of the baseline.
        n_b: its scoops.

    Returns:
        The p-value on the table [[events_a, n_a - events_a], [events_b, n_b - events_b]]; NaN with
        a note when a group has fewer than two scoops.
    """
    if n_a < 2 or n_b < 2:
        return PValue(NAN, f"n={n_a} vs n={n_b}: too few scoops to test")
    table = [[events_a, n_a - events_a], [events_b, n_b - events_b]]
    return PValue(float(stats.fisher_exact(table, alternative="two-sided").pvalue))


def is_finite(x: float) -> bool:
    """True for a finite number (False for NaN and infinities)."""
    return isinstance(x, int | float) and math.isfinite(x)
