"""Where the protective stops come: per method and material, the P-stops by phase of the plan.

The paper says of its gravel and slate that P-stops came "often during the penetration phase or
early drag phase", so the drag is split at its midpoint (in the plan's time, from the scoop's own
``phase_start_s``). With each row, the stopped scoops' stop times, their completion and the
force at the stop, as medians: when the stops come is part of whether a simulated row fails
for the paper's reasons.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from excavate.records import STATUS_OK, ScoopRecord
from excavate.report.ablation import AblationTable
from excavate.report.collect import Collection
from excavate.report.stats import NAN

#: The columns of the table, in the plan's order; a stop whose phase is not recorded is "unknown".
STOP_WHERE: tuple[str, ...] = ("penetrate", "early drag", "late drag", "scoop", "lift", "unknown")


@dataclass(frozen=True)
class StopTiming:
    """The P-stops of one cell of the ablation table.

    Attributes:
        method: the row's method (as in the ablation table).
        material: the terrain.
        n: scoops that ran (failed scoops are left out, as in the ablation table).
        pstops: scoops that ended in a P-stop.
        where: P-stops per entry of :data:`STOP_WHERE` (every key present).
        time_median_s: median stop time from the start of the plan; NaN without stops.
        completion_median_pct: median completion of the stopped scoops; NaN without stops.
        force_median_n: median force norm of the wrench at the stop; NaN when none recorded.
    """

    method: str
    material: str
    n: int
    pstops: int
    where: dict[str, int]
    time_median_s: float
    completion_median_pct: float
    force_median_n: float


def stop_where(record: ScoopRecord) -> str:
    """Which entry of :data:`STOP_WHERE` a stopped scoop's stop falls in.

    Args:
        record: a scoop record with ``pstop`` set.

    Returns:
        The phase; a stop in the drag is "early drag" before the drag's midpoint (the mean of
        the drag's and the scoop phase's start times), "late drag" from it on.
    """
    phase = record.pstop_phase
    if phase == "drag":
        starts = record.phase_start_s
        t = record.pstop_time_s
        if t is None or "drag" not in starts or "scoop" not in starts:
            return "unknown"
        middle = 0.5 * (starts["drag"] + starts["scoop"])
        return "early drag" if t < middle else "late drag"
    return phase if phase in STOP_WHERE else "unknown"


def _median(values: list[float]) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return float(np.median(finite)) if finite else NAN


def build_stop_timing(collection: Collection, table: AblationTable) -> list[StopTiming]:
    """One :class:`StopTiming` per cell of ``table``, in its order.

    Args:
        collection: the merged runs the table was built from.
        table: the ablation table (its cells give the rows and their order).

    Returns:
        The rows.
    """
    groups: dict[tuple[str, str], list[ScoopRecord]] = {}
    for s in collection.scoops:
        if s.record.status == STATUS_OK:
            groups.setdefault((s.method, s.record.terrain), []).append(s.record)
    rows = []
    for cell in table.cells:
        records = groups.get((cell.method, cell.material), [])
        stopped = [r for r in records if r.pstop]
        where = dict.fromkeys(STOP_WHERE, 0)
        for r in stopped:
            where[stop_where(r)] += 1
        rows.append(
            StopTiming(
                method=cell.method,
                material=cell.material,
                n=len(records),
                pstops=len(stopped),
                where=where,
                time_median_s=_median(
                    [r.pstop_time_s for r in stopped if r.pstop_time_s is not None]
                ),
                completion_median_pct=_median([r.completion_pct for r in stopped]),
                force_median_n=_median(
                    [float(np.linalg.norm(r.pstop_wrench[:3])) for r in stopped if r.pstop_wrench]
                ),
            )
        )
    return rows
