"""Rich summary tables of the tuners."""

from __future__ import annotations

from typing import Any

from rich.table import Table

from excavate.tune.gains import GainsResult


def gains_table(result: GainsResult) -> Table:
    """Every gain trial: gains, scoops, P-stops, worst depth, ringing, and whether it passed.

    Args:
        result: the tuner's outcome.

    Returns:
        The table (the kept trials in bold).
    """
    table = Table(title=f"tune gains on {result.terrain} (condition {result.condition})")
    for col in (
        "stage",
        "#",
        "K lin (N/m)",
        "K rot (Nm/rad)",
        "B lin (Ns/m)",
        "B rot (Nms/rad)",
        "scoops",
        "P-stops",
        "depth (worst %)",
        "reversals",
        "ringing (mm)",
        "pass",
    ):
        table.add_column(col, justify="left" if col in ("stage", "pass") else "right")
    kept = {id(result.stiffness), id(result.damping)}
    for t in result.trials:
        table.add_row(
            t.stage,
            str(t.index),
            f"{t.k_lin:.4g}",
            f"{t.k_rot:.4g}",
            f"{t.b_lin:.4g}",
            f"{t.b_rot:.4g}",
            f"{t.scoops}" + (f" (+{t.failed} failed)" if t.failed else ""),
            str(t.pstops),
            f"{100 * t.depth_fraction_min:.1f}",
            "no contact" if t.reversals_max is None else str(t.reversals_max),
            f"{t.ringing_mm_max:.2f}",
            "[green]yes[/]" if t.passed else "no",
            style="bold" if id(t) in kept else None,
        )
    return table


def pilot_table(rows: list[dict[str, Any]]) -> Table:
    """The pilot's figures per terrain."""
    table = Table(title="pilot per terrain (PDS, impedance at the config's gains)")
    for col in (
        "terrain",
        "condition",
        "scoops",
        "P-stop rate",
        "depth (mean %)",
        "size x friction",
    ):
        table.add_column(col, justify="left" if col in ("terrain", "condition") else "right")
    for r in rows:
        table.add_row(
            r["terrain"],
            r["condition"],
            str(r["scoops"]),
            f"{100 * r['pstop_rate']:.0f}%",
            f"{100 * r['depth_fraction_mean']:.1f}",
            f"{r['grain_size_x_friction']:.4f}",
        )
    return table


#: Column labels of the searched fields (the paper's symbols).
_SHORT = {
    "swivel_amplitude_rad": "A_sw (rad)",
    "swivel_frequency_hz": "f_sw (Hz)",
    "twist_amplitude_rad": "A_tw (rad)",
    "twist_frequency_hz": "f_tw (Hz)",
    "dive_curve": "s",
}


def search_table(
    rows: list[dict[str, Any]], best: dict[str, Any] | None, names: list[str], limit: int = 15
) -> Table:
    """The primitive search's trials, best volume first (at most ``limit`` rows).

    Args:
        rows: finished trials (see :func:`excavate.tune.primitives.tune_primitives`).
        best: the best feasible row (printed in bold).
        names: the searched fields, in column order.
        limit: rows shown; the rest are in ``trials.csv``.

    Returns:
        The table.
    """
    shown = sorted(rows, key=lambda r: -r["volume_cm3"])[:limit]
    more = f" ({len(rows) - limit} more in trials.csv)" if len(rows) > limit else ""
    table = Table(
        title=f"tune primitives: {len(rows)} trials{more} (ok: within the P-stop bound)",
        collapse_padding=True,
    )
    headers = ["trial", *(_SHORT.get(n, n) for n in names)]
    for col in (*headers, "vol (cm³)", "P-stop", "scoops", "ok"):
        table.add_column(col, justify="right")
    for r in shown:
        table.add_row(
            str(r["number"]),
            *(f"{r[n]:.3g}" for n in names),
            f"{r['volume_cm3']:.1f}",
            f"{100 * r['pstop_rate']:.0f}%",
            str(r["scoops"]) + (f" (+{r['failed']} failed)" if r["failed"] else ""),
            "yes" if r["feasible"] else "[red]no[/]",
            style="bold green" if best is not None and r["number"] == best["number"] else None,
        )
    return table
