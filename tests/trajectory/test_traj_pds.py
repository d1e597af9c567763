"""Plain PDS (paper eq. 1): s = 0 and zero amplitudes, checked against hand computations."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from traj_helpers import PAPER_ATTACK_PITCH, phase_mask

from excavate.config.experiment import PrimitivesConfig, ScoopConfig
from excavate.geometry import rpy_to_matrix
from excavate.trajectory import PHASES, plan_scoop
from excavate.trajectory.pds import attack_pitch_rad

START = (0.4, -0.08)


def hand_pds_position(scoop: ScoopConfig, t: float) -> np.ndarray:
    """The PDS tip position at time t, computed directly from the definitions."""
    p = np.array([START[0], START[1], scoop.surface_z_m])
    pitch = scoop.attack_angle_rad - math.pi / 2
    th = scoop.heading_rad
    axis = np.array(
        [math.cos(th) * math.cos(pitch), math.sin(th) * math.cos(pitch), -math.sin(pitch)]
    )
    heading = np.array([math.cos(th), math.sin(th), 0.0])
    t1 = scoop.depth_m / math.sin(pitch) / scoop.penetrate_speed_m_s
    t2 = t1 + scoop.drag_length_m / scoop.drag_speed_m_s
    t3 = t2 + scoop.scoop_duration_s
    drag_start = p + axis * scoop.penetrate_speed_m_s * t1
    if t < t1:
        return p + axis * scoop.penetrate_speed_m_s * t
    if t < t2:
        return drag_start + heading * scoop.drag_speed_m_s * (t - t1)
    end = drag_start + heading * scoop.drag_length_m
    if t < t3:
        return end
    return end + np.array([0.0, 0.0, scoop.lift_speed_m_s * (t - t3)])


def test_paper_attack_angle_maps_to_60_degrees_tip_down() -> None:
    assert attack_pitch_rad(5 * math.pi / 6) == pytest.approx(math.pi / 3, abs=1e-15)
    R = rpy_to_matrix(0.0, math.pi / 3, 0.0)
    assert R[2, 0] == pytest.approx(-math.sin(math.pi / 3))  # the scoop x axis points down
    with pytest.raises(ValueError):
        attack_pitch_rad(math.pi / 3)


def test_pds_matches_hand_computation(
    paper_scoop: ScoopConfig, no_primitives: PrimitivesConfig
) -> None:
    traj = plan_scoop(paper_scoop, no_primitives, START)
    t1 = paper_scoop.depth_m / math.sin(PAPER_ATTACK_PITCH) / paper_scoop.penetrate_speed_m_s
    assert traj.phase_start_s["drag"] == pytest.approx(t1, rel=1e-12)
    for i in (0, 1, 17, 500, 1011, 1500, 2000, 3600, 4000, 4400, len(traj.t_s) - 1):
        expected = hand_pds_position(paper_scoop, float(traj.t_s[i]))
        np.testing.assert_allclose(traj.poses[i, :3, 3], expected, atol=1e-12)


def test_pds_orientation(paper_scoop: ScoopConfig, no_primitives: PrimitivesConfig) -> None:
    traj = plan_scoop(paper_scoop, no_primitives, START)
    before_scoop = phase_mask(traj, "penetrate") | phase_mask(traj, "drag")
    attack_pitch = paper_scoop.attack_angle_rad - math.pi / 2
    assert attack_pitch == pytest.approx(PAPER_ATTACK_PITCH, abs=1e-15)
    assert np.all(traj.rpy_rad[before_scoop, 1] == attack_pitch)  # held exactly
    assert np.all(traj.rpy_rad[:, 0] == 0.0)
    assert np.all(traj.rpy_rad[:, 2] == paper_scoop.heading_rad)
    # tip first: during the penetration the tip moves along the scoop's x axis
    pen = np.flatnonzero(phase_mask(traj, "penetrate"))
    velocity = traj.poses[pen[10], :3, 3] - traj.poses[pen[9], :3, 3]
    np.testing.assert_allclose(
        velocity / np.linalg.norm(velocity), traj.poses[pen[9], :3, 0], atol=1e-12
    )


def test_depth_drag_closing_and_end_height(
    paper_scoop: ScoopConfig, no_primitives: PrimitivesConfig
) -> None:
    traj = plan_scoop(paper_scoop, no_primitives, START)
    z = traj.poses[:, 2, 3]
    surface, d = paper_scoop.surface_z_m, paper_scoop.depth_m
    assert z.min() == pytest.approx(surface - d, abs=1e-15)
    np.testing.assert_allclose(
        z[phase_mask(traj, "drag") | phase_mask(traj, "scoop")], surface - d, atol=1e-15
    )
    # the straight drag: from the drag-start point (hand-computed) to the held scoop position
    drag_start = hand_pds_position(paper_scoop, traj.phase_start_s["drag"])
    scoop_pos = traj.poses[phase_mask(traj, "scoop")][0, :3, 3]
    assert np.linalg.norm(scoop_pos - drag_start) == pytest.approx(
        paper_scoop.drag_length_m, abs=1e-12
    )
    drag_time = traj.phase_start_s["scoop"] - traj.phase_start_s["drag"]
    assert drag_time == pytest.approx(
        paper_scoop.drag_length_m / paper_scoop.drag_speed_m_s, rel=1e-12
    )
    assert traj.rpy_rad[-1, 1] == paper_scoop.closing_angle_rad
    assert np.all(traj.rpy_rad[phase_mask(traj, "lift"), 1] == paper_scoop.closing_angle_rad)
    assert z[-1] == pytest.approx(surface + paper_scoop.lift_height_m, abs=1e-12)
    np.testing.assert_allclose(traj.poses[-1, :2, 3], scoop_pos[:2], atol=1e-15)  # a vertical lift


def test_scoop_phase_rotates_about_the_tip_linearly(
    paper_scoop: ScoopConfig, no_primitives: PrimitivesConfig
) -> None:
    traj = plan_scoop(paper_scoop, no_primitives, START)
    sc = phase_mask(traj, "scoop")
    tau = (traj.t_s[sc] - traj.phase_start_s["scoop"]) / paper_scoop.scoop_duration_s
    expected = PAPER_ATTACK_PITCH + (paper_scoop.closing_angle_rad - PAPER_ATTACK_PITCH) * tau
    np.testing.assert_allclose(traj.rpy_rad[sc, 1], expected, atol=1e-12)
    assert np.ptp(traj.poses[sc, :3, 3], axis=0).max() == 0.0


def test_time_grid_and_phases(paper_scoop: ScoopConfig, no_primitives: PrimitivesConfig) -> None:
    traj = plan_scoop(paper_scoop, no_primitives, START, dt_s=0.002)
    starts = traj.phase_start_s
    assert list(starts) == [*PHASES, "end"]
    assert list(starts.values()) == sorted(starts.values())
    assert traj.t_s[0] == 0.0 and traj.t_s[-1] == starts["end"] == traj.duration_s
    np.testing.assert_allclose(np.diff(traj.t_s)[:-1], 0.002, rtol=1e-9)
    assert 0.0 < traj.t_s[-1] - traj.t_s[-2] <= 0.002 * (1 + 1e-6)
    np.testing.assert_array_equal(traj.t_s[:-1], np.arange(len(traj.t_s) - 1) * 0.002)
    for k, name in enumerate(PHASES):
        inside = (traj.t_s >= starts[name]) & (traj.t_s < list(starts.values())[k + 1])
        assert np.all(traj.phase_index[inside] == k)
    assert traj.phase_at(0) == "penetrate" and traj.phase_at(-1) == "lift"
    assert traj.phase_index.dtype == np.int8


def test_rotations_follow_the_geometry_convention(paper_scoop: ScoopConfig) -> None:
    prims = PrimitivesConfig(swivel_amplitude_rad=0.5, twist_amplitude_rad=0.4, dive_curve=0.5)
    traj = plan_scoop(paper_scoop, prims, START)
    for i in range(0, len(traj.t_s), 97):
        np.testing.assert_allclose(
            traj.poses[i, :3, :3], rpy_to_matrix(*traj.rpy_rad[i]), atol=1e-14
        )
    np.testing.assert_array_equal(
        traj.poses[:, 3, :], np.tile([0.0, 0.0, 0.0, 1.0], (len(traj.t_s), 1))
    )


def test_region_and_immutability(paper_scoop: ScoopConfig, no_primitives: PrimitivesConfig) -> None:
    traj = plan_scoop(paper_scoop, no_primitives, START)
    x0, x1, y0, y1 = traj.region_xy_m(margin_m=0.01)
    xy = traj.poses[:, :2, 3]
    assert (x0, x1, y0, y1) == pytest.approx(
        (xy[:, 0].min() - 0.01, xy[:, 0].max() + 0.01, xy[:, 1].min() - 0.01, xy[:, 1].max() + 0.01)
    )
    with pytest.raises(ValueError):
        traj.poses[0, 0, 0] = 2.0


def test_planning_a_ten_second_scoop_is_fast() -> None:
    scoop = ScoopConfig()  # ~12 s at 500 Hz
    prims = PrimitivesConfig(swivel_amplitude_rad=0.3, twist_amplitude_rad=0.2, dive_curve=0.66)
    best = math.inf
    for _ in range(5):
        start = time.perf_counter()
        traj = plan_scoop(scoop, prims, START)
        best = min(best, time.perf_counter() - start)
    assert traj.duration_s > 10.0
    assert best < 0.05
