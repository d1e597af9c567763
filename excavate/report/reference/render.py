"""The comparison in the report's five formats, and :func:`attach` to add it to a rendered report."""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Callable
from typing import Any

from rich.console import Group, RenderableType
from rich.table import Table
from rich.text import Text

from excavate.report.formatting import DASH, mean_pm_std, num
from excavate.report.reference.bar import Check
from excavate.report.reference.compare import NORM_RULE, SPREAD_RULE, Comparison, Row
from excavate.report.stats import is_finite
from excavate.report.tables import latex_escape, rich_to_text

HEADERS: tuple[str, ...] = (
    "Method",
    "Material",
    "n sim/paper",
    "Volume sim (cm³)",
    "Volume paper (cm³)",
    "Vol./best sim",
    "Vol./best paper",
    "P-stop sim (%)",
    "P-stop paper (%) [95%]",
    "Completion sim (%)",
    "Completion paper (%)",
    "Beyond paper's spread",
)

CSV_COLUMNS: tuple[str, ...] = (
    "method",
    "material",
    "sim_n",
    "paper_n",
    "sim_volume_cm3_mean",
    "sim_volume_cm3_std",
    "paper_volume_cm3_mean",
    "paper_volume_cm3_std",
    "sim_volume_norm",
    "paper_volume_norm",
    "sim_pstop_rate_pct",
    "paper_pstop_rate_pct",
    "paper_pstop_low_pct",
    "paper_pstop_high_pct",
    "sim_completion_pct",
    "paper_completion_pct",
    "volume_beyond_spread",
    "pstop_beyond_spread",
)

CHECK_COLUMNS: tuple[str, ...] = ("group", "claim", "status", "detail")


def caption(comparison: Comparison) -> str:
    """What the side-by-side shows and how its columns are defined."""
    return (
        f"Simulation: {comparison.volume_method!r} volume, {comparison.volume_rule}. "
        f'Paper: Table "{comparison.source.table}" ({comparison.source.file}). '
        f"{NORM_RULE}. {SPREAD_RULE}."
    )


def row_texts(row: Row) -> list[str]:
    """The human-readable columns of :data:`HEADERS` for a row (a dash where a side is missing)."""
    s, p = row.sim, row.paper
    interval = (
        f" [{row.pstop_interval_pct[0]:.0f}, {row.pstop_interval_pct[1]:.0f}]"
        if row.pstop_interval_pct
        else ""
    )
    beyond = [n for n, b in (("volume", row.volume_beyond), ("P-stop", row.pstop_beyond)) if b]
    return [
        row.method,
        row.material,
        f"{s.n if s else DASH}/{p.n if p else DASH}",
        mean_pm_std(s.volume_mean_cm3, s.volume_std_cm3) if s else DASH,
        mean_pm_std(p.volume_mean_cm3, p.volume_std_cm3) if p else DASH,
        num(row.volume_norm_sim, 2),
        num(row.volume_norm_paper, 2),
        num(s.pstop_rate_pct, 0) if s else DASH,
        (num(p.pstop_rate_pct, 0) + interval) if p else DASH,
        num(s.completion_pct, 0) if s else DASH,
        num(p.completion_pct, 0) if p else DASH,
        (", ".join(beyond) or "none") if row.paired else DASH,
    ]


def _sections(comparison: Comparison) -> list[tuple[str, list[str]]]:
    return [
        ("Rank correlation (Spearman, simulation vs paper)", comparison.correlation_lines()),
        ("Differences beyond the paper's spread", comparison.difference_lines()),
        ("Paper cells missing from the runs", comparison.missing_lines()),
        ("Run cells the paper does not have", comparison.runs_only_lines()),
    ]


def _check_line(check: Check) -> str:
    return f"{check.status:<4}  {check.group}: {check.claim}: {check.detail}"


def renderable(comparison: Comparison) -> RenderableType:
    """The side-by-side table, its sections and the bar for a rich console."""
    table = Table(title="Against the paper", caption=caption(comparison))
    for h in HEADERS:
        table.add_column(h, justify="left" if h in ("Method", "Material") else "right")
    previous = None
    for row in comparison.rows:
        if previous is not None and row.method != previous:
            table.add_section()
        previous = row.method
        table.add_row(*row_texts(row))
    parts: list[RenderableType] = [table]
    for title, lines in _sections(comparison):
        if lines:
            parts.append(Text(f"\n{title}:", style="bold"))
            parts += [Text(f"  {line}") for line in lines]
    parts.append(Text(f"\nThe bar ({comparison.bar_summary()}):", style="bold"))
    style = {"PASS": "green", "FAIL": "bold red", "N/A": "yellow"}
    parts += [Text(f"  {_check_line(c)}", style=style[c.status]) for c in comparison.checks]
    return Group(*parts)


def render_text(comparison: Comparison, width: int = 160) -> str:
    """The rich rendering as plain text."""
    return rich_to_text(renderable(comparison), width)


def render_markdown(comparison: Comparison) -> str:
    """A Markdown section: the table, the lists and the bar as a task list."""
    lines = ["## Against the paper", "", caption(comparison), ""]
    lines.append("| " + " | ".join(HEADERS) + " |")
    lines.append("|" + "|".join(":--" if i < 2 else "--:" for i in range(len(HEADERS))) + "|")
    lines += ["| " + " | ".join(row_texts(r)) + " |" for r in comparison.rows]
    for title, items in _sections(comparison):
        if items:
            lines += ["", f"### {title}", ""] + [f"- {item}" for item in items]
    lines += ["", f"### The bar ({comparison.bar_summary()})", ""]
    lines += [f"- [{'x' if c.passed else ' '}] {_check_line(c)}" for c in comparison.checks]
    return "\n".join(lines) + "\n"


_LATEX_MATH = {"≥": r"$\geq$", "≤": r"$\leq$", "×": r"$\times$", "ρ": r"$\rho$"}


def _tex(text: str) -> str:
    return "".join(_LATEX_MATH.get(ch) or latex_escape(ch) for ch in text)


def render_latex(comparison: Comparison) -> str:
    """Two booktabs tables (side by side, full width, and the bar); the lists follow as comments.

    Needs ``\\usepackage{booktabs}``.
    """
    out = [
        r"\begin{table*}[tbp]",
        r"    \centering",
        f"    \\caption{{Against the paper. {_tex(caption(comparison))}}}",
        r"    \label{tab:against_paper}",
        r"    \scriptsize",
        r"    \begin{tabular}{@{}ll" + "c" * (len(HEADERS) - 2) + "@{}}",
        r"        \toprule",
        "        " + " & ".join(_tex(h) for h in HEADERS) + r" \\",
        r"        \midrule",
    ]
    out += ["        " + " & ".join(map(_tex, row_texts(r))) + r" \\" for r in comparison.rows]
    out += [r"        \bottomrule", r"    \end{tabular}", r"\end{table*}", ""]
    out += [
        r"\begin{table}[tbp]",
        r"    \centering",
        f"    \\caption{{The bar: {_tex(comparison.bar_summary())}}}",
        r"    \label{tab:against_paper_bar}",
        r"    \small",
        r"    \begin{tabular}{@{}lllr@{}}",
        r"        \toprule",
        r"        Terrain & Claim & Numbers & Result \\",
        r"        \midrule",
    ]
    out += [
        "        " + " & ".join(_tex(t) for t in (c.group, c.claim, c.detail, c.status)) + r" \\"
        for c in comparison.checks
    ]
    out += [r"        \bottomrule", r"    \end{tabular}", r"\end{table}"]
    for title, items in _sections(comparison):
        if items:
            out += ["%", f"% {title}:"] + [f"%   {item}" for item in items]
    return "\n".join(out) + "\n"


def _number(x: float | None) -> float | None:
    return x if x is not None and is_finite(x) else None


def row_dict(row: Row) -> dict[str, Any]:
    """A row at full precision (NaN and missing sides as None), keys of :data:`CSV_COLUMNS`."""
    s, p = row.sim, row.paper
    low, high = row.pstop_interval_pct or (None, None)
    return {
        "method": row.method,
        "material": row.material,
        "sim_n": s.n if s else None,
        "paper_n": p.n if p else None,
        "sim_volume_cm3_mean": _number(s.volume_mean_cm3) if s else None,
        "sim_volume_cm3_std": _number(s.volume_std_cm3) if s else None,
        "paper_volume_cm3_mean": p.volume_mean_cm3 if p else None,
        "paper_volume_cm3_std": p.volume_std_cm3 if p else None,
        "sim_volume_norm": _number(row.volume_norm_sim),
        "paper_volume_norm": _number(row.volume_norm_paper),
        "sim_pstop_rate_pct": _number(s.pstop_rate_pct) if s else None,
        "paper_pstop_rate_pct": p.pstop_rate_pct if p else None,
        "paper_pstop_low_pct": low,
        "paper_pstop_high_pct": high,
        "sim_completion_pct": _number(s.completion_pct) if s else None,
        "paper_completion_pct": p.completion_pct if p else None,
        "volume_beyond_spread": row.volume_beyond,
        "pstop_beyond_spread": row.pstop_beyond,
    }


def comparison_dict(comparison: Comparison) -> dict[str, Any]:
    """Everything the comparison holds as plain data (the JSON format's ``reference``)."""
    return {
        "source": comparison.source.model_dump(),
        "volume_method": comparison.volume_method,
        "volume_rule": comparison.volume_rule,
        "normalisation": NORM_RULE,
        "spread_rule": SPREAD_RULE,
        "rows": [row_dict(r) for r in comparison.rows],
        "correlations": [
            {
                "quantity": c.quantity,
                "method": "spearmanr",
                "rho": _number(c.rho),
                "p": _number(c.p),
                "n": c.n,
                "note": c.note,
            }
            for c in (comparison.pstop, comparison.volume)
        ],
        "differences": comparison.difference_lines(),
        "missing_from_runs": comparison.missing_lines(),
        "runs_only": comparison.runs_only_lines(),
        "bar": {
            "passed": comparison.passed,
            "checks": [
                {"group": c.group, "claim": c.claim, "status": c.status, "detail": c.detail}
                for c in comparison.checks
            ],
        },
    }


def render_csv(comparison: Comparison) -> str:
    """Two CSV blocks, each with its header: the rows (:data:`CSV_COLUMNS`), then a blank line
    and the bar (:data:`CHECK_COLUMNS`)."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=CSV_COLUMNS, lineterminator="\n")
    w.writeheader()
    for row in comparison.rows:
        w.writerow(
            {
                k: "" if v is None else repr(v) if isinstance(v, float) else v
                for k, v in row_dict(row).items()
            }
        )
    buf.write("\n")
    w = csv.DictWriter(buf, fieldnames=CHECK_COLUMNS, lineterminator="\n")
    w.writeheader()
    for c in comparison.checks:
        w.writerow({"group": c.group, "claim": c.claim, "status": c.status, "detail": c.detail})
    return buf.getvalue()


_RENDERERS: dict[str, Callable[[Comparison], str]] = {
    "table": render_text,
    "md": render_markdown,
    "latex": render_latex,
    "csv": render_csv,
}


def attach(text: str, fmt: str, comparison: Comparison) -> str:
    """A rendered report with the comparison added in the same format.

    Args:
        text: the report rendered in ``fmt``.
        fmt: ``table``, ``md``, ``latex``, ``csv`` or ``json``.
        comparison: from :func:`compare`.

    Returns:
        ``json``: the report's object with a ``reference`` key; the others: the text, a blank
        line and the comparison.
    """
    if fmt == "json":
        data = json.loads(text)
        data["reference"] = comparison_dict(comparison)
        return json.dumps(data, indent=2, ensure_ascii=False) + "\n"
    return text + "\n" + _RENDERERS[fmt](comparison)
