"""Where on the scoop the bed pushes: contacts split by part of the scoop."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from excavate.backends.sim.contacts import PARTS, scoop_part, write_series
from excavate.backends.sim.scoop import ScoopGeometry
from excavate.config.experiment import PStopLimits

from .plate import press_on_a_rigid_plate

G = ScoopGeometry()


@pytest.mark.parametrize(
    ("point", "part"),
    [
        ((-0.002, 0.0, -0.002), "edge"),  # just behind the cutting edge, under the plate
        ((-0.035, 0.0, -0.002), "bottom_under"),
        ((-0.035, 0.01, 0.002), "bottom_inside"),
        ((-0.035, 0.01, -1e-4), "bottom_inside"),  # a grain resting inside, 0.1 mm into the plate
        ((-0.035, G.width_m / 2, 0.02), "side"),
        ((-0.035, -G.width_m / 2 - 0.002, 0.02), "side"),
        ((-G.length_m, 0.0, 0.02), "back"),
        ((-G.length_m - 0.01, 0.0, G.wall_height_m + 0.05), "handle"),
    ],
)
def test_contact_points_are_assigned_to_the_part_they_touch(point, part):
    assert scoop_part(np.array(point), G) == part


def test_a_press_on_a_plate_loads_the_underside_and_the_parts_sum_to_the_wrist_reading(
    make_backend,
):
    """On a frictionless plate every contact force is a normal force, so the parts' sum is the
    whole load the wrist reads, and it pushes up on the scoop's underside and edge."""
    backend = make_backend(
        "pebbles", PStopLimits(force_n=1000, torque_nm=200), servo_lookahead_s=None
    )
    press_on_a_rigid_plate(backend, 0.0002, periods=1000)
    loads = backend.loads_by_part()
    assert set(loads) == set(PARTS)
    total = sum(loads.values())
    wrist = backend.raw_wrench[:3]
    np.testing.assert_allclose(total, wrist, atol=0.05 * np.linalg.norm(wrist))
    underneath = loads["bottom_under"] + loads["edge"]
    assert underneath[2] > 0.95 * total[2] > 0
    for part in ("bottom_inside", "side", "back", "handle"):
        assert np.linalg.norm(loads[part]) < 0.05 * np.linalg.norm(total)


def test_the_series_holds_each_periods_wrist_and_part_loads(tmp_path):
    parts = {part: np.array([k, -k, 2 * k], dtype=float) for k, part in enumerate(PARTS)}
    samples = [
        (0.002, False, np.array([1.0, 2.0, 3.0]), parts, np.zeros(3)),
        (0.004, True, np.array([4.0, 5.0, 6.0]), parts, np.zeros(3)),
    ]
    path = tmp_path / "loads.csv"
    write_series(path, samples)
    rows = list(csv.DictReader(path.open()))
    assert [row["t_s"] for row in rows] == ["0.002", "0.004"]
    assert [row["pstop"] for row in rows] == ["0", "1"]
    assert float(rows[1]["wrist_z_n"]) == 6.0
    assert float(rows[0]["back_y_n"]) == -PARTS.index("back")
    assert len(rows[0]) == 2 + 3 * (1 + len(PARTS))
