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


def _boundary_indices(traj: Trajectory) -> list[tuple[str, int]]:
    """(phase, first sample index) for every phase that has samples."""
    starts = np.flatnonzero(np.diff(traj.phase_index.astype(int), prepend=-1))
    return [(PHASES[int(traj.phase_index[i])], int(i)) for i in starts]


def plot_plan(traj: Trajectory, path: Path, title: str = "") -> None:
    """Figure of the plan: side view, top view and the angles over time.

    The side view is the vertical plane of the heading (run along ``theta_base`` from the start
    point, against z); the top view is world x-y. Short segments along the scoop axis (heel to
    tip, ending at the tip) show the orientation every ~1/40 of the plan, coloured by time, as in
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
    heading = float(traj.rpy_rad[-1, 2])  # theta_base: swivel is back to 0 at the end
    along = np.array([math.cos(heading), math.sin(heading)])
    run = (xyz[:, :2] - xyz[0, :2]) @ along
    axis_run = axis[:, :2] @ along

    fig = Figure(figsize=(9.0, 9.0), layout="constrained")
    FigureCanvasAgg(fig)
    side, top, angles = fig.subplots(3, 1, height_ratios=(1.0, 1.2, 0.9))
    marks = np.unique(np.linspace(0, len(traj.t_s) - 1, _SCOOP_MARKS).astype(int))
    norm = Normalize(0.0, traj.duration_s)
    cmap = matplotlib.colormaps["viridis"]
    boundaries = _boundary_indices(traj)
    for name, (ax, horiz, h_axis, vert, v_axis) in {
        "side": (side, run, axis_run, xyz[:, 2], axis[:, 2]),
        "top": (top, xyz[:, 0], axis[:, 0], xyz[:, 1], axis[:, 1]),
    }.items():
        for phase_name, first in boundaries:
            stop = next((i for p, i in boundaries if i > first), len(traj.t_s) - 1)
            ax.plot(
                horiz[first : stop + 1],
                vert[first : stop + 1],
                color=_PHASE_COLOURS[phase_name],
                lw=1.5,
                label=phase_name,
            )
            ax.plot(horiz[first], vert[first], "o", color=_PHASE_COLOURS[phase_name], ms=4)
        for i in marks:
            tip = np.array([horiz[i], vert[i]])
            heel = tip - _SCOOP_SEGMENT_M * np.array([h_axis[i], v_axis[i]])
            ax.plot([heel[0], tip[0]], [heel[1], tip[1]], color=cmap(norm(traj.t_s[i])), lw=2.0)
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, lw=0.3)
        if name == "side":
            ax.set_xlabel("run along the heading [m]")
            ax.set_ylabel("z [m]")
            ax.set_title("side view")
            ax.legend(loc="upper left", fontsize="small", ncols=4)
        else:
            ax.set_xlabel("x [m]")
            ax.set_ylabel("y [m]")
            ax.set_title("top view")
    fig.colorbar(ScalarMappable(norm, cmap), ax=[side, top], label="time [s]", shrink=0.8)

    for k, label in enumerate(("roll", "pitch", "yaw - heading")):
        values = traj.rpy_rad[:, k] - (heading if k == 2 else 0.0)
        angles.plot(traj.t_s, values, lw=1.2, label=label)
    for phase_name, start in traj.phase_start_s.items():
        angles.axvline(start, color="0.5", lw=0.6, ls="--")
        angles.annotate(
            phase_name,
            (start, 1.0),
            xycoords=("data", "axes fraction"),
            fontsize="x-small",
            rotation=90,
            va="top",
            ha="right",
        )
    angles.set_xlabel("t [s]")
    angles.set_ylabel("angle [rad]")
    angles.legend(loc="lower left", fontsize="small", ncols=3)
    angles.grid(True, lw=0.3)
    if title:
        fig.suptitle(title)
    fig.savefig(Path(path), dpi=120)
