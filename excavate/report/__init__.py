"""Reports of one or more runs: the paper's ablation table with statistics, and figures.

The CLI calls :func:`build_report`; the steps are public for scripts and tests::

    report = assemble(run_dirs, volume_method="held_bulk", baseline=None)
    report.figures += make_figures(report, out_dir / "figures")
    text = render(report, "md")

Every refusal is a :class:`ReportError` with a message for the user (the CLI exits 2).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from rich.console import Console

from excavate.report.ablation import AblationTable, Cell, build_ablation
from excavate.report.collect import Collection, load_runs
from excavate.report.errors import ReportError
from excavate.report.figures import plot_strobe, plot_sweep, plot_traces, select_scoops
from excavate.report.figures.sweep import ERROR_BARS
from excavate.report.model import Report
from excavate.report.reference import Comparison, attach, compare, load_reference, renderable
from excavate.report.stops import StopTiming, build_stop_timing
from excavate.report.sweep import build_sweep
from excavate.report.tables import (
    render_csv,
    render_json,
    render_latex,
    render_markdown,
    render_text,
    rich_renderable,
)

__all__ = [
    "ERROR_BARS",
    "FORMATS",
    "AblationTable",
    "Cell",
    "Collection",
    "Comparison",
    "Report",
    "ReportError",
    "ReportResult",
    "StopTiming",
    "assemble",
    "build_report",
    "make_figures",
    "render",
]

_RENDERERS: dict[str, tuple[Callable[[Report], str], str]] = {
    "table": (render_text, "txt"),
    "md": (render_markdown, "md"),
    "latex": (render_latex, "tex"),
    "csv": (render_csv, "csv"),
    "json": (render_json, "json"),
}
#: Output formats, as ``--format`` takes them.
FORMATS: tuple[str, ...] = tuple(_RENDERERS)


@dataclass
class ReportResult:
    """What :func:`build_report` produced.

    Attributes:
        report: the data behind every format.
        text: the table rendered in the requested format.
        files: the table file (with ``out_dir``) and the figures written.
        complete: every run completed and no planned scoop missing.
        comparison: the report against the reference table (with ``reference``), else None.
    """

    report: Report
    text: str
    files: list[Path] = field(default_factory=list)
    complete: bool = True
    comparison: Comparison | None = None

    @property
    def notes(self) -> list[str]:
        """Every note of the report (merge, cells, figures)."""
        return self.report.all_notes


def assemble(
    run_dirs: list[Path], volume_method: str = "held_bulk", baseline: str | None = None
) -> Report:
    """Load and merge runs and compute the ablation table, the sweep points and where the
    P-stops come.

    Args:
        run_dirs: run folders.
        volume_method: key of ``record.volume_cm3`` to report.
        baseline: method to test the others against; default the first in config order.

    Returns:
        The report without figures.

    Raises:
        ReportError: unreadable or conflicting runs, no scoops, unknown baseline or volume method.
    """
    collection = load_runs([Path(p) for p in run_dirs])
    table = build_ablation(collection, volume_method, baseline)
    return Report(
        collection,
        table,
        build_sweep(collection, volume_method),
        stops=build_stop_timing(collection, table),
    )


def make_figures(
    report: Report,
    out_dir: Path,
    scoops: list[str] | None = None,
    error_bars: str = "std",
) -> list[Path]:
    """Write the sweep figure (when any scoop has a grid point) and, for each chosen scoop, its
    force/torque traces and its strobe picture, each as PNG and PDF.

    Args:
        report: from :func:`assemble`; notes on skipped figures are added to it.
        out_dir: folder for the figures.
        scoops: ``condition/trial`` (or ``terrain/condition/trial``) names; None for the first
            scoop with a P-stop and the first without.
        error_bars: ``std`` or ``ci`` on the sweep figure.

    Returns:
        The files written.

    Raises:
        ReportError: a scoop name that matches no scoop, or unknown error bars.
    """
    if error_bars not in ERROR_BARS:
        raise ReportError(
            f"unknown error bars {error_bars!r}; choose one of {', '.join(ERROR_BARS)}"
        )
    out_dir = Path(out_dir)
    files = plot_sweep(report.sweep, out_dir, error_bars)
    if not report.sweep:
        report.notes.append("no scoop has a grid point: no sweep figure")
    chosen, notes = select_scoops(report.collection, scoops)
    report.notes.extend(notes)
    for scoop in chosen:
        drawn = plot_traces(report.collection, scoop, out_dir)
        drawn += plot_strobe(report.collection, scoop, out_dir) if drawn else []
        if not drawn:
            report.notes.append(f"{scoop.label} ({scoop.run_dir}): no readable time series to draw")
        files += drawn
    return files


def render(report: Report, fmt: str, reference: Path | None = None) -> str:
    """The report's table in a format of :data:`FORMATS` (``table`` gives plain text).

    Args:
        report: from :func:`assemble`.
        fmt: one of :data:`FORMATS`.
        reference: a reference table file (``configs/reference/paper_table.yaml``) to set the
            table beside, with rank correlations and the bar; None for the table alone.

    Returns:
        The text.

    Raises:
        ReportError: an unknown format or a bad reference file.
    """
    if fmt not in _RENDERERS:
        raise ReportError(f"unknown format {fmt!r}; choose one of {', '.join(FORMATS)}")
    if reference is None:
        return _RENDERERS[fmt][0](report)
    return _render(report, fmt, compare(report.ablation, load_reference(reference)))


def _render(report: Report, fmt: str, comparison: Comparison | None) -> str:
    text = _RENDERERS[fmt][0](report)
    return text if comparison is None else attach(text, fmt, comparison)


def build_report(
    run_dirs: list[Path],
    fmt: str = "table",
    out_dir: Path | None = None,
    baseline: str | None = None,
    figures: bool = True,
    scoops_for_traces: list[str] | None = None,
    console: Console | None = None,
    volume_method: str = "held_bulk",
    error_bars: str = "std",
    reference: Path | None = None,
) -> ReportResult:
    """Build, write and show a report: what ``excavate report`` does.

    Args:
        run_dirs: run folders to merge.
        fmt: one of :data:`FORMATS`.
        out_dir: where to write ``report.<ext>`` and ``figures/``; None writes no table file and
            puts the figures in ``<first run>/report/figures``.
        baseline: method to test against; default the first in config order.
        figures: draw the figures.
        scoops_for_traces: scoops for the trace and strobe figures (see :func:`make_figures`).
        console: where to show the result; None shows nothing. ``table`` prints the rich table;
            other formats print their text when ``out_dir`` is None, else the written paths.
        volume_method: key of ``record.volume_cm3`` to report.
        error_bars: ``std`` or ``ci`` on the sweep figure.
        reference: a reference table file to set the table beside (see :func:`render`); read
            before anything else, so a bad file stops the report early.

    Returns:
        The result; ``complete`` is False for a run still going, interrupted or with gaps.

    Raises:
        ReportError: anything the report refuses (the CLI exits 2).
    """
    if fmt not in _RENDERERS:
        raise ReportError(f"unknown format {fmt!r}; choose one of {', '.join(FORMATS)}")
    paper = load_reference(reference) if reference is not None else None
    report = assemble(run_dirs, volume_method, baseline)
    comparison = compare(report.ablation, paper) if paper is not None else None
    files: list[Path] = []
    if figures:
        fig_dir = (Path(out_dir) if out_dir else Path(run_dirs[0]) / "report") / "figures"
        report.figures = make_figures(report, fig_dir, scoops_for_traces, error_bars)
        files += report.figures
    text = _render(report, fmt, comparison)
    if out_dir is not None:
        path = Path(out_dir) / f"report.{_RENDERERS[fmt][1]}"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
        files.insert(0, path)
    if console is not None:
        _show(console, report, fmt, text, files if out_dir is not None else [], comparison)
    return ReportResult(report, text, files, report.complete, comparison)


def _show(
    console: Console,
    report: Report,
    fmt: str,
    text: str,
    written: list[Path],
    comparison: Comparison | None,
) -> None:
    if fmt == "table":
        console.print(rich_renderable(report))
        if comparison is not None:
            console.print(renderable(comparison))
    elif not written:
        console.print(text, markup=False, highlight=False, emoji=False, soft_wrap=True, end="")
    for path in written:
        console.print(f"wrote {path}", markup=False, highlight=False)
