"""Every format reproduces the synthetic run's numbers and marks the best values."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import numpy as np
import pytest
from report_helpers import BASE, BEST

from excavate.report import ReportError, assemble, render
from excavate.report.tables import latex_escape


def expected(spec) -> dict[str, float]:
    ok = [i for i in range(len(spec.volumes)) if i not in spec.failed]
    vols = np.array([spec.volumes[i] for i in ok])
    return {
        "n": len(ok),
        "mean": float(np.mean(vols)),
        "std": float(np.std(vols, ddof=1)),
        "pstop": 100.0 * sum(spec.pstops[i] for i in ok) / len(ok),
        "completion": float(np.mean([spec.completion[i] for i in ok])),
    }


def test_cells_match_numpy(ablation_run: Path):
    report = assemble([ablation_run])
    cells = {c.method: c for c in report.ablation.cells}
    assert list(cells) == ["impedance_pds", "raic_primitives"]
    for spec in (BASE, BEST):
        cell, want = cells[spec.name], expected(spec)
        assert cell.material == "pebbles"
        assert cell.n == want["n"]
        assert cell.volume_mean_cm3 == want["mean"]
        assert cell.volume_std_cm3 == want["std"]
        assert cell.pstop_rate_pct == want["pstop"]
        assert cell.completion_mean_pct == want["completion"]
    assert cells["raic_primitives"].best == {"volume", "pstop", "completion"}
    assert cells["impedance_pds"].best == set()
    assert report.ablation.baseline == "impedance_pds"
    assert cells["impedance_pds"].is_baseline and not cells["raic_primitives"].is_baseline


def test_markdown_numbers_and_bold(ablation_run: Path):
    text = render(assemble([ablation_run]), "md")
    base, best = expected(BASE), expected(BEST)
    ablation = text.split("## Where the P-stops come")[0]  # the second table: test_report_stops
    rows = {
        line.split("|")[1].strip(): line for line in ablation.splitlines() if line.startswith("| ")
    }
    assert f"| {base['mean']:.1f} ± {base['std']:.1f} |" in rows["impedance_pds"]
    assert f"| {base['pstop']:.0f} |" in rows["impedance_pds"]
    assert f"| {base['completion']:.0f} |" in rows["impedance_pds"]
    assert f"| **{best['mean']:.1f} ± {best['std']:.1f}** |" in rows["raic_primitives"]
    assert "| **0** |" in rows["raic_primitives"] and "| **100** |" in rows["raic_primitives"]
    assert "**" not in rows["impedance_pds"]
    assert "'held_bulk'" in text and "P-stopped scoops included" in text


def test_latex_booktabs_multirow_bold(ablation_run: Path):
    text = render(assemble([ablation_run]), "latex")
    base, best = expected(BASE), expected(BEST)
    for token in (r"\toprule", r"\midrule", r"\bottomrule", r"\multirow{1}{*}{impedance\_pds}"):
        assert token in text
    assert rf"\textbf{{{best['mean']:.1f} $\pm$ {best['std']:.1f}}}" in text
    assert f"{base['mean']:.1f} $\\pm$ {base['std']:.1f} &" in text
    assert r"\textbf{0}" in text and r"\textbf{100}" in text


def test_csv_full_precision(ablation_run: Path):
    rows = list(csv.DictReader(io.StringIO(render(assemble([ablation_run]), "csv"))))
    assert [r["method"] for r in rows] == ["impedance_pds", "raic_primitives"]
    for row, spec in zip(rows, (BASE, BEST), strict=True):
        want = expected(spec)
        assert int(row["n"]) == want["n"]
        assert float(row["volume_cm3_mean"]) == want["mean"]
        assert float(row["volume_cm3_std"]) == want["std"]
        assert float(row["pstop_rate_pct"]) == want["pstop"]
        assert float(row["completion_pct_mean"]) == want["completion"]
        assert row["volume_method"] == "held_bulk"
    assert rows[1]["best"] == "completion; pstop; volume"
    assert rows[1]["failed"] == "1" and "unreachable start pose" in rows[1]["failed_reasons"]
    assert rows[0]["p_volume"] == "" and rows[0]["baseline"] == "True"


def test_json_everything(ablation_run: Path):
    data = json.loads(render(assemble([ablation_run]), "json"))
    table = data["ablation"]
    assert table["volume_method"] == "held_bulk" and table["baseline"] == "impedance_pds"
    for row, spec in zip(table["rows"], (BASE, BEST), strict=True):
        want = expected(spec)
        assert row["volume_cm3_mean"] == want["mean"]
        assert row["volume_cm3_std"] == want["std"]
        assert row["pstop_rate_pct"] == want["pstop"]
        assert row["completion_pct_mean"] == want["completion"]
    assert table["rows"][1]["best"] == ["completion", "pstop", "volume"]
    assert data["complete"] is True and data["missing"] == []
    assert data["sweep"]["volume_rule"].startswith("P-stopped scoops count as 0")


def test_rich_table_text(ablation_run: Path):
    text = render(assemble([ablation_run]), "table")
    base, best = expected(BASE), expected(BEST)
    assert f"{base['mean']:.1f} ± {base['std']:.1f}" in text
    assert f"{best['mean']:.1f} ± {best['std']:.1f}" in text
    assert "Failed scoops" in text and "raic_primitives/4" in text


def test_failed_scoops_shown_apart(ablation_run: Path):
    report = assemble([ablation_run])
    best = next(c for c in report.ablation.cells if c.method == "raic_primitives")
    assert best.n == 4 and [s.record.trial for s in best.failed] == [4]
    md = render(report, "md")
    failed = md.split("### Failed scoops")[1]
    assert "raic_primitives/4" in failed and "unreachable start pose" in failed


def test_volume_method_is_selectable(ablation_run: Path):
    cells = assemble([ablation_run], volume_method="heightmap").ablation.cells
    assert cells[0].volume_mean_cm3 == expected(BASE)["mean"] + 1
    with pytest.raises(ReportError, match="no scoop has a .operator. volume; measured methods: "):
        assemble([ablation_run], volume_method="operator")


def test_unknown_format_and_baseline(ablation_run: Path):
    with pytest.raises(ReportError, match="unknown format"):
        render(assemble([ablation_run]), "html")
    with pytest.raises(
        ReportError, match="baseline 'nope' is not a method.*impedance_pds, raic_primitives"
    ):
        assemble([ablation_run], baseline="nope")


def test_latex_escapes_specials():
    assert latex_escape("a_b&c%") == r"a\_b\&c\%"
