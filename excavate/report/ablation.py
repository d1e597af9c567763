"""The paper's ablation table (method × material) with confidence intervals and tests.

Volume rule: the *measured* volume, P-stops included with what they held, as the paper's Table
"Performance comparison of control methods across test terrains" reports it. Failed scoops are
left out of every statistic and counted apart.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from excavate.records import STATUS_OK
from excavate.report.collect import Collection, Scoop
from excavate.report.errors import ReportError
from excavate.report.stats import (
    BOOTSTRAP_RESAMPLES,
    BOOTSTRAP_SEED,
    CONFIDENCE,
    NAN,
    Interval,
    PValue,
    bootstrap_ci,
    fisher_p,
    is_finite,
    mann_whitney_p,
    mean_std,
)

VOLUME_RULE = "measured volume; P-stopped scoops included with the volume they held"
_TIE = 1e-9


@dataclass
class Cell:
    """One row of the table: a method (``record.method``, else the condition's name) on a
    material (``record.terrain``)."""

    method: str
    material: str
    n: int
    n_volume: int
    volume_mean_cm3: float
    volume_std_cm3: float
    volume_ci: Interval
    pstops: int
    pstop_rate_pct: float
    completion_mean_pct: float
    p_volume: PValue | None
    p_pstop: PValue | None
    failed: list[Scoop] = field(default_factory=list)
    best: set[str] = field(default_factory=set)
    notes: list[str] = field(default_factory=list)

    @property
    def is_baseline(self) -> bool:
        """True for the baseline's own rows (they carry no tests)."""
        return self.p_volume is None


@dataclass
class AblationTable:
    """All cells plus what the numbers mean."""

    volume_method: str
    baseline: str
    cells: list[Cell]
    notes: list[str] = field(default_factory=list)
    volume_rule: str = VOLUME_RULE
    confidence: float = CONFIDENCE
    bootstrap_resamples: int = BOOTSTRAP_RESAMPLES
    bootstrap_seed: int = BOOTSTRAP_SEED


def volume_methods(scoops: list[Scoop]) -> list[str]:
    """Volume methods measured (non-null) in at least one scoop, in first-seen order."""
    seen: list[str] = []
    for s in scoops:
        for k, v in s.record.volume_cm3.items():
            if v is not None and k not in seen:
                seen.append(k)
    return seen


def build_ablation(
    collection: Collection, volume_method: str = "held_bulk", baseline: str | None = None
) -> AblationTable:
    """The ablation table of a collection.

    Args:
        collection: the merged runs.
        volume_method: key of ``record.volume_cm3`` to report.
        baseline: method the others are tested against on each material; default the method of
            the first condition in config order.

    Returns:
        The table, cells in condition order then material order.

    Raises:
        ReportError: no scoops, an unknown baseline, or a volume method no scoop measured.
    """
    scoops = collection.scoops
    if not scoops:
        raise ReportError(
            "no scoop is recorded yet in " + ", ".join(str(r.path) for r in collection.runs)
        )
    methods = collection.method_order()
    if baseline is None:
        baseline = methods[0]
    elif baseline not in methods:
        raise ReportError(
            f"baseline {baseline!r} is not a method; the runs have: {', '.join(methods)}"
        )
    ran = [s for s in scoops if not s.failed]
    available = volume_methods(ran)
    if ran and volume_method not in available:
        raise ReportError(
            f"no scoop has a {volume_method!r} volume; measured methods: "
            + (", ".join(available) or "none")
        )
    groups: dict[tuple[str, str], list[Scoop]] = {}
    for s in scoops:
        groups.setdefault((s.method, s.record.terrain), []).append(s)
    materials = collection.material_order()
    cells = []
    for method in methods:
        for material in materials:
            if (method, material) not in groups:
                continue
            cell = _cell(method, material, groups[(method, material)], volume_method)
            if method != baseline:
                _test(
                    cell,
                    groups[(method, material)],
                    groups.get((baseline, material), []),
                    volume_method,
                )
            cells.append(cell)
    _mark_best(cells)
    table = AblationTable(volume_method, baseline, cells)
    missing_base = [m for m in materials if (baseline, m) not in groups]
    if missing_base:
        table.notes.append(
            f"baseline {baseline!r} has no scoops on {', '.join(missing_base)}: no tests there"
        )
    return table


def _cell(method: str, material: str, scoops: list[Scoop], volume_method: str) -> Cell:
    ok = [s for s in scoops if s.record.status == STATUS_OK]
    vols = _volumes(ok, volume_method)
    mean, std = mean_std(vols)
    pstops = sum(bool(s.record.pstop) for s in ok)
    completion, _ = mean_std([s.record.completion_pct for s in ok])
    cell = Cell(
        method=method,
        material=material,
        n=len(ok),
        n_volume=len(vols),
        volume_mean_cm3=mean,
        volume_std_cm3=std,
        volume_ci=bootstrap_ci(vols),
        pstops=pstops,
        pstop_rate_pct=100.0 * pstops / len(ok) if ok else NAN,
        completion_mean_pct=completion,
        p_volume=None,
        p_pstop=None,
        failed=[s for s in scoops if s.record.status != STATUS_OK],
    )
    if len(vols) < len(ok):
        cell.notes.append(
            f"{len(ok) - len(vols)} of {len(ok)} scoops have no {volume_method!r} volume"
        )
    if cell.volume_ci.note:
        cell.notes.append(f"95% CI: {cell.volume_ci.note}")
    return cell


def _test(cell: Cell, scoops: list[Scoop], base: list[Scoop], volume_method: str) -> None:
    """Fill the cell's p-values against the baseline's scoops on the same material."""
    ok = [s for s in scoops if s.record.status == STATUS_OK]
    base_ok = [s for s in base if s.record.status == STATUS_OK]
    cell.p_volume = mann_whitney_p(_volumes(ok, volume_method), _volumes(base_ok, volume_method))
    cell.p_pstop = fisher_p(
        cell.pstops, len(ok), sum(bool(s.record.pstop) for s in base_ok), len(base_ok)
    )
    for what, p in (("volume test", cell.p_volume), ("P-stop test", cell.p_pstop)):
        if p.note:
            cell.notes.append(f"{what}: {p.note}")


def _volumes(scoops: list[Scoop], volume_method: str) -> list[float]:
    vols = [s.record.volume_cm3.get(volume_method) for s in scoops]
    return [float(v) for v in vols if v is not None]


def _mark_best(cells: list[Cell]) -> None:
    """Mark, per material, the highest volume mean, lowest P-stop rate and highest completion."""
    for material in {c.material for c in cells}:
        here = [c for c in cells if c.material == material]
        for key, attr, sign in (
            ("volume", "volume_mean_cm3", 1.0),
            ("pstop", "pstop_rate_pct", -1.0),
            ("completion", "completion_mean_pct", 1.0),
        ):
            values = [sign * getattr(c, attr) for c in here if is_finite(getattr(c, attr))]
            if not values:
                continue
            top = max(values)
            for c in here:
                v = getattr(c, attr)
                if is_finite(v) and sign * v >= top - _TIE * max(1.0, abs(top)):
                    c.best.add(key)
