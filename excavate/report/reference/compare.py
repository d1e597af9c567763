"""The report's cells beside a reference table: normalised volume, spread, Spearman's ρ."""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field

from scipy import stats

from excavate.report.ablation import AblationTable, Cell
from excavate.report.formatting import mean_pm_std, num
from excavate.report.reference.bar import Check, Values, evaluate_bar
from excavate.report.reference.table import ReferenceSource, ReferenceTable
from excavate.report.stats import NAN, is_finite

#: Two-sided 95 % normal quantile of the Wilson interval.
Z_95 = 1.959963984540054

SPREAD_RULE = (
    "Beyond the paper's spread: volume mean differs by more than the paper's std for that cell; "
    "P-stop rate outside the 95% Wilson interval of the paper's rate at the paper's scoop count"
)
NORM_RULE = (
    "Normalised volume: mean over the best mean on the same material among the cells both have, "
    "in the simulation and in the paper separately"
)


@dataclass
class Row:
    """A cell side by side; ``sim`` or ``paper`` is None when only one side has it.

    Attributes:
        volume_norm_sim: simulation volume over its best on the material (NaN without both sides).
        volume_norm_paper: the same in the paper.
        pstop_interval_pct: the paper's 95 % Wilson interval of its P-stop rate.
        volume_beyond: the volume difference exceeds the paper's std (None without both sides).
        pstop_beyond: the simulated rate is outside ``pstop_interval_pct``.
    """

    method: str
    material: str
    sim: Values | None
    paper: Values | None
    volume_norm_sim: float = NAN
    volume_norm_paper: float = NAN
    pstop_interval_pct: tuple[float, float] | None = None
    volume_beyond: bool | None = None
    pstop_beyond: bool | None = None

    @property
    def paired(self) -> bool:
        """Both the simulation and the paper have this cell."""
        return self.sim is not None and self.paper is not None


@dataclass(frozen=True)
class Correlation:
    """Spearman's ρ between simulation and paper over the paired cells (NaN and a note if
    undefined)."""

    quantity: str
    rho: float
    p: float
    n: int
    note: str | None = None


@dataclass
class Comparison:
    """The report's cells against a reference table."""

    source: ReferenceSource
    volume_method: str
    volume_rule: str
    rows: list[Row]
    pstop: Correlation
    volume: Correlation
    checks: list[Check] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        """Every claim of the bar passed (an N/A is not a pass)."""
        return all(c.passed for c in self.checks)

    def difference_lines(self) -> list[str]:
        """One line per difference beyond the paper's spread."""
        out = []
        for r in self.rows:
            if r.sim is None or r.paper is None:
                continue
            if r.volume_beyond:
                delta = r.sim.volume_mean_cm3 - r.paper.volume_mean_cm3
                out.append(
                    f"{r.method} on {r.material}: volume {num(r.sim.volume_mean_cm3, 1)} cm³ vs "
                    f"paper {mean_pm_std(r.paper.volume_mean_cm3, r.paper.volume_std_cm3)} "
                    f"(difference {delta:+.1f} > std {r.paper.volume_std_cm3:.1f})"
                )
            if r.pstop_beyond and r.pstop_interval_pct is not None:
                low, high = r.pstop_interval_pct
                out.append(
                    f"{r.method} on {r.material}: P-stop rate {num(r.sim.pstop_rate_pct, 0)}% vs "
                    f"paper {num(r.paper.pstop_rate_pct, 0)}% (outside its 95% interval "
                    f"[{low:.1f}, {high:.1f}] at n={r.paper.n})"
                )
        return out

    def missing_lines(self) -> list[str]:
        """The reference's cells that no run has."""
        return [f"{r.method} on {r.material}" for r in self.rows if r.sim is None]

    def runs_only_lines(self) -> list[str]:
        """The runs' cells that the reference does not have."""
        return [f"{r.method} on {r.material}" for r in self.rows if r.paper is None]

    def correlation_lines(self) -> list[str]:
        """One line per correlation: ρ, the cells and the p-value, or why it is undefined."""
        out = []
        for c in (self.pstop, self.volume):
            if is_finite(c.rho):
                out.append(f"{c.quantity}: ρ = {c.rho:.3f} over {c.n} cells (p = {c.p:.3g})")
            else:
                out.append(f"{c.quantity}: ρ undefined over {c.n} cells ({c.note})")
        return out

    def bar_summary(self) -> str:
        """``met: 15 PASS, 0 FAIL, 0 N/A of 15`` (``not met`` unless every claim passed)."""
        counts = {s: sum(c.status == s for c in self.checks) for s in ("PASS", "FAIL", "N/A")}
        verdict = "met" if self.passed else "not met"
        return (
            f"{verdict}: {counts['PASS']} PASS, {counts['FAIL']} FAIL, {counts['N/A']} N/A "
            f"of {len(self.checks)}"
        )


def wilson_interval(rate_pct: float, n: int, z: float = Z_95) -> tuple[float, float]:
    """Wilson score interval of a binomial rate.

    Args:
        rate_pct: the observed rate in percent (as printed; need not be a whole number of scoops).
        n: trials behind it.
        z: normal quantile (default two-sided 95 %).

    Returns:
        (low, high) in percent.
    """
    p = rate_pct / 100.0
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z / denom * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    low = 0.0 if p <= 0.0 else max(0.0, centre - half)
    high = 1.0 if p >= 1.0 else min(1.0, centre + half)
    return 100.0 * low, 100.0 * high


def beyond_spread(sim: Values, paper: Values) -> tuple[bool, bool]:
    """Whether the simulation differs from the paper by more than the paper's own spread.

    Args:
        sim: the simulated cell.
        paper: the reference cell (its ``n`` is the paper's scoop count).

    Returns:
        (volume beyond: ``|sim mean − paper mean| > paper std``, P-stop beyond: the simulated rate
        outside the paper's :func:`wilson_interval`). NaN compares as not beyond.
    """
    low, high = wilson_interval(paper.pstop_rate_pct, paper.n)
    volume = abs(sim.volume_mean_cm3 - paper.volume_mean_cm3) > paper.volume_std_cm3
    pstop = is_finite(sim.pstop_rate_pct) and not (low <= sim.pstop_rate_pct <= high)
    return volume, pstop


def spearman(quantity: str, x: list[float], y: list[float]) -> Correlation:
    """Spearman's ρ (``scipy.stats.spearmanr``, average ranks for ties) of paired values.

    Args:
        quantity: what is correlated, for the report.
        x: simulation values.
        y: the paper's values, same order.

    Returns:
        ρ and its p-value; NaN and a note for fewer than three pairs or a constant side.
    """
    n = len(x)
    if n < 3:
        return Correlation(quantity, NAN, NAN, n, "fewer than three cells in both")
    if len(set(x)) == 1 or len(set(y)) == 1:
        side = "simulation" if len(set(x)) == 1 else "paper"
        return Correlation(quantity, NAN, NAN, n, f"all {side} values equal")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = stats.spearmanr(x, y)
    return Correlation(quantity, float(res.statistic), float(res.pvalue), n)


def compare(table: AblationTable, reference: ReferenceTable) -> Comparison:
    """Set the ablation table's cells beside a reference table.

    Args:
        table: the report's ablation table (cells are ``record.method`` × ``record.terrain``).
        reference: from :func:`load_reference`.

    Returns:
        The rows in the reference's order, then the runs' cells it lacks; the correlations; the
        bar. Cells where no scoop ran count as missing from the runs.
    """
    sim = {(c.method, c.material): _sim_values(c) for c in table.cells if c.n > 0}
    paper = {
        (c.method, c.material): Values(
            reference.scoops_for(c.material),
            c.volume_cm3_mean,
            c.volume_cm3_std,
            c.pstop_rate_pct,
            c.completion_pct,
        )
        for c in reference.cells
    }
    keys = list(paper) + [k for k in sim if k not in paper]
    rows = [Row(m, mat, sim.get((m, mat)), paper.get((m, mat))) for m, mat in keys]
    for row in rows:
        if row.paper is not None:
            row.pstop_interval_pct = wilson_interval(row.paper.pstop_rate_pct, row.paper.n)
        if row.sim is not None and row.paper is not None:
            row.volume_beyond, row.pstop_beyond = beyond_spread(row.sim, row.paper)
    _normalise(rows)
    paired = [r for r in rows if r.paired]
    pstop = _correlate("P-stop rate", paired, lambda r, side: getattr(r, side).pstop_rate_pct)
    volume = _correlate(
        "volume / material's best mean", paired, lambda r, side: getattr(r, f"volume_norm_{side}")
    )
    comparison = Comparison(
        reference.source, table.volume_method, table.volume_rule, rows, pstop, volume
    )
    comparison.checks = evaluate_bar(sim, pstop.rho, volume.rho)
    return comparison


def _sim_values(cell: Cell) -> Values:
    return Values(
        cell.n,
        cell.volume_mean_cm3,
        cell.volume_std_cm3,
        cell.pstop_rate_pct,
        cell.completion_mean_pct,
    )


def _normalise(rows: list[Row]) -> None:
    """Fill each paired row's volume over the best mean of its material (paired rows only)."""
    usable = [
        r
        for r in rows
        if r.sim is not None
        and r.paper is not None
        and is_finite(r.sim.volume_mean_cm3)
        and is_finite(r.paper.volume_mean_cm3)
    ]
    for material in {r.material for r in usable}:
        here = [r for r in usable if r.material == material]
        best_sim = max(r.sim.volume_mean_cm3 for r in here if r.sim is not None)
        best_paper = max(r.paper.volume_mean_cm3 for r in here if r.paper is not None)
        for r in here:
            assert r.sim is not None and r.paper is not None
            r.volume_norm_sim = r.sim.volume_mean_cm3 / best_sim if best_sim > 0 else NAN
            r.volume_norm_paper = r.paper.volume_mean_cm3 / best_paper if best_paper > 0 else NAN


def _correlate(quantity: str, rows: list[Row], value: Callable[[Row, str], float]) -> Correlation:
    pairs = [(value(r, "sim"), value(r, "paper")) for r in rows]
    pairs = [(x, y) for x, y in pairs if is_finite(x) and is_finite(y)]
    return spearman(quantity, [x for x, _ in pairs], [y for _, y in pairs])
