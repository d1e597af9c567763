"""Export of a planned scoop: the plan CSV and a side/top-view figure.

Separate from the planner so that :mod:`excavate.trajectory` needs numpy and scipy only; the
figure uses matplotlib's object API with the Agg canvas (no pyplot, no global backend switch).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure

from excavate.trajectory.plan import PHASES, Trajectory

__all__ = ["PLAN_CSV_COLUMNS", "write_plan_csv", "plot_plan"]

PLAN_CSV_COLUMNS: tuple[str, ...] = (
    "t_s",
    "phase",
    "x_m",
    "y_m",
    "z_m",
    "roll_rad",
    "pitch_rad",
    "yaw_rad",
)
_SCOOP_SEGMENT_M = 0.03  # length of the scoop-axis segments drawn in the figure
_SCOOP_MARKS = 40  # about this many scoop segments along the path
_PHASE_COLOURS = {
    "penetrate": "tab:red",
    "drag": "tab:blue",
    "scoop": "tab:green",
    "lift": "tab:purple",
}


def write_plan_csv(traj: Trajectory, path: Path) -> None:
    """Write the plan as CSV, one row per sample, columns :data:`PLAN_CSV_COLUMNS`.

    Floats are written with ``repr`` (round-trip exact); ``phase`` is the phase name.

    Args:
        traj: the planned trajectory.
        path: output file (its folder must exist).

    Returns:
        None.
    """
    xyz = traj.poses[:, :3, 3]
    with Path(path).open("w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(PLAN_CSV_COLUMNS)
        for t, k, p, rpy in zip(
            traj.t_s.tolist(),
            traj.phase_index.tolist(),
            xyz.tolist(),
            traj.rpy_rad.tolist(),
            strict=True,
        ):
            writer.writerow([repr(t), PHASES[k], *map(repr, p), *map(repr, rpy)])


def _phase_spans(traj: Trajectory) -> list[tuple[str, int, int]]:
    """(phase, first, last) sample indices of every phase that has samples; spans share ends."""
    firsts = np.flatnonzero(np.diff(traj.phase_index.astype(int), prepend=-1)).tolist()
    lasts = [*firsts[1:], len(traj.t_s) - 1]
    return [
        (PHASES[int(traj.phase_index[f])], f, last) for f, last in zip(firsts, lasts, strict=True)
    ]


def _draw_view(
    ax: Axes,
    traj: Trajectory,
    horizontal: tuple[np.ndarray, np.ndarray],
    vertical: tuple[np.ndarray, np.ndarray],
    colour_of_time: ScalarMappable,
) -> None:
    """One projection: the tip path by phase, phase starts, and scoop-axis segments by time.

    Args:
        ax: the axes to draw in.
        traj: the plan.
        horizontal: (tip coordinate, scoop-axis component) on the plot's horizontal axis.
        vertical: the same on the plot's vertical axis.
        colour_of_time: maps a time to the segment colour.

    Returns:
        None.
    """
    (h_tip, h_axis), (v_tip, v_axis) = horizontal, vertical
    for name, first, last in _phase_spans(traj):
        colour = _PHASE_COLOURS[name]
        ax.plot(h_tip[first : last + 1], v_tip[first : last + 1], color=colour, lw=1.5, label=name)
        ax.plot(h_tip[first], v_tip[first], "o", color=colour, ms=4)
    for i in np.unique(np.linspace(0, len(traj.t_s) - 1, _SCOOP_MARKS).astype(int)):
        heel = (h_tip[i] - _SCOOP_SEGMENT_M * h_axis[i], v_tip[i] - _SCOOP_SEGMENT_M * v_axis[i])
        colour = colour_of_time.to_rgba(traj.t_s[i])
        ax.plot([heel[0], h_tip[i]], [heel[1], v_tip[i]], color=colour, lw=2.0)
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, lw=0.3)


def plot_plan(traj: Trajectory, path: Path, title: str = "") -> None:
    """Figure of the plan: side view, top view and the angles over time.

    The side view is the vertical plane of the heading (run along ``theta_base`` from the start
    point, against z); the top view is world x-y. Short segments along the scoop axis (heel to
    tip, ending at the tip) show the orientation at about 40 instants, coloured by time, as in
    the paper's primitive illustration (Fig. 2); the tip path is coloured by phase and the first
    sample of each phase is marked. The bottom panel shows roll, pitch and yaw - theta_base over
    time with the phase starts as vertical lines. The format follows the suffix (PNG, PDF, ...).

    Args:
        traj: the planned trajectory.
        path: output image file.
        title: figure title.

    Returns:
        None.
    """
    xyz = traj.poses[:, :3, 3]
    axis = traj.poses[:, :3, 0]  # scoop x axis (heel to tip) in the world frame
    heading = float(traj.rpy_rad[-1, 2])  # theta_base: the swivel is back to 0 at the end
    along = np.array([math.cos(heading), math.sin(heading)])

    fig = Figure(figsize=(9.0, 9.0), layout="constrained")
    FigureCanvasAgg(fig)
    side, top, angles = fig.subplots(3, 1, height_ratios=(1.0, 1.2, 0.9))
    by_time = ScalarMappable(Normalize(0.0, traj.duration_s), matplotlib.colormaps["viridis"])

    run = (xyz[:, :2] - xyz[0, :2]) @ along
    _draw_view(side, traj, (run, axis[:, :2] @ along), (xyz[:, 2], axis[:, 2]), by_time)
    side.set(xlabel="run along the heading [m]", ylabel="z [m]", title="side view")
    side.legend(loc="upper left", fontsize="small", ncols=4)
    _draw_view(top, traj, (xyz[:, 0], axis[:, 0]), (xyz[:, 1], axis[:, 1]), by_time)
    top.set(xlabel="x [m]", ylabel="y [m]", title="top view")
    fig.colorbar(by_time, ax=[side, top], label="time [s]", shrink=0.8)

    for k, label in enumerate(("roll", "pitch", "yaw - heading")):
        values = traj.rpy_rad[:, k] - (heading if k == 2 else 0.0)
        angles.plot(traj.t_s, values, lw=1.2, label=label)
    marks = list(traj.phase_start_s.items())
    for (name, start), (_, following) in zip(marks, [*marks[1:], ("", math.inf)], strict=True):
        if following == start:
            continue  # a phase without duration (the drag at s = 1) shares the next one's line
        angles.axvline(start, color="0.5", lw=0.6, ls="--")
        angles.annotate(
            name,
            (start, 1.0),
            xycoords=("data", "axes fraction"),
            fontsize="x-small",
            rotation=90,
            va="top",
            ha="right",
        )
    angles.set(xlabel="t [s]", ylabel="angle [rad]", title="orientation")
    angles.legend(loc="lower left", fontsize="small", ncols=3)
    angles.grid(True, lw=0.3)
    if title:
        fig.suptitle(title)
    fig.savefig(Path(path), dpi=120)
