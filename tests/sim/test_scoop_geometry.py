"""The scoop's collision boxes and bowl test, rectangular and with tapered side walls."""

from __future__ import annotations

import numpy as np
import pytest

from excavate.backends.sim.scoop import ScoopGeometry, flange_to_tip, points_in_bowl, scoop_parts
from excavate.backends.sim.ur5e_model import ur5e_scoop_urdf
from excavate.config.sim import SimBackendConfig

RECTANGULAR = ScoopGeometry()
TAPERED = ScoopGeometry(wall_front_height_m=0.0)


def _side_wall_boxes(g: ScoopGeometry):
    """The boxes whose centre lies on a side wall's plane (|y| = W/2 + t/2)."""
    wall_y = g.width_m / 2 + g.thickness_m / 2
    return [b for b in scoop_parts(g) if abs(abs(b.center[1]) - wall_y) < 1e-12]


def _top_and_bottom(box) -> tuple[float, float]:
    return box.center[2] + box.half_extents[2], box.center[2] - box.half_extents[2]


def test_rectangular_walls_are_one_full_height_box_each():
    walls = _side_wall_boxes(RECTANGULAR)
    assert len(walls) == 2
    for box in walls:
        assert _top_and_bottom(box) == pytest.approx((RECTANGULAR.wall_height_m, 0.0))
        assert box.half_extents[0] == pytest.approx(RECTANGULAR.length_m / 2)
    assert RECTANGULAR.bowl_volume_cm3 == pytest.approx(7 * 7.5 * 4)


def test_null_front_height_keeps_the_old_scoop_exactly():
    """The default must build the very URDF the calibration runs used (same boxes, same text)."""
    explicit = ScoopGeometry(wall_front_height_m=None, wall_steps=3)
    assert scoop_parts(explicit) == scoop_parts(RECTANGULAR)
    assert ur5e_scoop_urdf(explicit) == ur5e_scoop_urdf(RECTANGULAR)


def test_tapered_wall_is_a_staircase_rising_from_the_edge_to_the_heel():
    g = TAPERED
    walls = _side_wall_boxes(g)
    assert len(walls) == 2 * g.wall_steps
    left = sorted((b for b in walls if b.center[1] > 0), key=lambda b: -b.center[0])
    heights = [_top_and_bottom(b)[0] for b in left]
    assert all(_top_and_bottom(b)[1] == pytest.approx(0.0) for b in left)  # on the plate
    assert np.all(np.diff(heights) > 0)  # lowest at the cutting edge
    # each step as high as the slope at its middle, so the steps straddle the slope line
    for box, h in zip(left, heights, strict=True):
        assert h == pytest.approx(float(g.side_wall_height_m(box.center[0])))
    # the steps tile the plate's length without gaps or overlaps
    fronts = [b.center[0] + b.half_extents[0] for b in left]
    backs = [b.center[0] - b.half_extents[0] for b in left]
    assert fronts[0] == pytest.approx(0.0) and backs[-1] == pytest.approx(-g.length_m)
    assert np.allclose(backs[:-1], fronts[1:])
    assert g.bowl_volume_cm3 == pytest.approx(7 * 7.5 * 4 / 2)


def test_bowl_test_follows_the_tapered_rim():
    """A grain over the low front of a tapered wall is not held; the same over the heel is."""
    low_front = np.array([[-0.005, 0.0, 0.02]])
    high_back = np.array([[-0.065, 0.0, 0.02]])
    assert points_in_bowl(low_front, RECTANGULAR, 0.0, 0.0).all()
    assert not points_in_bowl(low_front, TAPERED, 0.0, 0.0).any()
    assert points_in_bowl(high_back, TAPERED, 0.0, 0.0).all()
    assert float(TAPERED.side_wall_height_m(-0.035)) == pytest.approx(0.02)


def test_config_front_height_is_bounded_by_the_wall():
    assert SimBackendConfig().scoop_wall_front_height_m is None
    assert SimBackendConfig(scoop_wall_front_height_m=0.0).scoop_wall_front_height_m == 0.0
    with pytest.raises(ValueError, match="scoop_wall_front_height_m"):
        SimBackendConfig(scoop_wall_front_height_m=0.05)
    taller = SimBackendConfig(scoop_wall_height_m=0.06, scoop_wall_front_height_m=0.05)
    assert taller.scoop_wall_front_height_m == 0.05


def test_a_taller_heel_deepens_the_bowl_but_keeps_the_tool_frame():
    """Taller walls add volume at the heel; the handle's mount, hence the TCP, stays put."""
    tall = ScoopGeometry(wall_height_m=0.06, wall_front_height_m=0.0)
    assert tall.bowl_volume_cm3 == pytest.approx(7 * 7.5 * 6 / 2)
    np.testing.assert_allclose(flange_to_tip(tall), flange_to_tip(RECTANGULAR))
    (back_wall,) = [
        b
        for b in scoop_parts(tall)
        if b.center[0] == pytest.approx(-tall.length_m - tall.thickness_m / 2)
    ]
    assert _top_and_bottom(back_wall) == pytest.approx((0.06, 0.0))
    heel_step = min(_side_wall_boxes(tall), key=lambda b: b.center[0])
    assert _top_and_bottom(heel_step)[0] == pytest.approx(0.06 * (1 - 0.5 / tall.wall_steps))
    # a grain 5 cm up at the heel is held by the tall bowl, not by the 4 cm one
    heel_grain = np.array([[-0.065, 0.0, 0.05]])
    assert points_in_bowl(heel_grain, tall, 0.0, 0.0).all()
    assert not points_in_bowl(heel_grain, TAPERED, 0.0, 0.0).any()
