"""Figures are written as non-empty PNG and PDF; scoop choice and the sweep rule."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest
from report_helpers import Spec
from rich.console import Console

from excavate.report import ReportError, assemble, build_report, make_figures
from excavate.report.figures import select_scoops

AMPLITUDES = [0.0, 0.19635, 0.3927]


def grid_specs(terrain: str) -> list[Spec]:
    key = "primitives.swivel_amplitude_rad"
    return [
        Spec(
            f"{terrain}+swivel_amplitude_rad={a}",
            terrain=terrain,
            volumes=[10.0 + 100 * a, 20.0 + 100 * a, 30.0],
            pstops=[False, False, True],
            primitives={"swivel_amplitude_rad": a},
            grid_point={key: a},
        )
        for a in AMPLITUDES
    ]


def assert_written(paths: list[Path], stem: str) -> None:
    for ext in ("png", "pdf"):
        path = next(p for p in paths if p.name == f"{stem}.{ext}")
        assert path.stat().st_size > 1000
    assert next(p for p in paths if p.suffix == ".png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_trace_and_strobe_figures(ablation_run: Path, tmp_path: Path):
    report = assemble([ablation_run])
    files = make_figures(report, tmp_path / "fig")
    assert_written(files, "traces_pebbles_impedance_pds_t000")
    assert_written(files, "strobe_pebbles_impedance_pds_t000")
    assert_written(files, "traces_pebbles_impedance_pds_t001")
    assert_written(files, "strobe_pebbles_impedance_pds_t001")
    assert "no scoop has a grid point: no sweep figure" in report.notes


def test_default_selection_is_first_pstop_and_first_without(ablation_run: Path):
    chosen, notes = select_scoops(assemble([ablation_run]).collection, None)
    assert [(s.label, s.record.pstop) for s in chosen] == [
        ("impedance_pds/0", True),
        ("impedance_pds/1", False),
    ]
    assert notes == []


def test_explicit_selection(ablation_run: Path, tmp_path: Path):
    report = assemble([ablation_run])
    files = make_figures(report, tmp_path, ["raic_primitives/2", "pebbles/impedance_pds/3"])
    assert_written(files, "strobe_pebbles_raic_primitives_t002")
    assert_written(files, "traces_pebbles_impedance_pds_t003")
    with pytest.raises(ReportError, match="no scoop 'raic_primitives/9'"):
        make_figures(report, tmp_path, ["raic_primitives/9"])
    with pytest.raises(ReportError, match="expected condition/trial"):
        make_figures(report, tmp_path, ["raic_primitives"])


def test_sweep_figure_and_rule(make_run: Callable[..., Path], tmp_path: Path):
    run = make_run("sweep", grid_specs("slate") + grid_specs("gravel"), trials=3)
    report = assemble([run])
    points = [p for p in report.sweep if p.terrain == "slate"]
    assert [p.value for p in points] == AMPLITUDES
    for p, a in zip(points, AMPLITUDES, strict=True):
        assert p.n == 3 and p.pstops == 1
        assert p.volume_mean_cm3 == pytest.approx((30.0 + 200 * a + 0.0) / 3)
    cell = next(c for c in report.ablation.cells if c.material == "slate")
    assert cell.volume_mean_cm3 == pytest.approx(20.0)  # the table keeps the measured 30 cm³
    for error in ("std", "ci"):
        assert_written(make_figures(report, tmp_path / error, error_bars=error), "sweep")
    with pytest.raises(ReportError, match="unknown error bars"):
        make_figures(report, tmp_path, error_bars="sem")


def test_build_report_writes_and_prints(ablation_run: Path, tmp_path: Path):
    console = Console(record=True, width=200)
    result = build_report([ablation_run], "md", tmp_path / "out", console=console)
    assert result.files[0] == tmp_path / "out" / "report.md"
    assert result.files[0].read_text() == result.text
    assert (tmp_path / "out" / "figures" / "strobe_pebbles_impedance_pds_t000.pdf").is_file()
    assert f"wrote {result.files[0]}" in console.export_text()
    assert result.complete


def test_build_report_table_to_console(ablation_run: Path):
    console = Console(record=True, width=200)
    result = build_report([ablation_run], "table", figures=False, console=console)
    shown = console.export_text()
    assert "impedance_pds" in shown and "Failed scoops" in shown
    assert result.files == []


def test_missing_timeseries_is_a_note(ablation_run: Path, tmp_path: Path):
    (ablation_run / "scoops" / "impedance_pds" / "trial_000.csv").unlink()
    report = assemble([ablation_run])
    files = make_figures(report, tmp_path)
    assert any("impedance_pds/0" in n and "no readable time series" in n for n in report.notes)
    assert all("t000" not in p.name for p in files)
