"""The fidelity bar: the paper's qualitative findings as PASS/FAIL claims on simulated cells."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

from excavate.report.formatting import num
from excavate.report.stats import NAN, is_finite

IMPEDANCE_PDS = "impedance_pds"
IMPEDANCE_PRIMITIVES = "impedance_primitives"
RAIC_PDS = "raic_pds"
RAIC_PRIMITIVES = "raic_primitives"

#: Bar: ρ thresholds (P-stop rate, normalised volume).
RHO_PSTOP_MIN = 0.8
RHO_VOLUME_MIN = 0.7
#: ρ is a ratio of small integer sums; scipy can return 0.8 as 0.7999999999999999, so a ρ this
#: close below a threshold meets it.
RHO_ROUNDING = 1e-9

_Key = tuple[str, str]


@dataclass(frozen=True)
class Values:
    """The numbers of one cell, from the simulation or from the reference."""

    n: int
    volume_mean_cm3: float
    volume_std_cm3: float
    pstop_rate_pct: float
    completion_pct: float


@dataclass(frozen=True)
class Check:
    """One claim of the bar; ``passed`` is None when a cell it needs is missing."""

    group: str
    claim: str
    passed: bool | None
    detail: str

    @property
    def status(self) -> str:
        """``PASS``, ``FAIL`` or ``N/A``."""
        return "N/A" if self.passed is None else "PASS" if self.passed else "FAIL"


def evaluate_bar(cells: Mapping[_Key, Values], rho_pstop: float, rho_volume: float) -> list[Check]:
    """The fidelity bar, one check per claim.

    * Gravel and slate, each: ``impedance_pds`` P-stop rate ≥ 75 %; ``raic_primitives`` P-stop
      rate ≤ 15 % with completion ≥ 85 %; ``raic_primitives`` volume ≥ 3 × ``impedance_pds``;
      ``impedance_primitives`` and ``raic_pds`` each with a volume between those two (inclusive).
    * Pebbles: every one of the four methods' mean volume within ±20 % of the four's mean; every
      method's P-stop rate ≤ 25 %.
    * Mulch: RAIC lowers the P-stop rate per pair: ``raic_pds`` < ``impedance_pds`` and
      ``raic_primitives`` < ``impedance_primitives``.
    * Spearman ρ ≥ 0.8 for the P-stop rate and ≥ 0.7 for the normalised volume.

    Args:
        cells: (method, material) → the simulated numbers.
        rho_pstop: Spearman ρ of the P-stop rate (NaN when undefined).
        rho_volume: Spearman ρ of the normalised volume.

    Returns:
        The checks in the order above; N/A (``passed`` None) when a cell is missing.
    """
    checks: list[Check] = []
    for material in ("gravel", "slate"):
        checks += _hard_terrain(cells, material)
    checks += _pebbles(cells)
    checks += _mulch(cells)
    for name, rho, limit in (
        ("P-stop rate", rho_pstop, RHO_PSTOP_MIN),
        ("normalised volume", rho_volume, RHO_VOLUME_MIN),
    ):
        claim = f"Spearman ρ of the {name} ≥ {limit}"
        if not is_finite(rho):
            checks.append(Check("Rank agreement", claim, None, "ρ undefined"))
        else:
            met = rho >= limit - RHO_ROUNDING
            checks.append(Check("Rank agreement", claim, met, f"ρ = {rho:.3f}"))
    return checks


def _check(
    cells: Mapping[_Key, Values],
    group: str,
    claim: str,
    keys: list[_Key],
    test: Callable[[list[Values]], tuple[bool, str]],
) -> Check:
    missing = [f"{m} on {mat}" for m, mat in keys if (m, mat) not in cells]
    if missing:
        return Check(group, claim, None, "missing from the runs: " + ", ".join(missing))
    passed, detail = test([cells[k] for k in keys])
    return Check(group, claim, passed, detail)


def _pct(x: float) -> str:
    return f"{num(x, 0)}%"


def _vol(x: float) -> str:
    return f"{num(x, 1)} cm³"


def _hard_terrain(cells: Mapping[_Key, Values], material: str) -> list[Check]:
    group = material.capitalize()
    ipds, rprim = (IMPEDANCE_PDS, material), (RAIC_PRIMITIVES, material)
    out = [
        _check(
            cells,
            group,
            f"{IMPEDANCE_PDS} P-stop rate ≥ 75%",
            [ipds],
            lambda v: (v[0].pstop_rate_pct >= 75.0, _pct(v[0].pstop_rate_pct)),
        ),
        _check(
            cells,
            group,
            f"{RAIC_PRIMITIVES} P-stop rate ≤ 15% with completion ≥ 85%",
            [rprim],
            lambda v: (
                v[0].pstop_rate_pct <= 15.0 and v[0].completion_pct >= 85.0,
                f"P-stop {_pct(v[0].pstop_rate_pct)}, completion {_pct(v[0].completion_pct)}",
            ),
        ),
        _check(
            cells,
            group,
            f"{RAIC_PRIMITIVES} volume ≥ 3 × {IMPEDANCE_PDS}",
            [rprim, ipds],
            lambda v: (
                # Nothing scooped is not three times nothing: the ratio needs a positive volume.
                v[0].volume_mean_cm3 > 0.0 and v[0].volume_mean_cm3 >= 3.0 * v[1].volume_mean_cm3,
                f"{_vol(v[0].volume_mean_cm3)} vs 3 × {_vol(v[1].volume_mean_cm3)}",
            ),
        ),
    ]
    for method in (IMPEDANCE_PRIMITIVES, RAIC_PDS):
        out.append(
            _check(
                cells,
                group,
                f"{method} volume between {IMPEDANCE_PDS} and {RAIC_PRIMITIVES}",
                [ipds, (method, material), rprim],
                lambda v: (
                    v[0].volume_mean_cm3 <= v[1].volume_mean_cm3 <= v[2].volume_mean_cm3,
                    f"{_vol(v[0].volume_mean_cm3)} ≤ {_vol(v[1].volume_mean_cm3)} ≤ "
                    f"{_vol(v[2].volume_mean_cm3)}",
                ),
            )
        )
    return out


def _pebbles(cells: Mapping[_Key, Values]) -> list[Check]:
    methods = (IMPEDANCE_PDS, IMPEDANCE_PRIMITIVES, RAIC_PDS, RAIC_PRIMITIVES)
    keys = [(m, "pebbles") for m in methods]

    def spread(v: list[Values]) -> tuple[bool, str]:
        means = [x.volume_mean_cm3 for x in v]
        centre = sum(means) / len(means)
        worst = max(abs(m - centre) for m in means) / centre if centre > 0 else NAN
        return worst <= 0.2, f"largest deviation {100 * worst:.1f}% of the mean {_vol(centre)}"

    def rates(v: list[Values]) -> tuple[bool, str]:
        listed = ", ".join(f"{m} {_pct(x.pstop_rate_pct)}" for m, x in zip(methods, v, strict=True))
        return all(x.pstop_rate_pct <= 25.0 for x in v), listed

    return [
        _check(
            cells, "Pebbles", "four methods' mean volume within ±20% of their mean", keys, spread
        ),
        _check(cells, "Pebbles", "every method's P-stop rate ≤ 25%", keys, rates),
    ]


def _mulch(cells: Mapping[_Key, Values]) -> list[Check]:
    out = []
    for raic, imp in ((RAIC_PDS, IMPEDANCE_PDS), (RAIC_PRIMITIVES, IMPEDANCE_PRIMITIVES)):
        out.append(
            _check(
                cells,
                "Mulch",
                f"{raic} P-stop rate < {imp}",
                [(raic, "mulch"), (imp, "mulch")],
                lambda v: (
                    v[0].pstop_rate_pct < v[1].pstop_rate_pct,
                    f"{_pct(v[0].pstop_rate_pct)} vs {_pct(v[1].pstop_rate_pct)}",
                ),
            )
        )
    return out
