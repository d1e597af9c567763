"""How far each scoop's blade got along its cut, and what was left to close after it.

Completion % is time: the share of the plan run before a P-stop. RAIC trades distance for load,
so a RAIC scoop can run all of its time and cut a fraction of its plan. This table reads the
distance from the time series. The cut is the penetrate and drag phases (with a dive primitive,
its curve is planned in the penetration, so the drag phase alone would miss it); ``u`` is the
horizontal direction of the planned tip's displacement over the cut. Per scoop:

* the plan's and the measured tip's horizontal advance along ``u`` over the cut's samples (up to
  a P-stop in it);
* how far the attractor is behind the plan along ``u`` at the cut's last sample (at the P-stop, if
  one came in the cut): RAIC's held-back target, 0 for impedance control, whose target is the plan;
* for scoops that ran to the end without a P-stop: how much further the tip went along ``u``
  after the cut than the plan did (the tip closing its lag, RAIC's once its feedback term pulls
  the attractor back to the plan, the admittance's in impedance control), and the tip's peak
  speed along ``u`` then (over ``SPEED_WINDOW_S``).

Per row (material x method): the median and the range over the scoops. A scoop is left out of a
row's cells when its time series is missing or has a non-finite value where it is read, or its
cut has fewer than two samples or a plan that moves under ``MIN_CUT_M``: the scoops that got
least far, so the "Measured" count says how many are in. docs/fidelity.md (session 23) read the
simulated gravel's RAIC rows with it::

    python -m excavate.report.progress runs/s22_cal_it50_fast_tau02_raic_pds
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from excavate.report.collect import Collection
from excavate.report.figures.common import timeseries
from excavate.report.table_tool import run_table_tool

#: The phases of the cut: the blade goes into the bed and along it.
CUT_PHASES = ("penetrate", "drag")
#: The tip's speed is its advance over this window, divided by the window's time (the servo's
#: and the sensor's noise averaged out; the catch-up lasts tenths of a second).
SPEED_WINDOW_S = 0.05
#: A cut whose plan moves less than this horizontally has no direction to measure along (m).
MIN_CUT_M = 1e-3


@dataclass(frozen=True)
class ScoopProgress:
    """One scoop's advance along its cut.

    Attributes:
        plan_cut_m: the plan's horizontal advance along ``u`` over the cut's samples.
        tip_cut_m: the measured tip's advance along ``u`` over the same samples.
        attractor_behind_m: plan minus attractor along ``u`` at the cut's last sample.
        tip_beyond_plan_m: after the cut, the tip's advance along ``u`` minus the plan's; None
            for a scoop that P-stopped (its series ends at the stop) or ended in the cut.
        tip_peak_speed_m_s: the tip's peak speed along ``u`` after the cut; None as above, and
            when less than ``SPEED_WINDOW_S`` of series follows the cut.
    """

    plan_cut_m: float
    tip_cut_m: float
    attractor_behind_m: float
    tip_beyond_plan_m: float | None
    tip_peak_speed_m_s: float | None


@dataclass(frozen=True)
class ProgressRow:
    """One row (material x method) of the progress table.

    Attributes:
        terrain, method: the row.
        scoops: scoops that ran (failed ones left out).
        progress: one entry per scoop that could be measured (see the module's docstring).
    """

    terrain: str
    method: str
    scoops: int
    progress: list[ScoopProgress]


def _positions(cols: dict[str, np.ndarray], pose: str) -> np.ndarray:
    """(n, 3) positions of one of the series' poses (``plan``, ``att``, ``meas``)."""
    return np.column_stack([cols[f"{pose}_{axis}_m"] for axis in ("x", "y", "z")])


def scoop_progress(cols: dict[str, np.ndarray], pstop: bool) -> ScoopProgress | None:
    """The advance of one scoop along its cut.

    Args:
        cols: a scoop's time series (``excavate.records.read_timeseries``).
        pstop: whether the scoop P-stopped (its series then ends at the stop).

    Returns:
        The progress, or None when it cannot be measured (see the module's docstring).
    """
    cut = np.flatnonzero(np.isin(cols["phase"], CUT_PHASES))
    if len(cut) < 2:
        return None
    t_s = cols["t_s"]
    plan, tip, attractor = (_positions(cols, pose) for pose in ("plan", "meas", "att"))
    if not all(np.isfinite(a).all() for a in (t_s, plan, tip, attractor)):
        return None
    first, last = int(cut[0]), int(cut[-1])
    horizontal = (plan[last] - plan[first]) * np.array([1.0, 1.0, 0.0])
    length = float(np.linalg.norm(horizontal))
    if length < MIN_CUT_M:
        return None
    u = horizontal / length
    along_tip, along_plan = tip @ u, plan @ u
    tip_cut = float(along_tip[last] - along_tip[first])
    behind = float(along_plan[last] - attractor[last] @ u)
    end = len(t_s) - 1
    if pstop or last == end:
        return ScoopProgress(length, tip_cut, behind, None, None)
    beyond = float((along_tip[end] - along_tip[last]) - (along_plan[end] - along_plan[last]))
    speed = _peak_speed(t_s[last:], along_tip[last:])
    return ScoopProgress(length, tip_cut, behind, beyond, speed)


def _peak_speed(t_s: np.ndarray, along: np.ndarray) -> float | None:
    """The largest advance over ``SPEED_WINDOW_S`` divided by its time, or None when the series
    is shorter than the window."""
    if t_s[-1] - t_s[0] < SPEED_WINDOW_S:
        return None
    # For each start sample, the first sample at least the window later.
    stop = np.searchsorted(t_s, t_s + SPEED_WINDOW_S - 1e-9)
    valid = stop < len(t_s)
    begin, stop = np.flatnonzero(valid), stop[valid]
    return float(np.max((along[stop] - along[begin]) / (t_s[stop] - t_s[begin])))


def progress_rows(collection: Collection) -> list[ProgressRow]:
    """One row per material and method (``Collection.rows``).

    Args:
        collection: merged runs (``excavate.report.collect.load_runs``).

    Returns:
        The rows.
    """
    rows = []
    for terrain, method, scoops in collection.rows():
        found = [
            x
            for s in scoops
            if (cols := timeseries(s)) and (x := scoop_progress(cols, s.record.pstop))
        ]
        rows.append(ProgressRow(terrain, method, len(scoops), found))
    return rows


def _summary(values: list[float | None], scale: float) -> str:
    """``median [min, max]`` of the finite values, times ``scale``; ``-`` when there is none."""
    kept = [v * scale for v in values if v is not None and math.isfinite(v)]
    if not kept:
        return "-"
    return f"{np.median(kept):.1f} [{min(kept):.1f}, {max(kept):.1f}]"


def render_markdown(rows: list[ProgressRow]) -> str:
    """The progress table in Markdown.

    Args:
        rows: from :func:`progress_rows`.

    Returns:
        The table, one line per row, and how to read it.
    """
    lines = [
        "| Material | Method | Scoops | Measured | Plan's cut (cm) | Tip's cut (cm) "
        "| Attractor behind the plan at the cut's end (cm) | Ran to the end "
        "| Tip beyond the plan after the cut (cm) | Tip's peak speed after the cut (cm/s) |",
        "|:--|:--|--:|--:|--:|--:|--:|--:|--:|--:|",
    ]
    for row in rows:
        got = row.progress
        ran = [x for x in got if x.tip_beyond_plan_m is not None]
        lines.append(
            f"| {row.terrain} | {row.method} | {row.scoops} | {len(got)} "
            f"| {_summary([x.plan_cut_m for x in got], 100)} "
            f"| {_summary([x.tip_cut_m for x in got], 100)} "
            f"| {_summary([x.attractor_behind_m for x in got], 100)} | {len(ran)} "
            f"| {_summary([x.tip_beyond_plan_m for x in ran], 100)} "
            f"| {_summary([x.tip_peak_speed_m_s for x in ran], 100)} |"
        )
    lines += [
        "",
        "Median [min, max] over the scoops. Horizontal distances along the plan's direction over the "
        f"cut ({' and '.join(CUT_PHASES)}): the plan's and the measured tip's advance (to a P-stop "
        "in the cut) and the attractor's distance behind the plan at the cut's end or the stop; for "
        "the scoops that ran to the end without a P-stop, the tip's advance after the cut beyond the "
        f"plan's and its peak speed (over {SPEED_WINDOW_S * 1e3:g} ms).",
    ]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    """``python -m excavate.report.progress RUN_DIR...``: print the progress table (exit 2 on a bad
    run)."""
    return run_table_tool(argv, __doc__.splitlines()[0], progress_rows, render_markdown)


if __name__ == "__main__":
    raise SystemExit(main())
