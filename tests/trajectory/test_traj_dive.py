"""The dive primitive (eqs. 4, 5): s = 0 is PDS, s = 1 is the Bezier with a tangent pitch."""

from __future__ import annotations

import math

import numpy as np
import pytest
from traj_helpers import phase_mask

from excavate.config.experiment import PrimitivesConfig, ScoopConfig
from excavate.trajectory import plan_scoop

START = (0.40, 0.0)


def plane(traj_positions: np.ndarray, scoop: ScoopConfig) -> tuple[np.ndarray, np.ndarray]:
    """(run along the heading from the start, rise above the surface) of world positions."""
    th = scoop.heading_rad
    rel = traj_positions - np.array([START[0], START[1], scoop.surface_z_m])
    return rel[:, 0] * math.cos(th) + rel[:, 1] * math.sin(th), rel[:, 2]


def test_full_dive_is_the_bezier_with_no_straight_drag(paper_scoop: ScoopConfig) -> None:
    s = 1.0
    traj = plan_scoop(paper_scoop, PrimitivesConfig(dive_curve=s), START)
    starts = traj.phase_start_s
    assert starts["drag"] == starts["scoop"]
    assert not phase_mask(traj, "drag").any()
    d, drag = paper_scoop.depth_m, paper_scoop.drag_length_m
    a = d / math.tan(paper_scoop.attack_angle_rad - math.pi / 2)
    run, rise = plane(traj.poses[:, :3, 3], paper_scoop)
    assert rise.min() >= -d - 1e-15
    pen = phase_mask(traj, "penetrate")
    # every penetrate sample lies on B(u) = 2u(1-u) A + u^2 (A + H): solve rise for u, check run
    u = 1.0 - np.sqrt(np.clip(1.0 + rise[pen] / d, 0.0, 1.0))
    np.testing.assert_allclose(run[pen], (2 * u - u * u) * a + u * u * drag, atol=1e-12)
    # and it ends where PDS ends: a + l along the heading at depth d
    sc = phase_mask(traj, "scoop")
    np.testing.assert_allclose(run[sc], a + drag, atol=1e-12)
    np.testing.assert_allclose(rise[sc], -d, atol=1e-15)


def test_full_dive_pitch_is_tangent_to_the_path(paper_scoop: ScoopConfig) -> None:
    traj = plan_scoop(paper_scoop, PrimitivesConfig(dive_curve=1.0), START)
    pen = np.flatnonzero(phase_mask(traj, "penetrate"))
    run, rise = plane(traj.poses[:, :3, 3], paper_scoop)
    slope = np.arctan2(-(rise[pen[2:]] - rise[pen[:-2]]), run[pen[2:]] - run[pen[:-2]])
    np.testing.assert_allclose(traj.rpy_rad[pen[1:-1], 1], slope, atol=2e-4)
    assert traj.rpy_rad[0, 1] == pytest.approx(
        paper_scoop.attack_angle_rad - math.pi / 2, abs=1e-12
    )
    # a descending path has a positive pitch, the horizontal end a zero pitch
    assert np.all(traj.rpy_rad[pen, 1] > 0.0)
    assert traj.rpy_rad[phase_mask(traj, "scoop"), 1][0] == pytest.approx(0.0, abs=1e-3)
    # the scoop x axis is the unit tangent of the path
    velocity = traj.poses[pen[101], :3, 3] - traj.poses[pen[99], :3, 3]
    np.testing.assert_allclose(
        velocity / np.linalg.norm(velocity), traj.poses[pen[100], :3, 0], atol=2e-4
    )


@pytest.mark.parametrize("s", [0.33, 0.66])
def test_partial_dive_shrinks_the_straight_drag(paper_scoop: ScoopConfig, s: float) -> None:
    traj = plan_scoop(paper_scoop, PrimitivesConfig(dive_curve=s), START)
    d, length = paper_scoop.depth_m, paper_scoop.drag_length_m
    a = d / math.tan(paper_scoop.attack_angle_rad - math.pi / 2)
    run, rise = plane(traj.poses[:, :3, 3], paper_scoop)
    drag = phase_mask(traj, "drag")
    starts = traj.phase_start_s
    assert starts["scoop"] - starts["drag"] == pytest.approx(
        (1 - s) * length / paper_scoop.drag_speed_m_s, rel=1e-12
    )
    np.testing.assert_allclose(rise[drag], -d, atol=1e-15)
    t_drag = traj.t_s[drag] - starts["drag"]
    np.testing.assert_allclose(
        run[drag], a + s * length + paper_scoop.drag_speed_m_s * t_drag, atol=1e-12
    )
    np.testing.assert_allclose(
        traj.rpy_rad[drag, 1], (1 - s) * (paper_scoop.attack_angle_rad - math.pi / 2), atol=1e-12
    )
    assert rise.min() >= -d - 1e-15
    assert run[-1] == pytest.approx(a + length, abs=1e-12)


def test_dive_is_continuous_in_s(paper_scoop: ScoopConfig) -> None:
    pds = plan_scoop(paper_scoop, PrimitivesConfig(dive_curve=0.0), START)
    near = plan_scoop(paper_scoop, PrimitivesConfig(dive_curve=1e-7), START)
    n = min(len(pds.t_s), len(near.t_s))
    np.testing.assert_allclose(near.poses[:n], pds.poses[:n], atol=1e-5)


def test_dive_without_drag_is_the_straight_penetration() -> None:
    scoop = ScoopConfig(drag_length_m=0.0)
    pds = plan_scoop(scoop, PrimitivesConfig(), START)
    dive = plan_scoop(scoop, PrimitivesConfig(dive_curve=1.0), START)
    np.testing.assert_array_equal(dive.poses, pds.poses)


def test_dive_speed_stays_within_the_configured_speeds(paper_scoop: ScoopConfig) -> None:
    traj = plan_scoop(paper_scoop, PrimitivesConfig(dive_curve=0.66), START, dt_s=0.002)
    pen = phase_mask(traj, "penetrate")
    speed = np.linalg.norm(np.diff(traj.poses[pen, :3, 3], axis=0), axis=1) / 0.002
    v_p, v_d = paper_scoop.penetrate_speed_m_s, paper_scoop.drag_speed_m_s
    assert speed.max() <= max(v_p, v_d) * (1 + 1e-4)
    assert speed.min() >= min(v_p, v_d) * (1 - 1e-4)
    assert speed[0] == pytest.approx(v_p, rel=1e-3)  # starting down the attack line
    assert speed[-1] == pytest.approx(v_d, rel=1e-2)  # arriving horizontally
