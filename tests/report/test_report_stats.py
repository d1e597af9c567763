"""The statistics agree with scipy on the same samples and degrade to NaN with a note."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from report_helpers import BASE, BEST
from scipy import stats

from excavate.report import assemble
from excavate.report.stats import (
    BOOTSTRAP_RESAMPLES,
    BOOTSTRAP_SEED,
    bootstrap_ci,
    fisher_p,
    mann_whitney_p,
    mean_std,
)

X = [12.0, 15.5, 9.0, 20.0, 14.0, 11.0]
Y = [30.0, 28.0, 35.5, 22.0, 40.0]


def test_mann_whitney_matches_scipy():
    want = stats.mannwhitneyu(X, Y, alternative="two-sided").pvalue
    assert mann_whitney_p(X, Y).p == want


def test_fisher_matches_scipy():
    want = stats.fisher_exact([[5, 7], [1, 11]], alternative="two-sided").pvalue
    assert fisher_p(5, 12, 1, 12).p == want


def test_bootstrap_is_deterministic_and_contains_the_mean():
    a, b = bootstrap_ci(X), bootstrap_ci(list(reversed(X)))
    assert (a.low, a.high) == (b.low, b.high)
    assert a.low < np.mean(X) < a.high and a.note is None
    res = stats.bootstrap(
        (np.sort(X),),
        np.mean,
        n_resamples=BOOTSTRAP_RESAMPLES,
        method="percentile",
        rng=np.random.default_rng(BOOTSTRAP_SEED),
    )
    assert math.isclose(a.low, res.confidence_interval.low)
    assert math.isclose(a.high, res.confidence_interval.high)


def test_degenerate_cases_give_nan_and_a_note():
    assert math.isnan(mean_std([])[0]) and math.isnan(mean_std([3.0])[1])
    for ci in (bootstrap_ci([]), bootstrap_ci([4.0]), bootstrap_ci([4.0, 4.0, 4.0])):
        assert math.isnan(ci.low) and math.isnan(ci.high) and ci.note
    for p in (mann_whitney_p([1.0], Y), mann_whitney_p([2.0, 2.0], [2.0, 2.0, 2.0])):
        assert math.isnan(p.p) and p.note
    p = fisher_p(1, 1, 0, 5)
    assert math.isnan(p.p) and p.note


def test_table_p_values_match_scipy(ablation_run: Path):
    cell = next(c for c in assemble([ablation_run]).ablation.cells if c.method == BEST.name)
    best_vols = [v for i, v in enumerate(BEST.volumes) if i not in BEST.failed]
    assert cell.p_volume.p == stats.mannwhitneyu(best_vols, BASE.volumes).pvalue
    table = [[0, 4], [sum(BASE.pstops), len(BASE.pstops) - sum(BASE.pstops)]]
    assert cell.p_pstop.p == stats.fisher_exact(table).pvalue
    want = bootstrap_ci(best_vols)
    assert (cell.volume_ci.low, cell.volume_ci.high) == (want.low, want.high)
    assert cell.volume_ci.low <= cell.volume_mean_cm3 <= cell.volume_ci.high
