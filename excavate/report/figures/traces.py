"""Force and torque traces of one scoop with the P-stop limits and the phase boundaries."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from excavate.report.collect import Collection, Scoop
from excavate.report.figures.common import sample_at, save_figure, scoop_stem, timeseries

_AXES = (("force", "N", ("fx_n", "fy_n", "fz_n")), ("torque", "Nm", ("tx_nm", "ty_nm", "tz_nm")))
_COMPONENT_COLOURS = ("#1f77b4", "#2ca02c", "#9467bd")


def plot_traces(collection: Collection, scoop: Scoop, out_dir: Path) -> list[Path]:
    """Force and torque of a scoop against time: norm (black) and x/y/z components.

    The P-stop limits (the condition's ``limits``, else 60 N and 10 Nm) are dashed red lines on the
    norms, phase starts (``record.phase_start_s``) dotted grey lines, and a P-stop a red X.

    Args:
        collection: the merged runs (for the condition's limits).
        scoop: the scoop to draw.
        out_dir: folder for ``traces_<terrain>_<condition>_t<trial>.png/.pdf``.

    Returns:
        The files written; empty when the scoop has no readable time series.
    """
    cols = timeseries(scoop)
    if cols is None:
        return []
    r = scoop.record
    t = cols["t_s"]
    limits = collection.pstop_limits(scoop)
    fig = Figure(figsize=(8, 6), layout="constrained")
    axes = fig.subplots(2, 1, sharex=True)
    for ax, (name, unit, keys), limit in zip(axes, _AXES, limits, strict=True):
        comps = np.stack([cols[k] for k in keys], axis=1)
        norm = np.linalg.norm(comps, axis=1)
        for k, colour, comp in zip(keys, _COMPONENT_COLOURS, comps.T, strict=True):
            ax.plot(t, comp, color=colour, lw=0.8, alpha=0.8, label=k.split("_")[0])
        ax.plot(t, norm, color="black", lw=1.6, label=f"|{name}|")
        ax.axhline(limit, color="red", ls="--", lw=1.0, label=f"P-stop limit {limit:g} {unit}")
        for start in r.phase_start_s.values():
            ax.axvline(start, color="grey", ls=":", lw=0.9)
        if r.pstop:
            i = sample_at(t, r.pstop_time_s)
            ax.plot(t[i], norm[i], "x", color="red", ms=12, mew=2.5, label="P-stop")
        ax.set_ylabel(f"{name} ({unit})")
        ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
        ax.grid(alpha=0.3)
    for phase, start in r.phase_start_s.items():
        axes[0].annotate(
            phase,
            (start, 1.01),
            xycoords=("data", "axes fraction"),
            fontsize=7,
            color="grey",
            va="bottom",
        )
    axes[-1].set_xlabel("time (s)")
    outcome = (
        f"P-stop in {r.pstop_phase or '?'} at {t[sample_at(t, r.pstop_time_s)]:.2f} s"
        if r.pstop
        else "no P-stop"
    )
    fig.suptitle(
        f"{r.condition}, trial {r.trial}, on {r.terrain}: wrench on the tool about the tip, "
        f"world frame ({outcome})",
        fontsize=9,
    )
    return save_figure(fig, out_dir, scoop_stem("traces", scoop))
