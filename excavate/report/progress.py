"""How far each scoop's blade got along its drag, and what RAIC's attractor left for afterwards.

Completion % is time: the share of the plan run before a P-stop. RAIC trades distance for load,
so a RAIC scoop can complete 100 % of its time and drag a fraction of its plan. This table reads
the distance from the time series. Per scoop, along the plan's drag direction ``u`` (the planned
tip's displacement over the drag phase, a unit vector):

* the plan's and the measured tip's advance over the drag samples (up to a P-stop in the drag);
* how far the attractor is behind the plan at the drag's last sample (RAIC's held-back target;
  0 for impedance control, whose target is the plan);
* after the drag (the scoop, the lift and the settle): how much further the tip went along ``u``
  than the plan did (the catch-up once the attractor is released), and the tip's peak speed
  then (over ``SPEED_WINDOW_S``).

Per row (material x method): the median and the range over the scoops.
docs/fidelity.md (session 23) read the simulated gravel's RAIC + PDS rows with it::

    python -m excavate.report.progress runs/paper_ablation/2026-12-14_09-00-00
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from excavate.report.collect import Collection, Scoop, load_runs
from excavate.report.errors import ReportError
from excavate.report.figures.common import timeseries

#: The tip's speed is its displacement over this window, divided by it (the servo's and the
#: sensor's noise averaged out; the catch-up lasts tenths of a second).
SPEED_WINDOW_S = 0.05
#: A drag whose plan moves less than this has no direction to measure along (m).
MIN_DRAG_M = 1e-3


@dataclass(frozen=True)
class ScoopProgress:
    """One scoop's advance along its drag.

    Attributes:
        plan_drag_m: the plan's advance along ``u`` over the drag samples.
        tip_drag_m: the measured tip's advance along ``u`` over the same samples.
        attractor_behind_m: plan minus attractor, along ``u``, at the drag's last sample; None
            when the scoop ended in the drag.
        tip_beyond_plan_m: after the drag, the tip's advance along ``u`` minus the plan's; None
            when the scoop ended in the drag.
        tip_peak_speed_m_s: the tip's peak speed after the drag; None when the scoop ended in
            the drag.
    """

    plan_drag_m: float
    tip_drag_m: float
    attractor_behind_m: float | None
    tip_beyond_plan_m: float | None
    tip_peak_speed_m_s: float | None


@dataclass(frozen=True)
class ProgressRow:
    """One row (material x method) of the progress table.

    Attributes:
        terrain, method: the row.
        scoops: scoops that ran (failed ones left out).
        progress: one entry per scoop whose time series has a drag to measure; the others (a
            P-stop before the drag, a missing time series) are not in it.
    """

    terrain: str
    method: str
    scoops: int
    progress: list[ScoopProgress]


def _positions(cols: dict[str, np.ndarray], pose: str) -> np.ndarray:
    return np.column_stack([cols[f"{pose}_{axis}_m"] for axis in ("x", "y", "z")])


def scoop_progress(cols: dict[str, np.ndarray]) -> ScoopProgress | None:
    """The advance of one scoop along its drag.

    Args:
        cols: a scoop's time series (``excavate.records.read_timeseries``).

    Returns:
        The progress, or None when the series has fewer than two drag samples or the plan does
        not move ``MIN_DRAG_M`` over them.
    """
    drag = np.flatnonzero(cols["phase"] == "drag")
    if len(drag) < 2:
        return None
    plan, tip = _positions(cols, "plan"), _positions(cols, "meas")
    first, last = int(drag[0]), int(drag[-1])
    direction = plan[last] - plan[first]
    length = float(np.linalg.norm(direction))
    if length < MIN_DRAG_M:
        return None
    u = direction / length
    tip_drag = float((tip[last] - tip[first]) @ u)
    end = len(cols["t_s"]) - 1
    if last == end:  # the scoop ended in the drag (a P-stop): nothing after it
        return ScoopProgress(length, tip_drag, None, None, None)
    attractor = _positions(cols, "att")
    behind = float((plan[last] - attractor[last]) @ u)
    beyond = float((tip[end] - tip[last]) @ u - (plan[end] - plan[last]) @ u)
    return ScoopProgress(length, tip_drag, behind, beyond, _peak_speed(cols["t_s"], tip, last))


def _peak_speed(t_s: np.ndarray, tip: np.ndarray, start: int) -> float:
    """The tip's largest displacement over ``SPEED_WINDOW_S``, divided by it, from ``start`` on."""
    dt = float(np.median(np.diff(t_s)))
    lag = max(1, int(round(SPEED_WINDOW_S / dt)))
    after = tip[start:]
    if len(after) <= lag:
        return float(np.linalg.norm(after[-1] - after[0]) / max(t_s[-1] - t_s[start], dt))
    steps = np.linalg.norm(after[lag:] - after[:-lag], axis=1)
    return float(steps.max() / (lag * dt))


def progress_rows(collection: Collection) -> list[ProgressRow]:
    """One row per material and method, materials in first-seen order, methods in config order.

    Args:
        collection: merged runs (``excavate.report.collect.load_runs``).

    Returns:
        The rows.
    """
    groups: dict[tuple[str, str], list[Scoop]] = {}
    for s in collection.scoops:
        if not s.failed:
            groups.setdefault((s.record.terrain, s.method), []).append(s)
    rows = []
    for terrain in collection.material_order():
        for method in collection.method_order():
            scoops = groups.get((terrain, method))
            if not scoops:
                continue
            found = [x for s in scoops if (cols := timeseries(s)) and (x := scoop_progress(cols))]
            rows.append(ProgressRow(terrain, method, len(scoops), found))
    return rows


def _summary(values: list[float | None], scale: float) -> str:
    """``median [min-max]`` of the values that are not None, times ``scale``; ``-`` for none."""
    kept = [v * scale for v in values if v is not None]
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
        "| Material | Method | Scoops | With a drag | Plan's drag (cm) | Tip's drag (cm) "
        "| Past the drag | Attractor behind the plan then (cm) | Tip beyond the plan after (cm) "
        "| Tip's peak speed after (cm/s) |",
        "|:--|:--|--:|--:|--:|--:|--:|--:|--:|--:|",
    ]
    for row in rows:
        got = row.progress
        past = [x for x in got if x.attractor_behind_m is not None]
        lines.append(
            f"| {row.terrain} | {row.method} | {row.scoops} | {len(got)} "
            f"| {_summary([x.plan_drag_m for x in got], 100)} "
            f"| {_summary([x.tip_drag_m for x in got], 100)} | {len(past)} "
            f"| {_summary([x.attractor_behind_m for x in past], 100)} "
            f"| {_summary([x.tip_beyond_plan_m for x in past], 100)} "
            f"| {_summary([x.tip_peak_speed_m_s for x in past], 100)} |"
        )
    lines += [
        "",
        "Median [min, max] over the scoops. Distances along the plan's drag direction: the plan's "
        "and the measured tip's advance over the drag (to a P-stop in it); for the scoops that went "
        "past the drag, the attractor's distance behind the plan at the drag's end and, after it, "
        f"the tip's advance beyond the plan's and its peak speed (over {SPEED_WINDOW_S * 1e3:g} ms).",
    ]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    """``python -m excavate.report.progress RUN_DIR...``: print the progress table (exit 2 on a
    bad run)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dirs", nargs="+", type=Path, help="run folders (merged)")
    args = parser.parse_args(argv)
    try:
        rows = progress_rows(load_runs(args.run_dirs))
        if not rows:
            raise ReportError("no scoop recorded yet in " + ", ".join(map(str, args.run_dirs)))
        print(render_markdown(rows), end="")
    except ReportError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
