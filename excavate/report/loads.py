"""The loads behind a P-stop rate: where each row's force sat and how far it swung.

A P-stop rate says how often the load crossed the limit. This table says why: per scoop, over the
penetrate and drag phases (after the first ``SETTLE_S``, when the blade first meets the bed), the
median and the 95th percentile of the wrist force norm; per row (method x material), their ranges
over the row's scoops. For rows with a swivel it also says where in the swivel's cycle the P-stops
fell, as |sin(2 pi f t)| at the stop (the swivel angle over its amplitude: 1 at either extreme,
0 mid-sweep; the swivel starts with the penetration, paper eq. of the swivel primitive).
docs/fidelity.md (session 5) read RAIC's load plateau and the swivel's swing from it::

    python -m excavate.report.loads runs/gravel_ablation/2026-12-14_09-00-00
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from excavate.report.collect import Collection, Scoop
from excavate.report.figures.common import timeseries
from excavate.report.table_tool import run_table_tool

#: Loaded phases: the scoop and the lift carry the held material, not the cut.
LOADED_PHASES = ("penetrate", "drag")
#: Seconds left out at the start: the tip meets the surface grains (a protruding grain can read
#: 80-90 N for a few samples before the bed rearranges).
SETTLE_S = 1.0
#: |sin| above this is within 45 degrees of a swivel extreme (a uniform phase puts half there).
NEAR_EXTREME = math.sin(math.pi / 4)


@dataclass(frozen=True)
class ScoopLoad:
    """One scoop's force norm over its loaded phases.

    Attributes:
        median_n: median force norm (N).
        p95_n: 95th percentile of the force norm (N).
    """

    median_n: float
    p95_n: float


@dataclass(frozen=True)
class LoadRow:
    """One row (method x material) of the loads table.

    Attributes:
        terrain, method: the row.
        scoops: scoops that ran (failed ones left out).
        pstops: how many of them P-stopped.
        loads: one entry per scoop with a readable, loaded time series.
        swivel_at_stop: |sin(2 pi f t)| at each P-stop of a swivel scoop (empty without a swivel).
    """

    terrain: str
    method: str
    scoops: int
    pstops: int
    loads: list[ScoopLoad]
    swivel_at_stop: list[float]


def scoop_load(cols: dict[str, np.ndarray]) -> ScoopLoad | None:
    """The median and 95th percentile of the force norm in the loaded phases after SETTLE_S.

    Args:
        cols: a scoop's time series (``excavate.records.read_timeseries``).

    Returns:
        The load, or None when no sample is left (a scoop stopped within the first second).
    """
    loaded = np.isin(cols["phase"], LOADED_PHASES) & (cols["t_s"] >= SETTLE_S)
    if not loaded.any():
        return None
    norm = np.linalg.norm(
        np.column_stack([cols[k][loaded] for k in ("fx_n", "fy_n", "fz_n")]), axis=1
    )
    return ScoopLoad(float(np.median(norm)), float(np.percentile(norm, 95)))


def swivel_at_stop(scoop: Scoop) -> float | None:
    """|sin(2 pi f t)| at a swivel scoop's P-stop, t from the start of the penetration (where the
    swivel starts), or None (no P-stop, or no swivel)."""
    r = scoop.record
    amplitude = float(r.primitives.get("swivel_amplitude_rad", 0.0) or 0.0)
    if not r.pstop or r.pstop_time_s is None or amplitude == 0.0:
        return None
    frequency = float(r.primitives.get("swivel_frequency_hz", 0.0) or 0.0)
    since_penetration_s = r.pstop_time_s - (r.phase_start_s or {}).get("penetrate", 0.0)
    return abs(math.sin(2.0 * math.pi * frequency * since_penetration_s))


def load_rows(collection: Collection) -> list[LoadRow]:
    """One row per material and method (``Collection.rows``).

    Args:
        collection: merged runs (``excavate.report.collect.load_runs``).

    Returns:
        The rows.
    """
    rows = []
    for terrain, method, scoops in collection.rows():
        loads = [load for s in scoops if (cols := timeseries(s)) and (load := scoop_load(cols))]
        phases = [x for s in scoops if (x := swivel_at_stop(s)) is not None]
        rows.append(
            LoadRow(
                terrain, method, len(scoops), sum(s.record.pstop for s in scoops), loads, phases
            )
        )
    return rows


def _range(values: list[float]) -> str:
    """``min-max`` of the finite values (a NaN would make min and max depend on the order)."""
    kept = [v for v in values if math.isfinite(v)]
    return "-" if not kept else f"{min(kept):.0f}-{max(kept):.0f}"


def render_markdown(rows: list[LoadRow]) -> str:
    """The loads table in Markdown.

    Args:
        rows: from :func:`load_rows`.

    Returns:
        The table, one line per row, and a line on how to read the swivel column.
    """
    lines = [
        "| Material | Method | Scoops | P-stops | Median load per scoop (N) "
        "| 95th percentile per scoop (N) | Swivel at the P-stops: mean, near an extreme |",
        "|:--|:--|--:|--:|--:|--:|--:|",
    ]
    for row in rows:
        if row.swivel_at_stop:
            at = np.array(row.swivel_at_stop)
            swivel = f"{at.mean():.2f}, {np.mean(at > NEAR_EXTREME):.0%} of {len(at)}"
        else:
            swivel = "-"
        lines.append(
            f"| {row.terrain} | {row.method} | {row.scoops} | {row.pstops} "
            f"| {_range([x.median_n for x in row.loads])} | {_range([x.p95_n for x in row.loads])} "
            f"| {swivel} |"
        )
    lines += [
        "",
        f"Loads: the force norm in the {' and '.join(LOADED_PHASES)} phases after the first "
        f"{SETTLE_S:g} s, ranges over the scoops. Swivel: |sin(2 pi f t)| at the stop (1 at an "
        "extreme); a phase independent of the swivel gives a mean of 0.64 and half near an extreme.",
    ]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    """``python -m excavate.report.loads RUN_DIR...``: print the loads table (exit 2 on a bad
    run)."""
    return run_table_tool(argv, __doc__.splitlines()[0], load_rows, render_markdown)


if __name__ == "__main__":
    raise SystemExit(main())
