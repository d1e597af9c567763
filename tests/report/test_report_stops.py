"""Where the P-stops come: the phase of each stop (the drag split at its midpoint), the medians
of the stopped scoops, and the table in the report's formats."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from report_helpers import BASE, Spec, scoop_record, timeseries, write_run

from excavate.records import write_scoop
from excavate.report import assemble, render
from excavate.report.stops import STOP_WHERE, stop_where

RAIC = Spec("raic_pds", controller="raic")
#: (phase, time, completion, force at the stop): a drag from 2 s to 8 s, so its midpoint is 5 s.
STOPS = [
    ("penetrate", 1.5, 15.0, (50.0, 0.0, 40.0)),
    ("drag", 4.99, 40.0, (-60.0, 0.0, 11.0)),
    ("drag", 5.0, 50.0, (-61.0, 0.0, 0.0)),
    ("scoop", 8.4, 84.0, (-64.0, 0.0, 0.0)),
]


def _stopped(trial: int, phase: str, t_s: float, completion: float, force: tuple) -> object:
    return scoop_record(
        "stops",
        RAIC,
        0,
        trial,
        pstop=True,
        pstop_phase=phase,
        pstop_time_s=t_s,
        completion_pct=completion,
        pstop_wrench=[*force, 0.0, 0.0, 0.0],
        volume_cm3={"held_bulk": 10.0},
    )


@pytest.fixture
def stops_run(tmp_path: Path) -> Path:
    """RAIC + PDS on pebbles: the four stops of STOPS and two completed scoops."""
    folder = write_run(tmp_path / "stops", [RAIC], trials=6)
    for trial, stop in enumerate(STOPS):
        write_scoop(folder, _stopped(trial, *stop), timeseries(stop[1]))
    for trial in (4, 5):
        write_scoop(folder, scoop_record("stops", RAIC, 0, trial), timeseries(None))
    return folder


def test_a_drag_stop_is_early_before_the_drags_midpoint_and_late_from_it():
    assert [stop_where(_stopped(k, *s)) for k, s in enumerate(STOPS)] == [
        "penetrate",
        "early drag",
        "late drag",
        "scoop",
    ]
    no_time = scoop_record("x", RAIC, 0, 0, pstop=True, pstop_phase="drag", pstop_time_s=None)
    assert stop_where(no_time) == "unknown"


def test_the_row_counts_stops_by_phase_with_medians_of_the_stopped_scoops(stops_run):
    (row,) = assemble([stops_run]).stops
    assert (row.method, row.material, row.n, row.pstops) == ("raic_pds", "pebbles", 6, 4)
    assert row.where == {
        "penetrate": 1,
        "early drag": 1,
        "late drag": 1,
        "scoop": 1,
        "lift": 0,
        "unknown": 0,
    }
    assert row.time_median_s == pytest.approx((4.99 + 5.0) / 2)
    assert row.completion_median_pct == pytest.approx(45.0)
    # force norms 64.03, 61.0, 61.0, 64.0: the median is (61.0 + 64.0) / 2
    assert row.force_median_n == pytest.approx(62.5)


def test_markdown_and_json_show_the_table(stops_run):
    report = assemble([stops_run])
    md = render(report, "md")
    assert "## Where the P-stops come" in md
    assert "| raic_pds | pebbles | 4/6 | 1 | 1 | 1 | 1 | 0 | 5.00 | 45 | 62 |" in md
    assert "unknown" not in md  # the column shows only when a stop has no phase
    rows = json.loads(render(report, "json"))["pstop_timing"]["rows"]
    assert rows[0]["where"]["late drag"] == 1 and rows[0]["time_median_s"] == pytest.approx(4.995)
    assert list(rows[0]["where"]) == list(STOP_WHERE)
    latex = render(report, "latex")
    assert r"\label{tab:pstop_timing}" in latex and "raic\\_pds & pebbles & 4/6" in latex


def test_no_stop_table_when_no_scoop_stopped(tmp_path):
    calm = Spec("calm", volumes=[100.0, 120.0])
    report = assemble([write_run(tmp_path / "calm", [calm], trials=2)])
    assert report.stops[0].pstops == 0
    assert "Where the P-stops come" not in render(report, "md")
    assert "Where the P-stops come" not in render(report, "table")


def test_rows_follow_the_ablation_table(ablation_run):
    report = assemble([ablation_run])
    assert [(r.method, r.material) for r in report.stops] == [
        (c.method, c.material) for c in report.ablation.cells
    ]
    base = report.stops[0]
    assert base.pstops == sum(BASE.pstops) and base.where["late drag"] == 2  # stops at 5.0 s
