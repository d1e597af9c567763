"""What every figure shares: saving as PNG and PDF, choosing scoops, reading their series.

Figures are drawn on :class:`matplotlib.figure.Figure` objects with the Agg canvas and never
through ``pyplot``, so the report changes no global matplotlib state.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.colors import LinearSegmentedColormap
from matplotlib.figure import Figure

from excavate.records import read_timeseries
from excavate.report.collect import Collection, Scoop
from excavate.report.errors import ReportError

FORMATS: tuple[str, ...] = ("png", "pdf")
DPI = 150
#: The paper's strobe tint: red at the start of a scoop, blue at its end.
RED_TO_BLUE = LinearSegmentedColormap.from_list("red_to_blue", ["#d62728", "#1f3fbf"])


def save_figure(fig: Figure, out_dir: Path, stem: str) -> list[Path]:
    """Write a figure as ``<stem>.png`` and ``<stem>.pdf``.

    Args:
        fig: the figure.
        out_dir: folder to write to (created when missing).
        stem: file name without extension.

    Returns:
        The paths written.
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for ext in FORMATS:
        path = out_dir / f"{stem}.{ext}"
        fig.savefig(path, dpi=DPI, bbox_inches="tight")
        paths.append(path)
    return paths


def scoop_stem(kind: str, scoop: Scoop) -> str:
    """File stem of a per-scoop figure, ``<kind>_<terrain>_<condition>_t<trial>``, with every
    character but letters, digits and ``._-`` replaced by ``_``."""
    r = scoop.record
    stem = f"{kind}_{r.terrain}_{r.condition}_t{r.trial:03d}"
    return "".join(ch if ch.isalnum() or ch in "._-" else "_" for ch in stem)


def select_scoops(collection: Collection, specs: list[str] | None) -> tuple[list[Scoop], list[str]]:
    """The scoops to draw.

    Args:
        collection: the merged runs.
        specs: ``condition/trial`` or ``terrain/condition/trial`` names; None for the default, the
            first scoop with a P-stop and the first without (failed scoops skipped).

    Returns:
        (scoops, notes): notes say when a default is unavailable or a name matched several runs
        (the first, in the order the runs were given, is drawn).

    Raises:
        ReportError: a name that is malformed or matches no scoop.
    """
    scoops = collection.scoops
    notes: list[str] = []
    if specs is None:
        chosen = []
        for want, what in ((True, "with"), (False, "without")):
            match = next((s for s in scoops if not s.failed and bool(s.record.pstop) == want), None)
            if match is None:
                notes.append(f"no scoop {what} a P-stop to draw")
            else:
                chosen.append(match)
        return chosen, notes
    chosen = []
    for spec in specs:
        matches = [s for s in scoops if _matches(s, spec)]
        if not matches:
            known = ", ".join(s.label for s in scoops[:8]) + (" ..." if len(scoops) > 8 else "")
            raise ReportError(f"no scoop {spec!r}; names look like condition/trial, e.g. {known}")
        if len(matches) > 1:
            notes.append(
                f"{spec!r} matches {len(matches)} scoops; drawing the one in {matches[0].run_dir} "
                "(prefix the terrain, terrain/condition/trial, to choose)"
            )
        chosen.append(matches[0])
    return chosen, notes


def _matches(scoop: Scoop, spec: str) -> bool:
    parts = spec.strip().split("/")
    if len(parts) not in (2, 3) or not parts[-1].strip().isdigit():
        raise ReportError(
            f"scoop name {spec!r}: expected condition/trial or terrain/condition/trial"
        )
    r = scoop.record
    if len(parts) == 3 and parts[0] != r.terrain:
        return False
    return parts[-2] == r.condition and int(parts[-1]) == r.trial


def timeseries(scoop: Scoop) -> dict[str, np.ndarray] | None:
    """A scoop's time series, or None when its CSV is missing or unreadable."""
    try:
        cols = read_timeseries(scoop.run_dir, scoop.record)
    except (OSError, ValueError, StopIteration, IndexError):
        return None
    return cols if cols.get("t_s") is not None and len(cols["t_s"]) else None


def sample_at(t: np.ndarray, time_s: float | None) -> int:
    """Index of the sample nearest ``time_s`` (the last sample when ``time_s`` is None)."""
    if time_s is None:
        return len(t) - 1
    return int(np.argmin(np.abs(t - time_s)))
