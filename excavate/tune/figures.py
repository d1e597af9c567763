"""Figures of the tuners (matplotlib, Agg): the gain search and the primitive search."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 - the backend must be chosen first
import numpy as np  # noqa: E402
from matplotlib.ticker import NullFormatter  # noqa: E402

if TYPE_CHECKING:
    from excavate.tune.gains import GainSettings, GainTrial


def _log_x(ax: Any) -> None:  # noqa: ANN401
    ax.set_xscale("log")
    ax.xaxis.set_minor_formatter(NullFormatter())


def _mark(ax: Any, x: list[float], y: list[float], passed: list[bool]) -> None:  # noqa: ANN401
    ax.plot(x, y, "-", color="0.6", lw=1)
    for xi, yi, ok in zip(x, y, passed, strict=True):
        ax.plot(xi, yi, "o" if ok else "x", color="tab:green" if ok else "tab:red", ms=7)


def plot_gains(
    trials: list[GainTrial],
    settings: GainSettings,
    path: Path,
    trace: dict[str, np.ndarray] | None = None,
    trace_label: str = "",
) -> Path:
    """The gain search so far: depth reached vs stiffness, ringing vs damping, and optionally one
    scoop's tracking error after contact.

    Args:
        trials: the trials so far.
        settings: the criteria (drawn as lines).
        path: the PNG to write.
        trace: a scoop's time series for the third panel (None: two panels).
        trace_label: the third panel's title.

    Returns:
        ``path``.
    """
    panels = 3 if trace is not None else 2
    fig, axes = plt.subplots(1, panels, figsize=(4.6 * panels, 3.6), layout="tight")
    k = [t for t in trials if t.stage == "stiffness"]
    b = [t for t in trials if t.stage == "damping"]
    ax = axes[0]
    _mark(
        ax,
        [t.k_lin for t in k],
        [100 * t.depth_fraction_min for t in k],
        [t.passed for t in k],
    )
    for t in k:
        if t.pstops:
            ax.annotate(f"{t.pstops} P-stop", (t.k_lin, 100 * t.depth_fraction_min), fontsize=7)
    ax.axhline(100 * settings.depth_fraction, ls="--", color="k", lw=0.8)
    ax.set(xlabel="linear stiffness (N/m)", ylabel="depth reached, worst scoop (%)")
    if k:
        _log_x(ax)
    ax.set_title("stiffness (x: fails, o: passes)", fontsize=9)
    ax = axes[1]
    judged = [t for t in b if t.reversals_max is not None]
    _mark(
        ax,
        [t.b_lin for t in judged],
        [float(t.reversals_max or 0) for t in judged],
        [t.passed for t in judged],
    )
    ax.axhline(settings.max_reversals, ls="--", color="k", lw=0.8)
    ax.set(xlabel="linear damping (Ns/m)", ylabel="reversals after contact")
    if judged:
        _log_x(ax)
    ax.set_title("damping (at the kept stiffness)", fontsize=9)
    if trace is not None:
        _plot_trace(axes[2], trace, settings, trace_label)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def _plot_trace(ax: Any, ts: dict[str, np.ndarray], settings: GainSettings, label: str) -> None:  # noqa: ANN401
    t = ts["t_s"]
    for axis, color in (("x", "tab:blue"), ("y", "tab:orange"), ("z", "tab:green")):
        ax.plot(
            t, 1e3 * (ts[f"meas_{axis}_m"] - ts[f"plan_{axis}_m"]), color=color, lw=1, label=axis
        )
    force = np.linalg.norm(np.column_stack([ts["fx_n"], ts["fy_n"], ts["fz_n"]]), axis=1)
    hits = np.flatnonzero(force >= settings.ringing.contact_force_n)
    if len(hits):
        t_c = t[hits[0]]
        ax.axvspan(t_c, t_c + settings.ringing.window_s, color="0.9")
        ax.set_xlim(max(0.0, t_c - 0.2), t_c + 2 * settings.ringing.window_s)
    ax.set(xlabel="time (s)", ylabel="measured - planned (mm)")
    ax.set_title(f"{label}: first scoop (grey: window)", fontsize=9)
    ax.legend(fontsize=7)


def plot_search(rows: list[dict[str, Any]], path: Path, bound: float) -> Path:
    """The primitive search: volume per trial, best feasible so far, P-stop-bound violations.

    Args:
        rows: one dict per finished trial with ``number``, ``volume_cm3`` and ``feasible``.
        path: the PNG to write.
        bound: the P-stop-rate bound (for the legend).

    Returns:
        ``path``.
    """
    fig, ax = plt.subplots(figsize=(7, 3.8), layout="tight")
    ok = [r for r in rows if r["feasible"]]
    bad = [r for r in rows if not r["feasible"]]
    ax.plot(
        [r["number"] for r in ok],
        [r["volume_cm3"] for r in ok],
        "o",
        color="tab:blue",
        label="trial",
    )
    ax.plot(
        [r["number"] for r in bad],
        [r["volume_cm3"] for r in bad],
        "x",
        color="tab:red",
        ms=8,
        label=f"P-stop rate > {bound:.0%} (infeasible)",
    )
    best, xs, ys = -np.inf, [], []
    for r in sorted(rows, key=lambda r: r["number"]):
        if r["feasible"]:
            best = max(best, r["volume_cm3"])
        if np.isfinite(best):
            xs.append(r["number"])
            ys.append(best)
    ax.step(xs, ys, where="post", color="k", lw=1.2, label="best feasible so far")
    ax.set(xlabel="trial", ylabel="mean volume, P-stop = 0 (cm³)")
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
