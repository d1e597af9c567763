"""A strobe picture of one scoop's motion: side view along the heading, tinted red to blue.

Drawn from the records only: the measured tip poses (``meas_*``) place a simple scoop outline at
regular intervals, the planned poses (``plan_*``) give the orange curve, and a P-stop is a red X.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.patches import Polygon

from excavate.config.types import parse_angle_expression
from excavate.geometry import pose_from_xyz_rotvec
from excavate.report.collect import Collection, Scoop
from excavate.report.figures.common import (
    RED_TO_BLUE,
    sample_at,
    save_figure,
    scoop_stem,
    timeseries,
)

SCOOP_LENGTH_M = 0.10
SCOOP_DEPTH_M = 0.04
FRAMES = 12
_POSE = ("x_m", "y_m", "z_m", "rx_rad", "ry_rad", "rz_rad")


def scoop_outline(length_m: float = SCOOP_LENGTH_M, depth_m: float = SCOOP_DEPTH_M) -> np.ndarray:
    """The scoop's side plate in the scoop frame (tip at the origin, x heel to tip, z = x × y):
    a wedge from the tip back along the floor to the heel and up the back wall.

    Returns:
        (3, 3) vertices, one a row.
    """
    return np.array([[0.0, 0.0, 0.0], [-length_m, 0.0, 0.0], [-length_m, 0.0, depth_m]])


def poses(cols: dict[str, np.ndarray], prefix: str) -> np.ndarray:
    """(N, 6) poses [x, y, z, rx, ry, rz] from the columns ``<prefix>_x_m`` to ``_rz_rad``."""
    return np.stack([cols[f"{prefix}_{a}"] for a in _POSE], axis=1)


def heading(collection: Collection, scoop: Scoop, plan: np.ndarray) -> float:
    """The scoop's heading θ_base: the config's ``scoop.heading_rad``, else the direction of the
    planned path's largest horizontal excursion from its start."""
    raw = (collection.condition_config(scoop).get("scoop") or {}).get("heading_rad")
    if isinstance(raw, int | float):
        return float(raw)
    if isinstance(raw, str):
        return parse_angle_expression(raw)
    d = plan[:, :2] - plan[0, :2]
    far = int(np.argmax(np.linalg.norm(d, axis=1)))
    return math.atan2(d[far, 1], d[far, 0])


def plot_strobe(
    collection: Collection, scoop: Scoop, out_dir: Path, frames: int = FRAMES
) -> list[Path]:
    """Draw the strobe picture of a scoop.

    Args:
        collection: the merged runs (for the heading and the surface height).
        scoop: the scoop to draw.
        out_dir: folder for ``strobe_<terrain>_<condition>_t<trial>.png/.pdf``.
        frames: scoop outlines drawn, evenly spaced in time from the first to the last sample.

    Returns:
        The files written; empty when the scoop has no readable time series.
    """
    cols = timeseries(scoop)
    if cols is None:
        return []
    r = scoop.record
    t = cols["t_s"]
    plan, meas = poses(cols, "plan"), poses(cols, "meas")
    theta = heading(collection, scoop, plan)
    along = np.array([math.cos(theta), math.sin(theta), 0.0])
    origin = plan[0, :3]

    def side(points: np.ndarray) -> np.ndarray:
        return np.stack([(points - origin) @ along, points[:, 2]], axis=1)

    fig = Figure(figsize=(8, 4.5), layout="constrained")
    ax = fig.subplots()
    span = max(t[-1] - t[0], 1e-9)
    outline = scoop_outline()
    for i in np.unique(np.linspace(0, len(t) - 1, max(frames, 2)).round().astype(int)):
        T = pose_from_xyz_rotvec(meas[i])
        world = outline @ T[:3, :3].T + T[:3, 3]
        colour = RED_TO_BLUE((t[i] - t[0]) / span)
        ax.add_patch(Polygon(side(world), closed=True, fc=colour, ec=colour, alpha=0.35, lw=1.2))
    tip = side(meas[:, :3])
    segments = np.stack([tip[:-1], tip[1:]], axis=1)
    path = LineCollection(segments, cmap=RED_TO_BLUE, lw=2.0, label="measured tip path")
    path.set_array((t[:-1] - t[0]) / span)
    ax.add_collection(path)
    ax.plot(*side(plan[:, :3]).T, color="orange", lw=2.0, label="planned trajectory")
    surface = (collection.condition_config(scoop).get("scoop") or {}).get("surface_z_m")
    if isinstance(surface, int | float):
        ax.axhline(float(surface), color="saddlebrown", ls="--", lw=0.8, label="terrain surface")
    if r.pstop:
        i = sample_at(t, r.pstop_time_s)
        ax.plot(*tip[i], "x", color="red", ms=16, mew=3.5, label="P-stop", zorder=5)
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.set_xlabel(
        f"distance along the heading ({math.degrees(theta):.0f}°) from the plan's start (m)"
    )
    ax.set_ylabel("height z (m)")
    ax.legend(fontsize=7, loc="best")
    ax.grid(alpha=0.3)
    colourbar = fig.colorbar(path, ax=ax, shrink=0.8)
    colourbar.set_label("fraction of the scoop's time")
    outcome = "P-stop" if r.pstop else f"{r.completion_pct:.0f}% complete"
    fig.suptitle(
        f"{r.condition}, trial {r.trial}, on {r.terrain}: side view, {outcome}", fontsize=9
    )
    return save_figure(fig, out_dir, scoop_stem("strobe", scoop))
