"""Plan CSV and figure export."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from excavate.config.experiment import PrimitivesConfig, ScoopConfig
from excavate.trajectory import plan_scoop
from excavate.trajectory.export import plot_plan, write_plan_csv

COLUMNS = ["t_s", "phase", "x_m", "y_m", "z_m", "roll_rad", "pitch_rad", "yaw_rad"]


@pytest.fixture(scope="module")
def traj():
    prims = PrimitivesConfig(
        swivel_amplitude_rad=math.pi / 8, twist_amplitude_rad=math.pi / 12, dive_curve=0.66
    )
    return plan_scoop(ScoopConfig(heading_rad=0.4), prims, (0.4, 0.08))


def test_csv_columns_and_values(traj, tmp_path: Path) -> None:
    path = tmp_path / "plan.csv"
    write_plan_csv(traj, path)
    with path.open(newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == COLUMNS
    body = rows[1:]
    assert len(body) == len(traj.t_s)
    assert [r[1] for r in body] == [traj.phase_at(i) for i in range(len(traj.t_s))]
    values = np.array([[float(v) for i, v in enumerate(r) if i != 1] for r in body])
    np.testing.assert_array_equal(values[:, 0], traj.t_s)
    np.testing.assert_array_equal(values[:, 1:4], traj.poses[:, :3, 3])
    np.testing.assert_array_equal(values[:, 4:7], traj.rpy_rad)


@pytest.mark.parametrize("suffix", [".png", ".pdf"])
def test_plot_is_written(traj, tmp_path: Path, suffix: str) -> None:
    path = tmp_path / f"plan{suffix}"
    plot_plan(traj, path, title="test plan")
    data = path.read_bytes()
    assert len(data) > 1000
    assert data.startswith(b"\x89PNG" if suffix == ".png" else b"%PDF")


def test_plot_of_a_plan_without_drag_phase(tmp_path: Path) -> None:
    traj = plan_scoop(ScoopConfig(), PrimitivesConfig(dive_curve=1.0), (0.4, 0.0))
    path = tmp_path / "dive.png"
    plot_plan(traj, path)
    assert path.stat().st_size > 1000
