"""Where on the scoop the bed pushes: contacts split by part of the scoop."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from excavate.backends.sim.contacts import (
    PARTS,
    GrainContact,
    edge_load_per_grain,
    hold_windows,
    main,
    scoop_part,
    scoop_point_speed_m_s,
    write_grains,
    write_series,
)
from excavate.backends.sim.scoop import ScoopGeometry
from excavate.config.experiment import PStopLimits

from .plate import press_on_a_rigid_plate

G = ScoopGeometry()
PAPER_ABLATION = Path(__file__).resolve().parents[2] / "configs" / "paper_ablation.yaml"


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


def test_each_contact_on_the_plate_is_listed_with_what_its_body_rests_on(make_backend):
    """The plate is a body of its own, not a grain, resting on nothing: every contact on the
    scoop is the plate's, their normal forces add up to the wrist's vertical load, and the plate
    has no other contacts and does not move."""
    backend = make_backend(
        "pebbles", PStopLimits(force_n=1000, torque_nm=200), servo_lookahead_s=None
    )
    press_on_a_rigid_plate(backend, 0.0002, periods=1000)
    contacts = backend.grain_contacts()
    assert contacts
    (plate,) = {c.grain for c in contacts}
    assert plate not in backend.grain_sizes_m()
    assert sum(c.normal_n for c in contacts) == pytest.approx(backend.raw_wrench[2], rel=0.05)
    assert {c.part for c in contacts} <= {"edge", "bottom_under"}
    assert all(c.support_count == 0 and c.support_n == 0.0 and not c.on_box for c in contacts)
    assert all(c.speed_m_s == 0.0 and c.spin_rad_s == 0.0 for c in contacts)


def test_the_edge_load_is_summed_per_grain_and_written_per_contact(tmp_path):
    def contact(grain: int, part: str, normal_n: float) -> GrainContact:
        return GrainContact(grain, part, (0.0, 0.01, 0.0), normal_n, 5.0, 3, grain == 2, 0.002, 1.5)

    contacts = [contact(1, "edge", 10.0), contact(1, "edge", 5.0), contact(2, "side", 7.0)]
    contacts.append(contact(2, "edge", 1.0))
    assert edge_load_per_grain(contacts) == {1: 15.0, 2: 1.0}
    path = tmp_path / "grains.csv"
    write_grains(path, [0.5, 0.502], [contacts, contacts[:1]], {1: 0.05})
    rows = list(csv.DictReader(path.open()))
    assert len(rows) == 5
    assert (rows[0]["t_s"], rows[0]["grain"], rows[0]["size_mm"]) == ("0.500", "1", "50.0")
    assert (rows[2]["part"], rows[2]["on_box"], rows[2]["size_mm"]) == ("side", "1", "0.0")
    assert (rows[4]["t_s"], rows[4]["y_mm"], rows[4]["speed_mm_s"]) == ("0.502", "10.0", "2.0")
    assert rows[4]["spin_rad_s"] == "1.500"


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


def test_hold_windows_read_the_tip_s_speed_depth_and_the_spring_s_stretch():
    """A tip at 10 mm/s along x that stops at the freeze, 5 cm behind a held attractor, 3 cm deep
    under a 0.1 m surface: the windows before the freeze read 10 mm/s, those after 0."""
    dt, hold_from = 0.002, 200
    n = 400
    rows = np.zeros((n, 31))
    rows[:, 0] = np.arange(n) * dt
    rows[:, 19] = 0.01 * np.minimum(np.arange(n), hold_from) * dt  # measured x
    rows[:, 21] = 0.07  # measured z
    rows[:, 13], rows[:, 15] = rows[:, 19], 0.07  # the command on the tip
    rows[:, 7] = rows[:, 19] + 0.05  # attractor x, 5 cm ahead
    rows[:, 9] = 0.04  # ... and 3 cm below
    rows[:, 25], rows[:, 27] = -37.5, 22.5
    windows = hold_windows(rows, hold_from, surface_z_m=0.10)
    assert [w["t_s"] for w in windows] == pytest.approx([0.2, 0.3, 0.4, 0.5, 0.6, 0.7])
    assert [w["tip_speed_x_mm_s"] for w in windows] == pytest.approx([10, 10, 0, 0, 0, 0])
    for w in windows:
        assert (w["depth_cm"], w["spring_x_cm"], w["spring_z_cm"]) == pytest.approx((3, 5, -3))
        assert (w["force_x_n"], w["force_z_n"]) == pytest.approx((-37.5, 22.5))


@pytest.mark.parametrize(
    ("options", "message"),
    [
        (["--freeze-attractor-at-s", "99"], "is after the scoop's end (11.92 s)"),
        (["--freeze-attractor-at-s", "4", "--hold-s", "0"], "must be positive"),
        (["--at-s", "4"], "--at-s needs --grains"),
    ],
)
def test_a_replay_option_that_cannot_hold_is_refused_before_any_bed_is_poured(
    options, message, capsys, monkeypatch
):
    def no_backend(*args, **kwargs):
        raise AssertionError("a backend was made")

    monkeypatch.setattr("excavate.backends.make_backend", no_backend)
    with pytest.raises(SystemExit) as exit_info:
        main([str(PAPER_ABLATION), "--condition", "6", *options])
    assert exit_info.value.code == 2
    assert message in capsys.readouterr().err


def test_the_edge_s_end_moves_with_the_swivel_while_the_tip_stands_still():
    """The swivel turns the scoop about the vertical through the tip: at 1 rad/s the tip stays put
    and the edge's end, 37.5 mm across, moves at about 37.5 mm/s (the chord over 0.1 s)."""
    dt = 0.002
    t = np.arange(0, 0.2 + dt / 2, dt)
    rows = np.zeros((len(t), 31))
    rows[:, 0] = t
    rows[:, 19:22] = (0.4, 0.0, 0.1)
    rows[:, 24] = 1.0 * t  # the rotation vector about z
    assert scoop_point_speed_m_s(rows, 0.05, 0.15, (0.0, 0.0, 0.0)) == pytest.approx(0.0, abs=1e-12)
    chord = 2 * 0.0375 * np.sin(0.1 / 2) / 0.1
    assert scoop_point_speed_m_s(rows, 0.05, 0.15, (0.0, 0.0375, 0.0)) == pytest.approx(chord)
    rows[:, 19] += 0.02 * t  # and the tip along x at 20 mm/s
    assert scoop_point_speed_m_s(rows, 0.05, 0.15, (0.0, 0.0, 0.0)) == pytest.approx(0.02)
