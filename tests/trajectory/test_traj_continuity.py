"""Continuity for random parameters: no step moves or turns more than the configured rates allow.

Translation: at most ``max(v_p, v_d, v_lift) dt`` per step (the dive is retimed to stay within the
penetrate and drag speeds). Rotation: at most the sum of the largest yaw, pitch and roll rates
times dt, where the rates come from the configuration: ``2 pi f A`` for the oscillations,
``A / T_scoop`` and ``|beta - pitch(t2)| / T_scoop`` in the scoop phase, and for the dive pitch an
independent bound from the Bezier geometry (derived in the test below).
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from traj_helpers import step_rotation_rad

from excavate.config.experiment import PrimitivesConfig, ScoopConfig
from excavate.trajectory import plan_scoop

REL_TOL = 1e-3
STRAIGHT_BELOW = 1e-7  # documented: a dive with s l below 1e-7 |A| is the straight line


def is_straight(scoop: ScoopConfig, s: float) -> bool:
    """Whether the dive segment degenerates to the straight attack line."""
    pitch_a = scoop.attack_angle_rad - math.pi / 2
    return s * scoop.drag_length_m < STRAIGHT_BELOW * scoop.depth_m / math.sin(pitch_a)


def dive_pitch_rate_bound(scoop: ScoopConfig, s: float) -> float:
    """Upper bound of |d pitch/dt| on the dive segment, from the curve's geometry alone.

    Pitch = (1 - s) pitch_a + s gamma(u), gamma the tangent angle of the Bezier with
    B'(u) = 2 W(u), W = (1 - u) A + u H, A = (a, -d), H = (s l, 0). Then
    |d gamma/du| = |A x H| / |W|^2 = d s l / |W|^2, and du/dt = v / |P'| with
    |P'| >= (1 - s) |Q'| cos(pitch_a) + 2 s |W| (both parts of P' lie within pitch_a of W),
    |Q'| = |A| + s l and v <= max(v_p, v_d).
    """
    L = s * scoop.drag_length_m
    d = scoop.depth_m
    pitch_a = scoop.attack_angle_rad - math.pi / 2
    a = d / math.tan(pitch_a)
    if is_straight(scoop, s):
        return 0.0
    u = np.linspace(0.0, 1.0, 20001)
    W = np.hypot((1 - u) * a + u * L, (1 - u) * d)
    q_len = math.hypot(a, d) + L
    v = max(scoop.penetrate_speed_m_s, scoop.drag_speed_m_s)
    rate = s * d * L / W**2 * v / ((1 - s) * q_len * math.cos(pitch_a) + 2 * s * W)
    return float(rate.max()) * 1.01


scoops = st.builds(
    ScoopConfig,
    surface_z_m=st.floats(-0.2, 0.2),
    heading_rad=st.floats(-math.pi, math.pi),
    depth_m=st.floats(0.01, 0.18),
    drag_length_m=st.one_of(st.just(0.0), st.floats(0.02, 0.6)),
    attack_angle_rad=st.floats(math.pi / 2 + 0.15, math.pi - 0.05),
    closing_angle_rad=st.floats(-math.pi / 2, math.pi / 2),
    lift_height_m=st.floats(0.01, 0.4),
    penetrate_speed_m_s=st.floats(0.02, 0.25),
    drag_speed_m_s=st.floats(0.02, 0.25),
    scoop_duration_s=st.floats(0.2, 10.0),
    lift_speed_m_s=st.floats(0.02, 0.25),
)
primitive_sets = st.builds(
    PrimitivesConfig,
    swivel_amplitude_rad=st.one_of(st.just(0.0), st.floats(0.0, math.pi / 3)),
    swivel_frequency_hz=st.floats(0.1, 5.0),
    twist_amplitude_rad=st.one_of(st.just(0.0), st.floats(0.0, math.pi / 3)),
    twist_frequency_hz=st.floats(0.1, 5.0),
    dive_curve=st.one_of(st.sampled_from([0.0, 1.0]), st.floats(0.0, 1.0)),
)


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    scoop=scoops,
    prims=primitive_sets,
    start=st.tuples(st.floats(-0.8, 0.8), st.floats(-0.8, 0.8)),
    dt=st.sampled_from([0.002, 0.004, 0.008]),
)
def test_no_jumps(
    scoop: ScoopConfig, prims: PrimitivesConfig, start: tuple[float, float], dt: float
) -> None:
    traj = plan_scoop(scoop, prims, start, dt_s=dt)
    assert np.all(np.isfinite(traj.poses))
    steps = np.diff(traj.t_s)
    assert steps.min() > 0.0 and steps.max() <= dt * (1 + 1e-6)

    v_max = max(scoop.penetrate_speed_m_s, scoop.drag_speed_m_s, scoop.lift_speed_m_s)
    moved = np.linalg.norm(np.diff(traj.poses[:, :3, 3], axis=0), axis=1)
    assert np.all(moved <= v_max * steps * (1 + REL_TOL) + 1e-12)

    T = scoop.scoop_duration_s
    pitch_a = scoop.attack_angle_rad - math.pi / 2
    s = prims.dive_curve
    pitch_t2 = pitch_a if is_straight(scoop, s) else (1 - s) * pitch_a
    A_sw, A_tw = prims.swivel_amplitude_rad, prims.twist_amplitude_rad
    yaw_rate = max(2 * math.pi * prims.swivel_frequency_hz * A_sw, A_sw / T)
    roll_rate = max(2 * math.pi * prims.twist_frequency_hz * A_tw, A_tw / T)
    pitch_rate = max(dive_pitch_rate_bound(scoop, s), abs(scoop.closing_angle_rad - pitch_t2) / T)
    turned = step_rotation_rad(traj.poses)
    assert np.all(turned <= (yaw_rate + roll_rate + pitch_rate) * steps * (1 + REL_TOL) + 1e-9)

    starts = list(traj.phase_start_s.values())
    assert starts == sorted(starts) and starts[0] == 0.0
    assert traj.poses[:, 2, 3].min() >= scoop.surface_z_m - scoop.depth_m - 1e-12
    assert abs(traj.poses[-1, 2, 3] - (scoop.surface_z_m + scoop.lift_height_m)) < 1e-12
    assert traj.rpy_rad[-1, 1] == scoop.closing_angle_rad
