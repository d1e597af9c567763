"""The stiff-push probe (``excavate.backends.sim.probe``) on a small bed."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError

from excavate.backends.sim.probe import (
    NO_PSTOP,
    _pushes,
    _scaled,
    _scaled_primitives,
    load_by_depth,
    penetrate_and_hold,
    stiff_push,
)
from excavate.config.experiment import PAPER_BEST_PRIMITIVES, PrimitivesConfig, ScoopConfig
from excavate.trajectory import plan_scoop

SHORT = ScoopConfig(
    start_points_m=[(0.42, 0.0)], depth_m=0.03, drag_length_m=0.03, attack_angle_rad=5 * math.pi / 6
)


def test_a_push_reads_the_loads_of_both_phases(make_backend):
    backend = make_backend(
        "gravel", NO_PSTOP, servo_lookahead_s=None, joint_stiffness_nm_per_rad=None
    )
    result = stiff_push(backend, trial=0, plan=PrimitivesConfig(), scoop=SHORT)
    assert result.grains == backend.grain_count > 0
    assert result.penetrate_median_n is not None and result.drag_median_n is not None
    # Pushing 3 cm into blocks loads the blade; it is no free-air reading.
    assert result.drag_median_n > 5.0
    assert result.penetrate_peak_n >= result.penetrate_median_n
    # The stiff push takes the tip down to the plan's 3 cm, bin by bin.
    depths = [depth for depth, _ in result.penetrate_by_depth_n]
    assert depths[0] == pytest.approx(0.01) and depths[-1] == pytest.approx(0.03)
    assert result.simulated_s > 0.6  # penetrate 0.035 m at 0.04 m/s, then 0.03 m at 0.05 m/s


def test_a_scaled_push_covers_the_same_path_at_the_scaled_speeds():
    half = _scaled(SHORT, 0.5)
    assert half.penetrate_speed_m_s == pytest.approx(SHORT.penetrate_speed_m_s / 2)
    assert half.drag_speed_m_s == pytest.approx(SHORT.drag_speed_m_s / 2)
    full_plan, half_plan = (
        plan_scoop(scoop, PrimitivesConfig(), scoop.start_points_m[0]).phase_start_s
        for scoop in (SHORT, half)
    )
    for phase, following in (("penetrate", "drag"), ("drag", "scoop")):
        full_s = full_plan[following] - full_plan[phase]
        assert half_plan[following] - half_plan[phase] == pytest.approx(2 * full_s, rel=1e-6)
    with pytest.raises(ValidationError):
        _scaled(SHORT, 10.0)  # 0.4 m/s: above the config's 0.25 m/s


def test_pds_and_the_primitives_are_pushed_at_every_speed():
    assert _pushes(pds_only=True, scales=[1.0, 0.25]) == [(False, 1.0), (False, 0.25)]
    assert _pushes(pds_only=False, scales=[1.0, 0.5]) == [
        (False, 1.0),
        (False, 0.5),
        (True, 1.0),
        (True, 0.5),
    ]


def test_a_scaled_primitives_push_takes_the_same_poses_at_the_same_places_later():
    plan = PAPER_BEST_PRIMITIVES
    full = plan_scoop(SHORT, plan, SHORT.start_points_m[0])
    half = plan_scoop(_scaled(SHORT, 0.5), _scaled_primitives(plan, 0.5), SHORT.start_points_m[0])
    assert _scaled_primitives(plan, 0.5).swivel_frequency_hz == pytest.approx(0.25)
    # Through the penetration and the drag (the phases a push covers), sample i of the
    # full-speed plan is sample 2i of the half-speed one: the same pose.
    n = int(round(full.phase_start_s["scoop"] / 0.002))
    assert half.phase_start_s["scoop"] == pytest.approx(2 * full.phase_start_s["scoop"])
    for i in (n // 3, n // 2, n):
        np.testing.assert_allclose(half.poses[2 * i], full.poses[i], atol=1e-9)
    np.testing.assert_allclose(half.rpy_rad[: 2 * n + 1 : 2], full.rpy_rad[: n + 1], atol=1e-9)


def test_a_hold_reads_the_load_at_the_stop_and_in_each_window_it_covers(make_backend):
    backend = make_backend(
        "gravel", NO_PSTOP, servo_lookahead_s=None, joint_stiffness_nm_per_rad=None
    )
    hold = penetrate_and_hold(backend, trial=0, hold_s=0.5, scoop=SHORT)
    assert hold.stop_n > 5.0  # 3 cm into blocks
    assert [(a, b) for a, b, _ in hold.held_n] == [(0.0, 0.1), (0.1, 0.5)]
    assert all(n >= 0.0 for _, _, n in hold.held_n)
    # Rigid joints: the held tip stays within a few mm of where it stopped (the joint motors give
    # about 1 mm under 100 N), so what the hold shows is the bed's load, not the arm's.
    assert hold.tip_drift_mm < 3.0


def test_the_penetration_load_is_binned_by_the_tips_depth():
    depths = np.array([-0.004, 0.002, 0.008, 0.010, 0.013, 0.019, 0.0345])
    forces = np.array([50.0, 1.0, 3.0, 5.0, 10.0, 20.0, 40.0])
    # Above the surface is left out; (0, 1] cm: 1, 3, 5 N; (1, 2] cm: 10, 20 N; (3, 4] cm: 40 N.
    assert load_by_depth(forces, depths) == ((0.01, 3.0), (0.02, 15.0), (0.04, 40.0))
