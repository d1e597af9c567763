"""The paper's Table as data, and the report set beside it: ranks, ρ, spread and the bar.

Every expected number here is worked out by hand (ranks, ρ, Wilson bounds), not with the
functions under test or with ``scipy.stats.spearmanr``.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest
import yaml
from report_helpers import Spec, write_run
from typer.testing import CliRunner

from excavate.cli import app
from excavate.report import ReportError, assemble, build_report, render
from excavate.report.reference import (
    Values,
    compare,
    evaluate_bar,
    load_reference,
    spearman,
    wilson_interval,
)

ROOT = Path(__file__).resolve().parents[2]
PAPER_TABLE = ROOT / "configs" / "reference" / "paper_table.yaml"
PAPER_TEX = ROOT.parent / "shared" / "paper" / "oscillatory-primitives-raic.tex"
METHODS = ["impedance_pds", "impedance_primitives", "raic_pds", "raic_primitives"]
MATERIALS = ["pebbles", "gravel", "slate", "mulch"]
Z = 1.959963984540054


# --------------------------------------------------------------------------- the reference file


def test_paper_table_loads():
    table = load_reference(PAPER_TABLE)
    cells = {(c.method, c.material): c for c in table.cells}
    assert sorted(cells) == sorted((m, mat) for m in METHODS for mat in MATERIALS)
    gravel = cells[("impedance_pds", "gravel")]
    assert (gravel.volume_cm3_mean, gravel.volume_cm3_std) == (4.0, 4.7)
    assert (gravel.pstop_rate_pct, gravel.completion_pct) == (100, 21)
    slate = cells[("raic_primitives", "slate")]
    assert (slate.volume_cm3_mean, slate.volume_cm3_std, slate.pstop_rate_pct) == (68.6, 35.7, 7)
    assert table.scoops_for("slate") == 30
    assert {table.scoops_for(m) for m in ("pebbles", "gravel", "mulch")} == {12}
    assert "Performance comparison" in table.source.table


@pytest.mark.skipif(not PAPER_TEX.exists(), reason="the paper's source is not next to the repo")
def test_paper_table_matches_the_printed_table():
    tex = PAPER_TEX.read_text(encoding="utf-8")
    body = tex[tex.index(r"\label{tab:performance_comparison}") :]
    body = body[: body.index(r"\end{table}")]
    printed, method = {}, None
    for line in body.splitlines():
        if r"\multirow" in line:
            method = ("raic" if "RAIC" in line else "impedance") + (
                "_primitives" if "Primitives" in line else "_pds"
            )
        found = re.match(r"\s*&\s*(Pebbles|Gravel|Slate|Mulch)\s*&(.*)\\\\", line)
        if found:
            fields = [re.sub(r"\{\\bf|[{}]", "", f).strip() for f in found.group(2).split("&")]
            mean, std = (float(x) for x in fields[0].split(r"$\pm$"))
            printed[(method, found.group(1).lower())] = (
                mean,
                std,
                float(fields[1]),
                float(fields[2]),
            )
    ours = {
        (c.method, c.material): (
            c.volume_cm3_mean,
            c.volume_cm3_std,
            c.pstop_rate_pct,
            c.completion_pct,
        )
        for c in load_reference(PAPER_TABLE).cells
    }
    assert len(printed) == 16
    assert ours == printed


def _broken(tmp_path: Path, edit) -> Path:
    raw = yaml.safe_load(PAPER_TABLE.read_text(encoding="utf-8"))
    edit(raw)
    path = tmp_path / "broken.yaml"
    path.write_text(yaml.safe_dump(raw, sort_keys=False), encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("edit", "named"),
    [
        (lambda r: r["cells"][2].pop("volume_cm3_std"), "cells[2] (impedance_pds on slate).volume_cm3_std"),
        (lambda r: r["cells"][0].update(volume_sd=1.0), "cells[0] (impedance_pds on pebbles).volume_sd"),
        (lambda r: r["cells"][5].update(pstop_rate_pct=166), "cells[5] (impedance_primitives on gravel).pstop_rate_pct"),
        (lambda r: r["cells"][1].update(volume_cm3_mean="4.0"), "cells[1] (impedance_pds on gravel).volume_cm3_mean"),
        (lambda r: r.update(scoops=0), "scoops"),
        (lambda r: r["source"].pop("table"), "source.table"),
        (lambda r: r["cells"].append(dict(r["cells"][0])), "impedance_pds on pebbles is given twice"),
    ],
)  # fmt: skip
def test_broken_reference_is_refused_with_the_field_named(tmp_path: Path, edit, named: str):
    path = _broken(tmp_path, edit)
    with pytest.raises(ReportError) as err:
        load_reference(path)
    assert named in str(err.value)
    assert str(path) in str(err.value)


def test_unreadable_reference_is_refused(tmp_path: Path):
    with pytest.raises(ReportError, match="cannot read"):
        load_reference(tmp_path / "nope.yaml")
    (tmp_path / "bad.yaml").write_text("cells: [1,\n", encoding="utf-8")
    with pytest.raises(ReportError, match="not valid YAML"):
        load_reference(tmp_path / "bad.yaml")


def test_wilson_interval_closed_forms():
    # All or none out of n: the bounds are n/(n+z²) and z²/(n+z²).
    low, high = wilson_interval(100.0, 12)
    assert low == pytest.approx(100 * 12 / (12 + Z * Z)) and high == 100.0
    low, high = wilson_interval(0.0, 30)
    assert low == 0.0 and high == pytest.approx(100 * Z * Z / (30 + Z * Z))
    low, high = wilson_interval(50.0, 12)  # symmetric about one half
    assert low + high == pytest.approx(100.0)


# --------------------------------------------------------------------------- side by side

#: A small reference: gravel (four methods), slate (two), and one cell no run has.
SMALL_REFERENCE = {
    "source": {"paper": "test", "file": "test.tex", "table": "small"},
    "scoops": 12,
    "scoops_per_material": {"slate": 30},
    "cells": [
        {"method": m, "material": mat, "volume_cm3_mean": v, "volume_cm3_std": s,
         "pstop_rate_pct": p, "completion_pct": c}
        for m, mat, v, s, p, c in [
            ("impedance_pds", "gravel", 4.0, 4.7, 100, 21),
            ("impedance_primitives", "gravel", 38.7, 44.3, 66, 51),
            ("raic_pds", "gravel", 18.7, 26.0, 50, 65),
            ("raic_primitives", "gravel", 62.5, 31.9, 8, 94),
            ("impedance_pds", "slate", 12.3, 3.2, 100, 27),
            ("raic_primitives", "slate", 68.6, 35.7, 7, 95),
            ("raic_pds", "mulch", 135.7, 59.9, 0, 100),
        ]
    ],
}  # fmt: skip

T, F = True, False
#: Simulated cells, four scoops each; means and rates chosen for hand-computed ranks.
SIM = [
    Spec("ipds.g", "gravel", method="impedance_pds", volumes=[10, 10, 10, 10], pstops=[T, T, T, F]),
    Spec("iprim.g", "gravel", method="impedance_primitives", volumes=[20, 30, 40, 50], pstops=[T, T, F, F]),
    Spec("rpds.g", "gravel", method="raic_pds", volumes=[40, 40, 60, 60], pstops=[T, T, F, F]),
    Spec("rprim.g", "gravel", method="raic_primitives", volumes=[30, 40, 50, 60], pstops=[F, F, F, F]),
    Spec("ipds.s", "slate", method="impedance_pds", volumes=[100, 100, 100, 100], pstops=[T, T, T, T]),
    Spec("rprim.s", "slate", method="raic_primitives", volumes=[150, 250, 150, 250], pstops=[T, F, F, F]),
    Spec("rprim.p", "pebbles", method="raic_primitives", volumes=[140, 150, 160, 170]),
]  # fmt: skip


def pearson(x: list[float], y: list[float]) -> float:
    """Pearson's r by its definition (Spearman's ρ is this on average ranks)."""
    mx, my = sum(x) / len(x), sum(y) / len(y)
    sxy = sum((a - mx) * (b - my) for a, b in zip(x, y, strict=True))
    sxx = sum((a - mx) ** 2 for a in x)
    syy = sum((b - my) ** 2 for b in y)
    return sxy / math.sqrt(sxx * syy)


@pytest.fixture
def small(tmp_path: Path) -> tuple[Path, Path]:
    """(run folder, reference file) of the small case."""
    ref = tmp_path / "small_reference.yaml"
    ref.write_text(yaml.safe_dump(SMALL_REFERENCE, sort_keys=False), encoding="utf-8")
    return write_run(tmp_path / "run", SIM, trials=4), ref


def test_side_by_side_ranks_and_rho(small: tuple[Path, Path]):
    run, ref = small
    comparison = compare(assemble([run]).ablation, load_reference(ref))
    paired = [r for r in comparison.rows if r.paired]
    assert [(r.method, r.material) for r in paired] == [
        (c["method"], c["material"]) for c in SMALL_REFERENCE["cells"][:6]
    ]
    # Volume over the material's best mean. Simulation means 10, 35, 50, 45 (gravel, best 50)
    # and 100, 200 (slate, best 200); paper 4, 38.7, 18.7, 62.5 (best 62.5) and 12.3, 68.6.
    sim_norm = [0.2, 0.7, 1.0, 0.9, 0.5, 1.0]
    paper_norm = [4 / 62.5, 38.7 / 62.5, 18.7 / 62.5, 1.0, 12.3 / 68.6, 1.0]
    assert [r.volume_norm_sim for r in paired] == pytest.approx(sim_norm)
    assert [r.volume_norm_paper for r in paired] == pytest.approx(paper_norm)
    # Average ranks (ascending; the two 1.0s share 5.5).
    sim_ranks = [1, 3, 5.5, 4, 2, 5.5]
    paper_ranks = [1, 4, 3, 5.5, 2, 5.5]
    assert pearson(sim_ranks, paper_ranks) == pytest.approx(12.25 / 17)
    assert comparison.volume.rho == pytest.approx(12.25 / 17)
    assert comparison.volume.n == 6
    # P-stop rates: simulation 75, 50, 50, 0, 100, 25; paper 100, 66, 50, 8, 100, 7.
    sim_ranks = [5, 3.5, 3.5, 1, 6, 2]
    paper_ranks = [5.5, 4, 3, 2, 5.5, 1]
    assert pearson(sim_ranks, paper_ranks) == pytest.approx(15.5 / 17)
    assert comparison.pstop.rho == pytest.approx(15.5 / 17)
    assert comparison.pstop.n == 6


def test_spearman_without_ties_is_the_textbook_formula(small: tuple[Path, Path]):
    run, ref = small
    raw = yaml.safe_load(ref.read_text(encoding="utf-8"))
    raw["cells"] = raw["cells"][:4]  # gravel only: no ties in the normalised volumes
    ref.write_text(yaml.safe_dump(raw), encoding="utf-8")
    comparison = compare(assemble([run]).ablation, load_reference(ref))
    # Simulation 0.2, 0.7, 1.0, 0.9 → ranks 1, 2, 4, 3; paper 0.064, 0.619, 0.299, 1 → 1, 3, 2, 4.
    d = [1 - 1, 2 - 3, 4 - 2, 3 - 4]
    n = 4
    assert comparison.volume.rho == pytest.approx(1 - 6 * sum(x * x for x in d) / (n * (n * n - 1)))


def test_differences_beyond_the_papers_spread(small: tuple[Path, Path]):
    run, ref = small
    comparison = compare(assemble([run]).ablation, load_reference(ref))
    rows = {(r.method, r.material): r for r in comparison.rows if r.paired}
    # |10-4| > 4.7, |35-38.7| < 44.3, |50-18.7| > 26, |45-62.5| < 31.9, |100-12.3| > 3.2,
    # |200-68.6| > 35.7.
    volume = {k for k, r in rows.items() if r.volume_beyond}
    assert volume == {
        ("impedance_pds", "gravel"),
        ("raic_pds", "gravel"),
        ("impedance_pds", "slate"),
        ("raic_primitives", "slate"),
    }
    # 75% is below 100%'s Wilson bound 12/(12+z²) = 75.75%; 0% is below 8%'s (1.39%); 25% is
    # above 7%'s at n=30 (21.8%); 50% vs 66% (38.9-86.2), 50 vs 50, 100 vs 100 are inside.
    pstop = {k for k, r in rows.items() if r.pstop_beyond}
    assert pstop == {
        ("impedance_pds", "gravel"),
        ("raic_primitives", "gravel"),
        ("raic_primitives", "slate"),
    }
    assert rows[("raic_primitives", "slate")].paper.n == 30
    lines = comparison.difference_lines()
    assert len(lines) == 7
    assert any("impedance_pds on gravel: P-stop rate 75% vs paper 100%" in x for x in lines)
    assert comparison.missing_lines() == ["raic_pds on mulch"]
    assert comparison.runs_only_lines() == ["raic_primitives on pebbles"]


def test_missing_cells_make_the_bar_na_not_a_crash(small: tuple[Path, Path]):
    run, ref = small
    checks = compare(assemble([run]).ablation, load_reference(ref)).checks
    by_claim = {(c.group, c.claim): c for c in checks}
    mulch = by_claim[("Mulch", "raic_pds P-stop rate < impedance_pds")]
    assert mulch.status == "N/A"
    assert "raic_pds on mulch" in mulch.detail and "impedance_pds on mulch" in mulch.detail
    slate = by_claim[("Slate", "impedance_pds P-stop rate ≥ 75%")]
    assert (slate.status, slate.detail) == ("PASS", "100%")


@pytest.mark.parametrize("fmt", ["table", "md", "latex", "csv", "json"])
def test_every_format_has_the_side_by_side(small: tuple[Path, Path], fmt: str):
    run, ref = small
    text = render(assemble([run]), fmt, reference=ref)
    if fmt == "json":
        data = json.loads(text)["reference"]
        assert "ablation" in json.loads(text)
        row = data["rows"][0]
        assert (row["sim_volume_cm3_mean"], row["paper_volume_cm3_mean"]) == (10.0, 4.0)
        assert data["correlations"][0]["rho"] == pytest.approx(15.5 / 17)
        assert data["missing_from_runs"] == ["raic_pds on mulch"]
        assert {c["status"] for c in data["bar"]["checks"]} == {"PASS", "FAIL", "N/A"}
        return
    if fmt == "csv":
        blocks = text.split("\n\n")
        assert blocks[1].startswith("method,material,sim_n,paper_n,")
        assert "impedance_pds,gravel,4,12,10.0,0.0,4.0,4.7," in blocks[1]
        assert blocks[2].startswith("group,claim,status,detail")
        return
    assert "Against the paper" in text
    pm = r" $\pm$ " if fmt == "latex" else " ± "
    assert f"10.0{pm}0.0" in text and f"4.0{pm}4.7" in text
    assert "ρ = 0.912" in text
    assert "raic_pds on mulch" in text


def test_build_report_and_cli(small: tuple[Path, Path], tmp_path: Path):
    run, ref = small
    result = build_report([run], fmt="md", out_dir=tmp_path / "out", figures=False, reference=ref)
    assert result.comparison is not None and not result.comparison.passed
    assert "## Against the paper" in (tmp_path / "out" / "report.md").read_text(encoding="utf-8")
    cli = CliRunner()
    ok = cli.invoke(app, ["report", str(run), "--no-figures", "--reference", str(ref)])
    assert ok.exit_code == 0, ok.output
    assert "Against the paper" in ok.output
    bad = tmp_path / "bad.yaml"
    bad.write_text(ref.read_text(encoding="utf-8").replace("completion_pct", "completion"))
    refused = cli.invoke(app, ["report", str(run), "--no-figures", "--reference", str(bad)])
    assert refused.exit_code == 2
    assert "cells[0] (impedance_pds on gravel).completion" in refused.output


# --------------------------------------------------------------------------- the bar


def _v(volume: float, pstop: float = 0.0, completion: float = 100.0) -> Values:
    return Values(12, volume, 1.0, pstop, completion)


def test_bar_checklist_on_a_constructed_case():
    cells = {
        # Gravel: every claim holds except raic_pds above raic_primitives (40 > 30).
        ("impedance_pds", "gravel"): _v(10, pstop=80, completion=30),
        ("impedance_primitives", "gravel"): _v(20),
        ("raic_pds", "gravel"): _v(40),
        ("raic_primitives", "gravel"): _v(30, pstop=10, completion=90),  # 30 = 3 × 10 passes
        # Slate: 70% < 75%; completion 84% < 85%; 50 < 3 × 20; the in-betweens sit on the bounds.
        ("impedance_pds", "slate"): _v(20, pstop=70),
        ("impedance_primitives", "slate"): _v(20),
        ("raic_pds", "slate"): _v(50),
        ("raic_primitives", "slate"): _v(50, pstop=15, completion=84),
        # Pebbles: mean 100, 75 is 25% off (a range rule (max-min)/mean = 0.35 ≤ 0.4 would pass);
        # rates 0, 25, 10, 5 all ≤ 25.
        ("impedance_pds", "pebbles"): _v(75, pstop=0),
        ("impedance_primitives", "pebbles"): _v(110, pstop=25),
        ("raic_pds", "pebbles"): _v(110, pstop=10),
        ("raic_primitives", "pebbles"): _v(105, pstop=5),
        # Mulch: 10 < 20 lowers; 10 = 10 does not.
        ("impedance_pds", "mulch"): _v(100, pstop=20),
        ("raic_pds", "mulch"): _v(100, pstop=10),
        ("impedance_primitives", "mulch"): _v(100, pstop=10),
        ("raic_primitives", "mulch"): _v(100, pstop=10),
    }
    checks = evaluate_bar(cells, rho_pstop=0.85, rho_volume=0.69)
    got = [(c.group, c.status) for c in checks]
    assert got == [
        ("Gravel", "PASS"),
        ("Gravel", "PASS"),
        ("Gravel", "PASS"),
        ("Gravel", "PASS"),
        ("Gravel", "FAIL"),
        ("Slate", "FAIL"),
        ("Slate", "FAIL"),
        ("Slate", "FAIL"),
        ("Slate", "PASS"),
        ("Slate", "PASS"),
        ("Pebbles", "FAIL"),
        ("Pebbles", "PASS"),
        ("Mulch", "PASS"),
        ("Mulch", "FAIL"),
        ("Rank agreement", "PASS"),
        ("Rank agreement", "FAIL"),
    ]
    assert checks[2].detail == "30.0 cm³ vs 3 × 10.0 cm³"
    assert checks[6].detail == "P-stop 15%, completion 84%"
    assert checks[10].detail == "largest deviation 25.0% of the mean 100.0 cm³"
    assert checks[15].detail == "ρ = 0.690"


def test_a_rho_of_exactly_the_threshold_meets_it():
    """Four cells one transposition apart have ρ = 1 - 6 * 2 / (4 * 15) = 0.8 exactly, which
    scipy returns as 0.7999999999999999: the bar's ρ ≥ 0.8 must still pass."""
    rho = spearman("P-stop rate", [100.0, 92.0, 42.0, 58.0], [100.0, 66.0, 50.0, 8.0]).rho
    assert rho == pytest.approx(0.8)
    checks = evaluate_bar({}, rho_pstop=rho, rho_volume=0.7)
    assert [c.status for c in checks if c.group == "Rank agreement"] == ["PASS", "PASS"]


def test_nothing_scooped_is_not_three_times_nothing():
    cells = {
        ("impedance_pds", "gravel"): _v(0.0, pstop=100, completion=30),
        ("raic_primitives", "gravel"): _v(0.0, pstop=100, completion=45),
    }
    ratio = [c for c in evaluate_bar(cells, 0.0, 0.0) if "3 ×" in c.claim and c.group == "Gravel"]
    assert [(c.group, c.status, c.detail) for c in ratio] == [
        ("Gravel", "FAIL", "0.0 cm³ vs 3 × 0.0 cm³")
    ]


def test_the_paper_meets_its_own_bar():
    table = load_reference(PAPER_TABLE)
    cells = {
        (c.method, c.material): Values(
            12, c.volume_cm3_mean, c.volume_cm3_std, c.pstop_rate_pct, c.completion_pct
        )
        for c in table.cells
    }
    checks = evaluate_bar(cells, rho_pstop=1.0, rho_volume=1.0)
    assert [c.status for c in checks] == ["PASS"] * 16, [str(c) for c in checks if not c.passed]
