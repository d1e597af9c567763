"""How numbers print in the human-readable tables (the machine formats keep full precision)."""

from __future__ import annotations

from excavate.report.stats import Interval, PValue, is_finite

DASH = "–"


def num(x: float, digits: int) -> str:
    """``x`` with ``digits`` decimals, or a dash for NaN."""
    return f"{x:.{digits}f}" if is_finite(x) else DASH


def mean_pm_std(mean: float, std: float) -> str:
    """``mean ± std`` with one decimal, as the paper prints volumes."""
    return f"{num(mean, 1)} ± {num(std, 1)}"


def interval(ci: Interval) -> str:
    """``[low, high]`` with one decimal, or a dash."""
    if not (is_finite(ci.low) and is_finite(ci.high)):
        return DASH
    return f"[{ci.low:.1f}, {ci.high:.1f}]"


def p_value(p: PValue | None) -> str:
    """A p-value with three decimals, ``<0.001`` below that, a dash when undefined and
    ``baseline`` for the baseline's own row."""
    if p is None:
        return "baseline"
    if not is_finite(p.p):
        return DASH
    return "<0.001" if p.p < 0.001 else f"{p.p:.3f}"
