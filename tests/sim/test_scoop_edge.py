"""The scoop's cutting edge: square, or sharpened with a bevel on its underside."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest

from excavate.backends.base import ScoopSetup
from excavate.backends.sim.scoop import ScoopGeometry, edge_bevel_vertices, scoop_parts
from excavate.backends.sim.world import GRAIN_GROUP
from excavate.config.experiment import PStopLimits
from excavate.config.sim import CONTROL_PERIOD_S
from excavate.geometry import pose_from_xyz_rpy

from .paths import pds_region

BEVEL_RAD = math.radians(30.0)


def test_a_square_edge_is_the_full_plate_and_a_bevel_a_wedge_in_front_of_it():
    square = ScoopGeometry()
    plate = scoop_parts(square)[0]
    assert edge_bevel_vertices(square) is None
    assert plate.center[0] + plate.half_extents[0] == pytest.approx(0.0)
    assert plate.center[0] - plate.half_extents[0] == pytest.approx(-square.length_m)

    sharp = ScoopGeometry(edge_bevel_rad=BEVEL_RAD)
    plate = scoop_parts(sharp)[0]
    wedge = edge_bevel_vertices(sharp)
    t = sharp.thickness_m
    assert sharp.bevel_length_m == pytest.approx(t / math.tan(BEVEL_RAD))
    # The plate stops where the wedge begins; together they still span the plate's length.
    assert plate.center[0] + plate.half_extents[0] == pytest.approx(-sharp.bevel_length_m)
    assert plate.center[0] - plate.half_extents[0] == pytest.approx(-sharp.length_m)
    assert wedge[:, 0].min() == pytest.approx(-sharp.bevel_length_m)
    # Sharp at the tip, on the plate's top face; as thick as the plate where it meets it.
    tip_points = wedge[np.isclose(wedge[:, 0], 0.0)]
    np.testing.assert_allclose(tip_points[:, 2], 0.0)
    assert np.ptp(wedge[:, 2]) == pytest.approx(t)
    np.testing.assert_allclose(np.abs(wedge[:, 1]), sharp.width_m / 2 + t)


@pytest.mark.parametrize("angle", [0.0, -0.1, math.pi / 2])
def test_a_bevel_angle_outside_0_to_90_degrees_is_refused(angle):
    with pytest.raises(ValueError, match="edge_bevel_rad"):
        ScoopGeometry(edge_bevel_rad=angle)


def _push_edge_into_a_block(backend) -> np.ndarray:
    """Drive the level scoop (bowl up) at 1 cm/s along its axis into a fixed, frictionless block
    whose top is half the sheet's thickness above the plate's underside; return the wrist force
    (world frame) when the load first exceeds 5 N."""
    start = pose_from_xyz_rpy([0.45, 0.0, 0.2], 0.0, 0.0, 0.0)
    backend.prepare_scoop(ScoopSetup(start, 1, 0, "test", pds_region((0.45, 0.0), drag_m=0.05)))
    cid, arm = backend._cid, backend._arm
    g = backend.geometry
    half = np.array([0.02, 0.06, 0.02])
    top_z = 0.2 - g.thickness_m / 2
    centre = [0.45 + 0.01 + half[0], 0.0, top_z - half[2]]
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half.tolist(), physicsClientId=cid)
    block = p.createMultiBody(0, shape, basePosition=centre, physicsClientId=cid)
    p.setCollisionFilterGroupMask(block, -1, GRAIN_GROUP, -1, physicsClientId=cid)
    p.changeDynamics(block, -1, lateralFriction=0.0, physicsClientId=cid)
    p.changeDynamics(arm, 7, lateralFriction=0.0, physicsClientId=cid)
    for i in range(1, 1500):
        target = start.copy()
        target[0, 3] += 0.01 * CONTROL_PERIOD_S * i
        backend.command(target)
        if np.linalg.norm(backend.raw_wrench[:3]) > 5.0:
            return backend.raw_wrench[:3].copy()
    raise AssertionError("the edge never met the block")


def test_a_square_edge_meets_a_block_head_on_and_a_bevel_rides_onto_it(make_backend):
    """Below the plate's top face a square edge can only push a grain along the scoop's axis; the
    bevel's face pushes it down and forward, so the scoop is pushed up, at the bevel's angle from
    the vertical."""
    limits = PStopLimits(force_n=1000, torque_nm=200)
    square = _push_edge_into_a_block(make_backend("pebbles", limits, servo_lookahead_s=None))
    assert square[0] < 0.0
    assert abs(square[2]) < 0.1 * abs(square[0])

    sharp = make_backend("pebbles", limits, servo_lookahead_s=None, scoop_edge_bevel_rad=BEVEL_RAD)
    bevel = _push_edge_into_a_block(sharp)
    assert bevel[2] > 0.0 > bevel[0]
    assert math.atan2(-bevel[0], bevel[2]) == pytest.approx(BEVEL_RAD, abs=math.radians(5.0))
