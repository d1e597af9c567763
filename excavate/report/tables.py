"""The ablation table in five formats: rich (terminal), Markdown, LaTeX, CSV and JSON.

Markdown and LaTeX bold, and the rich table highlights, the best value per material of each of
volume mean, P-stop rate and completion, as the paper's Table does. CSV and JSON keep full
precision; the human formats round as the paper does (volume 0.1 cm³, rates 1 %).

When any scoop P-stopped, the human formats add a second table, where the P-stops come
(:mod:`excavate.report.stops`); JSON always holds it, CSV holds the ablation table alone.
"""

from __future__ import annotations

import csv
import io
import itertools
import json
import math
from typing import Any

from rich.console import Console, Group, RenderableType
from rich.table import Table
from rich.text import Text

from excavate.report.ablation import Cell
from excavate.report.formatting import interval, mean_pm_std, num, p_value
from excavate.report.model import Report
from excavate.report.stats import Interval, PValue
from excavate.report.stops import STOP_WHERE, StopTiming
from excavate.report.sweep import SWEEP_RULE, SweepPoint

HEADERS: tuple[str, ...] = (
    "Method",
    "Material",
    "n",
    "Volume (cm³)",
    "95% CI",
    "p volume",
    "P-stop rate (%)",
    "p P-stop",
    "Completion (%)",
    "Failed",
)

CSV_COLUMNS: tuple[str, ...] = (
    "method",
    "material",
    "volume_method",
    "n",
    "n_volume",
    "volume_cm3_mean",
    "volume_cm3_std",
    "volume_cm3_ci_low",
    "volume_cm3_ci_high",
    "pstops",
    "pstop_rate_pct",
    "completion_pct_mean",
    "baseline",
    "p_volume",
    "p_pstop",
    "best",
    "failed",
    "failed_reasons",
)


def cell_texts(cell: Cell) -> list[tuple[str, bool]]:
    """The human-readable columns of :data:`HEADERS` for a cell, each with its "best" flag."""
    return [
        (cell.method, False),
        (cell.material, False),
        (str(cell.n), False),
        (mean_pm_std(cell.volume_mean_cm3, cell.volume_std_cm3), "volume" in cell.best),
        (interval(cell.volume_ci), False),
        (p_value(cell.p_volume), False),
        (num(cell.pstop_rate_pct, 0), "pstop" in cell.best),
        (p_value(cell.p_pstop), False),
        (num(cell.completion_mean_pct, 0), "completion" in cell.best),
        (str(len(cell.failed)), False),
    ]


STOP_TITLE = "Where the P-stops come"


def _stop_columns(report: Report) -> tuple[str, ...]:
    """The phases of :data:`STOP_WHERE` to show: "unknown" only when a stop has no phase."""
    unknown = any(row.where["unknown"] for row in report.stops)
    return tuple(w for w in STOP_WHERE if w != "unknown" or unknown)


def stop_headers(report: Report) -> tuple[str, ...]:
    """The columns of the P-stop table."""
    return (
        "Method",
        "Material",
        "P-stops",
        *_stop_columns(report),
        "Median stop (s)",
        "Median completion of stopped (%)",
        "Median force at stop (N)",
    )


def stop_texts(row: StopTiming, report: Report) -> list[str]:
    """The human-readable columns of :func:`stop_headers` for a row."""
    return [
        row.method,
        row.material,
        f"{row.pstops}/{row.n}",
        *(str(row.where[w]) for w in _stop_columns(report)),
        num(row.time_median_s, 2),
        num(row.completion_median_pct, 0),
        num(row.force_median_n, 0),
    ]


def stop_caption() -> str:
    """What the P-stop table shows."""
    return (
        "P-stops by phase of the plan; the drag is split at its midpoint. Medians over the "
        "stopped scoops: stop time from the start of the plan, completion, force norm of the "
        "wrench at the stop. Failed scoops excluded."
    )


def _has_stops(report: Report) -> bool:
    return any(row.pstops for row in report.stops)


def caption(report: Report) -> str:
    """What the table shows: volume method and rule, baseline, interval and tests."""
    t = report.ablation
    return (
        f"Volume: {t.volume_method!r}, {t.volume_rule}; mean ± std (ddof=1). "
        f"95% CI: percentile bootstrap of the mean, {t.bootstrap_resamples} resamples, "
        f"seed {t.bootstrap_seed}. p: two-sided Mann-Whitney U (volume) and Fisher exact "
        f"(P-stop rate) against {t.baseline!r} on the same material. Failed scoops excluded. "
        "Best per material in bold."
    )


def _sections(report: Report) -> list[tuple[str, list[str]]]:
    return [
        ("Runs", report.status_lines()),
        ("Missing scoops", report.missing_lines()),
        ("Failed scoops (excluded from the statistics)", report.failed_lines()),
        ("Notes", report.all_notes),
        ("Figures", [str(p) for p in report.figures]),
    ]


# --------------------------------------------------------------------------- rich


def rich_renderable(report: Report) -> RenderableType:
    """The table and its sections for a rich console; the best values in bold green."""
    table = Table(title="Performance comparison of control methods", caption=caption(report))
    for h in HEADERS:
        table.add_column(h, justify="left" if h in ("Method", "Material") else "right")
    previous = None
    for cell in report.ablation.cells:
        texts = cell_texts(cell)
        if previous is not None and cell.method != previous:
            table.add_section()
        previous = cell.method
        table.add_row(*(Text(t, style="bold green" if best else "") for t, best in texts))
    parts: list[RenderableType] = [table]
    if _has_stops(report):
        stops = Table(title=STOP_TITLE, caption=stop_caption())
        for h in stop_headers(report):
            stops.add_column(h, justify="left" if h in ("Method", "Material") else "right")
        for row in report.stops:
            stops.add_row(*stop_texts(row, report))
        parts += [Text(""), stops]
    for title, lines in _sections(report):
        if lines:
            parts.append(Text(f"\n{title}:", style="bold"))
            parts += [Text(f"  {line}") for line in lines]
    return Group(*parts)


def rich_to_text(renderable: RenderableType, width: int = 160) -> str:
    """A rich renderable as plain text, without colour."""
    console = Console(width=width, record=True, file=io.StringIO(), color_system=None)
    console.print(renderable)
    return console.export_text()


def render_text(report: Report, width: int = 160) -> str:
    """The rich rendering as plain text (for ``--format table --out DIR``)."""
    return rich_to_text(rich_renderable(report), width)


# --------------------------------------------------------------------------- Markdown


def render_markdown(report: Report) -> str:
    """A GitHub-flavoured Markdown table, best values in ``**bold**``, then the sections."""
    lines = ["## Performance comparison of control methods", "", caption(report), ""]
    lines.append("| " + " | ".join(HEADERS) + " |")
    lines.append("|" + "|".join(":--" if i < 2 else "--:" for i in range(len(HEADERS))) + "|")
    for cell in report.ablation.cells:
        texts = [f"**{t}**" if best else t for t, best in cell_texts(cell)]
        lines.append("| " + " | ".join(texts) + " |")
    if _has_stops(report):
        headers = stop_headers(report)
        lines += ["", f"## {STOP_TITLE}", "", stop_caption(), ""]
        lines.append("| " + " | ".join(headers) + " |")
        lines.append("|" + "|".join(":--" if i < 2 else "--:" for i in range(len(headers))) + "|")
        lines += ["| " + " | ".join(stop_texts(row, report)) + " |" for row in report.stops]
    for title, items in _sections(report):
        if items:
            lines += ["", f"### {title}", ""] + [f"- {item}" for item in items]
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- LaTeX


_LATEX_ESCAPES = {
    "\\": r"\textbackslash{}",
    "&": r"\&",
    "%": r"\%",
    "$": r"\$",
    "#": r"\#",
    "_": r"\_",
    "{": r"\{",
    "}": r"\}",
    "~": r"\textasciitilde{}",
    "^": r"\textasciicircum{}",
    "±": r"$\pm$",
    "³": r"$^3$",
    "–": "--",
    "<": r"$<$",
}


def latex_escape(text: str) -> str:
    """``text`` with LaTeX's special characters escaped."""
    return "".join(_LATEX_ESCAPES.get(ch, ch) for ch in text)


def _latex_cell(text: str, best: bool) -> str:
    body = latex_escape(text)
    return rf"\textbf{{{body}}}" if best else body


def _stacked(*lines: str) -> str:
    return r"\begin{tabular}[c]{@{}c@{}}" + r"\\ ".join(lines) + r"\end{tabular}"


def render_latex(report: Report) -> str:
    """A booktabs table with one ``\\multirow`` block per method, like the paper's Table.

    Needs ``\\usepackage{booktabs}`` and ``\\usepackage{multirow}``; the sections follow as
    LaTeX comments.
    """
    header = [
        "Method",
        "Material",
        "$n$",
        _stacked("Volume", "(cm$^3$)"),
        _stacked("95\\% CI", "(cm$^3$)"),
        _stacked("$p$", "volume"),
        _stacked("P-stop", "rate (\\%)"),
        _stacked("$p$", "P-stop"),
        _stacked("Completion", "\\%"),
        "Failed",
    ]
    out = [
        "% requires \\usepackage{booktabs} and \\usepackage{multirow}",
        r"\begin{table}[tbp]",
        r"    \centering",
        f"    \\caption{{{latex_escape(caption(report))}}}",
        r"    \label{tab:performance_comparison}",
        r"    \small",
        r"    \begin{tabular}{@{}llcccccccc@{}}",
        r"        \toprule",
        "        " + " & ".join(header) + r" \\",
    ]
    for method, group in itertools.groupby(report.ablation.cells, key=lambda c: c.method):
        block = list(group)
        out.append(r"        \midrule")
        for k, cell in enumerate(block):
            texts = [_latex_cell(t, b) for t, b in cell_texts(cell)[1:]]
            first = rf"\multirow{{{len(block)}}}{{*}}{{{latex_escape(method)}}}" if k == 0 else ""
            out.append(f"        {first} & " + " & ".join(texts) + r" \\")
    out += [r"        \bottomrule", r"    \end{tabular}", r"\end{table}"]
    if _has_stops(report):
        out += _latex_stops(report)
    for title, items in _sections(report):
        if items:
            out += ["%", f"% {title}:"] + [f"%   {item}" for item in items]
    return "\n".join(out) + "\n"


def _latex_stops(report: Report) -> list[str]:
    headers = [latex_escape(h) for h in stop_headers(report)]
    out = [
        r"\begin{table}[tbp]",
        r"    \centering",
        f"    \\caption{{{latex_escape(STOP_TITLE + '. ' + stop_caption())}}}",
        r"    \label{tab:pstop_timing}",
        r"    \small",
        r"    \begin{tabular}{@{}ll" + "c" * (len(headers) - 2) + "@{}}",
        r"        \toprule",
        "        " + " & ".join(headers) + r" \\",
        r"        \midrule",
    ]
    out += [
        "        " + " & ".join(latex_escape(t) for t in stop_texts(row, report)) + r" \\"
        for row in report.stops
    ]
    return out + [r"        \bottomrule", r"    \end{tabular}", r"\end{table}"]


# --------------------------------------------------------------------------- CSV and JSON


def _number(x: float) -> float | None:
    return x if isinstance(x, int | float) and math.isfinite(x) else None


def _p(p: PValue | None) -> float | None:
    return None if p is None else _number(p.p)


def cell_dict(cell: Cell, volume_method: str) -> dict[str, Any]:
    """A cell's numbers at full precision (NaN as None), keys of :data:`CSV_COLUMNS`."""
    ci: Interval = cell.volume_ci
    return {
        "method": cell.method,
        "material": cell.material,
        "volume_method": volume_method,
        "n": cell.n,
        "n_volume": cell.n_volume,
        "volume_cm3_mean": _number(cell.volume_mean_cm3),
        "volume_cm3_std": _number(cell.volume_std_cm3),
        "volume_cm3_ci_low": _number(ci.low),
        "volume_cm3_ci_high": _number(ci.high),
        "pstops": cell.pstops,
        "pstop_rate_pct": _number(cell.pstop_rate_pct),
        "completion_pct_mean": _number(cell.completion_mean_pct),
        "baseline": cell.is_baseline,
        "p_volume": _p(cell.p_volume),
        "p_pstop": _p(cell.p_pstop),
        "best": sorted(cell.best),
        "failed": len(cell.failed),
        "failed_reasons": [f"{s.label}: {s.record.failure_reason}" for s in cell.failed],
    }


def render_csv(report: Report) -> str:
    """One row per cell with :data:`CSV_COLUMNS`; empty fields for undefined numbers, lists
    joined with ``; ``."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=CSV_COLUMNS, lineterminator="\n")
    w.writeheader()
    for cell in report.ablation.cells:
        row = cell_dict(cell, report.ablation.volume_method)
        row["best"] = "; ".join(row["best"])
        row["failed_reasons"] = "; ".join(row["failed_reasons"])
        w.writerow(
            {
                k: ("" if v is None else repr(v) if isinstance(v, float) else v)
                for k, v in row.items()
            }
        )
    return buf.getvalue()


def report_dict(report: Report) -> dict[str, Any]:
    """Everything the report knows as plain data (the JSON format)."""
    t = report.ablation
    return {
        "ablation": {
            "volume_method": t.volume_method,
            "volume_rule": t.volume_rule,
            "baseline": t.baseline,
            "confidence": t.confidence,
            "bootstrap": {
                "method": "percentile",
                "resamples": t.bootstrap_resamples,
                "seed": t.bootstrap_seed,
            },
            "tests": {"volume": "mannwhitneyu two-sided", "pstop": "fisher_exact two-sided"},
            "rows": [cell_dict(c, t.volume_method) for c in t.cells],
        },
        "pstop_timing": {
            "where": list(STOP_WHERE),
            "drag_split": "midpoint of the drag, from each scoop's phase_start_s",
            "rows": [_stop_dict(row) for row in report.stops],
        },
        "sweep": {
            "volume_method": t.volume_method,
            "volume_rule": SWEEP_RULE,
            "points": [_sweep_dict(p) for p in report.sweep],
        },
        "runs": [
            {
                "path": str(r.path),
                "status": r.status,
                "conditions": [
                    {
                        "condition": c.condition,
                        "expected": c.expected,
                        "recorded": c.recorded,
                        "missing": c.missing,
                    }
                    for c in r.completeness()
                ],
            }
            for r in report.collection.runs
        ],
        "complete": report.complete,
        "failed": report.failed_lines(),
        "missing": report.missing_lines(),
        "notes": report.all_notes,
        "figures": [str(p) for p in report.figures],
    }


def _stop_dict(row: StopTiming) -> dict[str, Any]:
    return {
        "method": row.method,
        "material": row.material,
        "n": row.n,
        "pstops": row.pstops,
        "where": dict(row.where),
        "time_median_s": _number(row.time_median_s),
        "completion_median_pct": _number(row.completion_median_pct),
        "force_median_n": _number(row.force_median_n),
    }


def _sweep_dict(p: SweepPoint) -> dict[str, Any]:
    return {
        "parameter": p.parameter,
        "terrain": p.terrain,
        "value": p.value,
        "others": dict(p.others),
        "n": p.n,
        "pstops": p.pstops,
        "volume_cm3_mean": _number(p.volume_mean_cm3),
        "volume_cm3_std": _number(p.volume_std_cm3),
        "volume_cm3_ci_low": _number(p.volume_ci.low),
        "volume_cm3_ci_high": _number(p.volume_ci.high),
    }


def render_json(report: Report) -> str:
    """:func:`report_dict` as indented JSON."""
    return json.dumps(report_dict(report), indent=2, ensure_ascii=False) + "\n"
