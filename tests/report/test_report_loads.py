"""The loads table: per-scoop median and 95th percentile of the force norm, and the swivel's phase
at the P-stops, checked on scoops whose loads are known by construction."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from report_helpers import Spec, condition_config, scoop_record

from excavate.records import TIMESERIES_COLUMNS, timeseries_csv, write_scoop
from excavate.report.collect import load_runs
from excavate.report.loads import LoadRow, ScoopLoad, load_rows, main, render_markdown

RATE_HZ = 100.0


def known_loads(cut_n: float, swing_n: float) -> bytes:
    """10 s at 100 Hz: penetrate 0-2 s, drag 2-8 s, scoop 8-10 s.

    The first second reads 100 N (left out as the tip meets the surface) and the scoop phase
    200 N (not a loaded phase). From 1 to 8 s (700 samples) the force along x is ``cut_n``,
    except every tenth sample, which reads ``swing_n`` along z: so the median is ``cut_n`` and
    the 95th percentile ``swing_n`` (70 of 700 samples lie above the 90th).
    """
    t = np.arange(0.0, 10.0, 1.0 / RATE_HZ)
    force = np.zeros((len(t), 6))
    force[:, 0] = cut_n
    spikes = (np.arange(len(t)) % 10) == 0
    force[spikes, 0] = 0.0
    force[spikes, 2] = swing_n
    force[t < 1.0, :3] = [100.0, 0.0, 0.0]
    force[t >= 8.0, :3] = [0.0, 0.0, 200.0]
    phases = np.where(t < 2.0, "penetrate", np.where(t < 8.0, "drag", "scoop"))
    pose = np.zeros((len(t), 6))
    rows = np.column_stack([t, pose, pose, pose, pose, force])
    assert rows.shape[1] == len(TIMESERIES_COLUMNS) - 1
    return timeseries_csv(rows, list(phases))


def write_loads_run(folder: Path) -> Path:
    """RAIC + PDS (loads 40 / 50 and 44 / 52 N) and RAIC + swivel (two P-stops) on gravel."""
    pds = Spec("raic_pds", terrain="gravel", controller="raic")
    swivel = Spec(
        "raic_swivel",
        terrain="gravel",
        controller="raic",
        primitives={"swivel_amplitude_rad": 0.589, "swivel_frequency_hz": 0.5},
    )
    config = {"name": "loads", "seed": 1, "trials": 2}
    config["conditions"] = [condition_config(pds), condition_config(swivel)]
    folder.mkdir(parents=True)
    (folder / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False), encoding="utf-8")
    (folder / "meta.json").write_text(json.dumps({"status": "completed"}), encoding="utf-8")
    scoops = [
        (pds, 0, 40.0, 50.0, None),
        (pds, 1, 44.0, 52.0, None),
        # P-stops at 5.5 s (sin(5.5 pi) = -1: an extreme) and 5.0 s (sin(5 pi) = 0: mid-sweep).
        (swivel, 0, 38.0, 61.0, 5.5),
        (swivel, 1, 36.0, 60.5, 5.0),
    ]
    for spec, trial, cut, swing, stop_s in scoops:
        record = scoop_record(
            "loads",
            spec,
            0 if spec is pds else 1,
            trial,
            pstop=stop_s is not None,
            peak_force_n=swing,
            pstop_phase="drag" if stop_s else None,
            pstop_time_s=stop_s,
        )
        write_scoop(folder, record, known_loads(cut, swing))
    return folder


def test_loads_are_the_median_and_95th_percentile_of_the_loaded_phases(tmp_path: Path):
    rows = load_rows(load_runs([write_loads_run(tmp_path / "run")]))
    assert [(r.method, r.scoops, r.pstops) for r in rows] == [
        ("raic_pds", 2, 0),
        ("raic_swivel", 2, 2),
    ]
    pds, swivel = rows
    # The 100 N of the first second and the 200 N of the scoop phase are left out.
    assert [(x.median_n, x.p95_n) for x in pds.loads] == [(40.0, 50.0), (44.0, 52.0)]
    assert [(x.median_n, x.p95_n) for x in swivel.loads] == [(38.0, 61.0), (36.0, 60.5)]
    assert pds.swivel_at_stop == []
    assert swivel.swivel_at_stop == pytest.approx([1.0, 0.0], abs=1e-9)


def test_loads_table_in_markdown(tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    run = write_loads_run(tmp_path / "run")
    text = render_markdown(load_rows(load_runs([run])))
    assert "| gravel | raic_pds | 2 | 0 | 40-44 | 50-52 | - |" in text
    assert "| gravel | raic_swivel | 2 | 2 | 36-38 | 60-61 | 0.50, 50% of 2 |" in text
    assert main([str(run)]) == 0
    assert capsys.readouterr().out == text


def test_a_non_finite_load_is_left_out_of_the_ranges_in_any_order():
    loads = [ScoopLoad(40.0, 50.0), ScoopLoad(float("nan"), float("nan")), ScoopLoad(44.0, 52.0)]
    for order in (loads, loads[::-1], loads[1:] + loads[:1]):
        text = render_markdown([LoadRow("gravel", "raic_pds", 3, 0, order, [])])
        assert "| gravel | raic_pds | 3 | 0 | 40-44 | 50-52 | - |" in text


def test_a_folder_that_is_not_a_run_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    assert main([str(tmp_path / "missing")]) == 2
    assert "error:" in capsys.readouterr().err


def test_a_run_without_scoops_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    run = write_loads_run(tmp_path / "run")
    for path in (run / "scoops").rglob("*.json"):
        path.unlink()
    assert main([str(run)]) == 2
    assert "no scoop recorded yet" in capsys.readouterr().err
