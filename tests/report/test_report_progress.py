"""The progress table: how far the tip got along the cut, the attractor's distance behind the
plan, and the catch-up after the cut, checked on scoops whose motion is known by construction."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from report_helpers import Spec, condition_config, scoop_record

from excavate.records import TIMESERIES_COLUMNS, timeseries_csv, write_scoop
from excavate.report.collect import load_runs
from excavate.report.progress import _peak_speed, main, progress_rows, render_markdown

RATE_HZ = 100.0
DRAG_SPEED_M_S = 0.05  # the plan drags 0.30 m along +x from 2 to 8 s
CATCH_UP_M_S = 0.30
LIFT_SPEED_M_S = 0.05


def known_motion(stop_s: float | None) -> bytes:
    """10 s at 100 Hz: penetrate 0-2 s (down 0.07 m), drag 2-8 s, lift 8-10 s (up at ``LIFT_SPEED_M_S``).

    The penetration is vertical, so the cut's horizontal advance is the drag's. In the drag the
    tip advances at half the plan's speed (0.15 m of 0.30) and the attractor falls 0.10 m behind
    the plan by its end. After it the tip catches up along x at ``CATCH_UP_M_S`` until it is 0.03
    m short of the plan's x (0.12 m in 0.4 s) while the plan moves along z only; the attractor
    rejoins the plan at once. ``stop_s`` ends the series there (a P-stop).
    """
    t = np.arange(0.0, 10.0, 1.0 / RATE_HZ)
    in_drag = np.clip(t - 2.0, 0.0, 6.0)
    plan_x = 0.40 + DRAG_SPEED_M_S * in_drag
    plan_z = np.where(t < 2.0, -0.035 * t, -0.07) + np.where(
        t > 8.0, LIFT_SPEED_M_S * (t - 8.0), 0.0
    )
    tip_x = 0.40 + 0.5 * DRAG_SPEED_M_S * in_drag
    tip_x = np.where(t > 8.0, np.minimum(tip_x + CATCH_UP_M_S * (t - 8.0), plan_x - 0.03), tip_x)
    att_x = np.where(t <= 8.0, plan_x - 0.10 * in_drag / 6.0, plan_x)

    def pose(x: np.ndarray) -> np.ndarray:
        out = np.zeros((len(t), 6))
        out[:, 0], out[:, 2] = x, plan_z
        return out

    rows = np.column_stack(
        [t, pose(plan_x), pose(att_x), pose(tip_x), pose(tip_x), np.zeros((len(t), 6))]
    )
    phases = np.where(t < 2.0, "penetrate", np.where(t <= 8.0, "drag", "lift"))
    if stop_s is not None:
        keep = t <= stop_s
        rows, phases = rows[keep], phases[keep]
    assert rows.shape[1] == len(TIMESERIES_COLUMNS) - 1
    return timeseries_csv(rows, list(phases))


def write_progress_run(folder: Path) -> Path:
    """RAIC + PDS on gravel: one full scoop, and P-stops at 8.2 s in the lift, at 5 s in the drag
    and at 1 s in the (vertical) penetration."""
    spec = Spec("raic_pds", terrain="gravel", controller="raic")
    config = {"name": "progress", "seed": 1, "trials": 4, "conditions": [condition_config(spec)]}
    folder.mkdir(parents=True)
    (folder / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False), encoding="utf-8")
    (folder / "meta.json").write_text(json.dumps({"status": "completed"}), encoding="utf-8")
    phases = {None: None, 8.2: "lift", 5.0: "drag", 1.0: "penetrate"}
    for trial, stop_s in enumerate(phases):
        phase = phases[stop_s]
        record = scoop_record(
            "progress",
            spec,
            0,
            trial,
            pstop=stop_s is not None,
            pstop_phase=phase,
            pstop_time_s=stop_s,
            phase_start_s={"penetrate": 0.0, "drag": 2.0, "lift": 8.0},
        )
        write_scoop(folder, record, known_motion(stop_s))
    return folder


def test_progress_reads_the_cut_the_attractor_gap_and_the_catch_up(tmp_path: Path):
    (row,) = progress_rows(load_runs([write_progress_run(tmp_path / "run")]))
    assert (row.terrain, row.method, row.scoops) == ("gravel", "raic_pds", 4)
    # The scoop stopped in the vertical penetration has no horizontal cut to measure.
    full, lift_stop, drag_stop = row.progress
    assert full.plan_cut_m == pytest.approx(0.30, abs=1e-9)
    assert full.tip_cut_m == pytest.approx(0.15, abs=1e-9)
    assert full.attractor_behind_m == pytest.approx(0.10, abs=1e-9)
    # After the cut the tip went 0.12 m along x while the plan went along z only.
    assert full.tip_beyond_plan_m == pytest.approx(0.12, abs=1e-9)
    assert full.tip_peak_speed_m_s == pytest.approx(CATCH_UP_M_S, rel=1e-6)
    # Stopped in the lift: the cut as the full scoop's, but its catch-up was cut short by the stop.
    assert (lift_stop.plan_cut_m, lift_stop.tip_cut_m) == (full.plan_cut_m, full.tip_cut_m)
    assert (lift_stop.tip_beyond_plan_m, lift_stop.tip_peak_speed_m_s) == (None, None)
    # Stopped at 5 s: 3 s of the drag, the attractor halfway to its 0.10 m gap.
    assert drag_stop.plan_cut_m == pytest.approx(0.15, abs=1e-9)
    assert drag_stop.tip_cut_m == pytest.approx(0.075, abs=1e-9)
    assert drag_stop.attractor_behind_m == pytest.approx(0.05, abs=1e-9)
    assert (drag_stop.tip_beyond_plan_m, drag_stop.tip_peak_speed_m_s) == (None, None)


def test_peak_speed_is_over_real_time_and_needs_a_full_window():
    # 0.2 m/s sampled every 2 ms, then every 4 ms: the speed is 0.2 throughout.
    t = np.concatenate([np.arange(0.0, 0.1, 0.002), 0.1 + np.arange(0.0, 0.1, 0.004)])
    assert _peak_speed(t, 0.2 * t) == pytest.approx(0.2)
    # 20 ms of series is shorter than the 50 ms window: no speed, whatever its jitter.
    short = np.arange(0.0, 0.022, 0.002)
    assert _peak_speed(short, np.r_[np.zeros(10), 0.0005]) is None


def test_progress_table_in_markdown(tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    run = write_progress_run(tmp_path / "run")
    text = render_markdown(progress_rows(load_runs([run])))
    expected = (
        "| gravel | raic_pds | 4 | 3 | 30.0 [15.0, 30.0] | 15.0 [7.5, 15.0] | 10.0 [5.0, 10.0] | 1 "
        "| 12.0 [12.0, 12.0] | 30.0 [30.0, 30.0] |"
    )
    assert expected in text
    assert main([str(run)]) == 0
    assert capsys.readouterr().out == text


def test_a_folder_that_is_not_a_run_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    assert main([str(tmp_path / "missing")]) == 2
    assert "error:" in capsys.readouterr().err
