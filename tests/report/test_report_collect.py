"""Unfinished runs, merged runs and conflicting configs."""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import pytest
from report_helpers import BASE, BEST, Spec

from excavate.report import ReportError, assemble, render


def test_interrupted_run_reports_missing(make_run: Callable[..., Path]):
    short = replace(BEST, volumes=BEST.volumes[:2], failed={})
    run = make_run("cut", [BASE, short], trials=5, status="interrupted")
    report = assemble([run])
    assert not report.complete
    assert report.missing_lines() == ["cut: raic_primitives: 2 of 5 scoops recorded, 3 missing"]
    assert any("'interrupted'" in n for n in report.all_notes)
    data = json.loads(render(report, "json"))
    assert data["complete"] is False
    cond = {c["condition"]: c for c in data["runs"][0]["conditions"]}
    assert cond["raic_primitives"] == {
        "condition": "raic_primitives",
        "expected": 5,
        "recorded": 2,
        "missing": 3,
    }
    assert "### Missing scoops" in render(report, "md")
    assert next(c for c in report.ablation.cells if c.method == "raic_primitives").n == 2


def test_running_run_with_no_scoops_of_a_condition(make_run: Callable[..., Path]):
    empty = replace(BEST, volumes=[], failed={})
    run = make_run("going", [BASE, empty], trials=5, status="running")
    report = assemble([run])
    assert [c.method for c in report.ablation.cells] == ["impedance_pds"]
    assert "going: raic_primitives: 0 of 5 scoops recorded, 5 missing" in report.missing_lines()


def test_merge_per_terrain_runs(make_run: Callable[..., Path]):
    pebbles = make_run("pebbles", [BASE, BEST], trials=5)
    gravel = make_run(
        "gravel",
        [replace(BASE, terrain="gravel"), replace(BEST, terrain="gravel", volumes=[1.0, 2.0])],
        trials=5,
    )
    report = assemble([pebbles, gravel])
    keys = [(c.method, c.material) for c in report.ablation.cells]
    assert keys == [
        ("impedance_pds", "pebbles"),
        ("impedance_pds", "gravel"),
        ("raic_primitives", "pebbles"),
        ("raic_primitives", "gravel"),
    ]
    best = {c.material: c for c in report.ablation.cells if "volume" in c.best}
    assert best["pebbles"].method == "raic_primitives"
    assert best["gravel"].method == "impedance_pds"
    assert r"\multirow{2}{*}{impedance\_pds}" in render(report, "latex")


def test_merge_pools_the_same_row(make_run: Callable[..., Path]):
    a = make_run("a", [BASE], trials=5)
    b = make_run("b", [BASE], trials=5)
    (cell,) = assemble([a, b]).ablation.cells
    assert cell.n == 2 * len(BASE.volumes)


def test_conflicting_configs_are_refused(make_run: Callable[..., Path]):
    a = make_run("a", [BASE], trials=5)
    b = make_run("b", [replace(BASE, stiffness=900.0)], trials=5)
    with pytest.raises(ReportError, match="controller.stiffness_linear_n_m") as err:
        assemble([a, b])
    assert "impedance_pds" in str(err.value) and "pebbles" in str(err.value)


def test_conflicting_primitives_are_refused(make_run: Callable[..., Path]):
    a = make_run("a", [BEST], trials=5)
    b = make_run("b", [replace(BEST, primitives={"swivel_amplitude_rad": 0.2})], trials=5)
    with pytest.raises(ReportError, match="primitives.swivel_amplitude_rad"):
        assemble([a, b])


def test_same_name_on_other_terrain_is_no_conflict(make_run: Callable[..., Path]):
    a = make_run("a", [BASE], trials=5)
    b = make_run("b", [replace(BASE, terrain="slate", stiffness=900.0)], trials=5)
    assert len(assemble([a, b]).ablation.cells) == 2


def test_bad_folders(tmp_path: Path, ablation_run: Path):
    with pytest.raises(ReportError, match="no such run folder"):
        assemble([tmp_path / "nope"])
    with pytest.raises(ReportError, match="twice"):
        assemble([ablation_run, ablation_run])
    (tmp_path / "plain").mkdir()
    with pytest.raises(ReportError, match="not a run folder"):
        assemble([tmp_path / "plain"])
    with pytest.raises(ReportError, match="no scoop is recorded"):
        assemble([(tmp_path / "fresh" / "scoops").mkdir(parents=True) or tmp_path / "fresh"])


def test_baseline_missing_on_a_material(make_run: Callable[..., Path]):
    run = make_run("x", [BASE, Spec("other", terrain="mulch", volumes=[5.0, 6.0])], trials=2)
    report = assemble([run])
    other = next(c for c in report.ablation.cells if c.method == "other")
    assert report.ablation.notes and "mulch" in report.ablation.notes[0]
    assert other.p_volume is not None and other.p_volume.note


def test_methods_shared_across_terrains_in_one_run(make_run: Callable[..., Path]):
    specs = [
        replace(BASE, name=f"impedance_pds.{t}", method="impedance_pds", terrain=t)
        for t in ("pebbles", "slate")
    ] + [replace(BEST, name="raic_primitives.slate", method="raic_primitives", terrain="slate")]
    report = assemble([make_run("paper", specs, trials=5)])
    keys = [(c.method, c.material, c.n) for c in report.ablation.cells]
    assert keys == [
        ("impedance_pds", "pebbles", 5),
        ("impedance_pds", "slate", 5),
        ("raic_primitives", "slate", 4),
    ]
    slate = next(c for c in report.ablation.cells if c.method == "raic_primitives")
    assert slate.p_volume is not None and slate.p_volume.note is None
    assert r"\multirow{2}{*}{impedance\_pds}" in render(report, "latex")


def test_one_method_two_settings_in_one_run_is_refused(make_run: Callable[..., Path]):
    specs = [
        replace(BEST, name="a", method="raic_primitives"),
        replace(BEST, name="b", method="raic_primitives", primitives={"dive_curve": 0.5}),
    ]
    run = make_run("twice", specs, trials=5)
    with pytest.raises(ReportError, match="primitives.dive_curve") as err:
        assemble([run])
    assert "condition 'a'" in str(err.value) and "condition 'b'" in str(err.value)


def test_per_condition_trials(make_run: Callable[..., Path]):
    run = make_run("slate", [replace(BASE, trials=8)], trials=5)
    assert assemble([run]).missing_lines() == [
        "slate: impedance_pds: 5 of 8 scoops recorded, 3 missing"
    ]


def test_grid_under_a_method_keeps_points_apart(make_run: Callable[..., Path]):
    key = "primitives.swivel_amplitude_rad"
    specs = [
        replace(
            BASE,
            name=f"imp+swivel_amplitude_rad={label}",
            method="impedance",
            primitives={"swivel_amplitude_rad": a},
            grid_point={key: a},
        )
        for label, a in (("0", 0.0), ("pi_16", 0.19634954084936207))
    ]
    report = assemble([make_run("grid", specs, trials=5)])
    assert [c.method for c in report.ablation.cells] == [
        "impedance+swivel_amplitude_rad=0",
        "impedance+swivel_amplitude_rad=0.1963",
    ]
    assert report.ablation.baseline == "impedance+swivel_amplitude_rad=0"
