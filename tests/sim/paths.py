"""A hand-written straight-line penetrate-drag-scoop tip path for the simulator tests."""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np

from excavate.geometry import pose_from_xyz_rpy

PERIOD_S = 0.002
ATTACK_PITCH_RAD = math.radians(60.0)
CLOSING_PITCH_RAD = math.radians(-30.0)


def pds_path(
    start_xy: tuple[float, float],
    surface_z: float = 0.0,
    depth_m: float = 0.07,
    drag_m: float = 0.25,
    lift_m: float = 0.10,
    penetrate_speed: float = 0.04,
    drag_speed: float = 0.05,
    scoop_s: float = 1.5,
    lift_speed: float = 0.05,
) -> Iterator[np.ndarray]:
    """Tip poses at 500 Hz: penetrate along the tip direction, drag along +x, close, lift.

    Args:
        start_xy: penetration point on the surface.
        surface_z: surface height.
        depth_m, drag_m, lift_m: the PDS geometry.
        penetrate_speed, drag_speed, scoop_s, lift_speed: its timing.

    Yields:
        4x4 tip poses.
    """
    x0, y0 = start_xy
    tip_dir = np.array([math.cos(ATTACK_PITCH_RAD), 0.0, -math.sin(ATTACK_PITCH_RAD)])
    p0 = np.array([x0, y0, surface_z])
    p1 = p0 + tip_dir * depth_m / math.sin(ATTACK_PITCH_RAD)
    p2 = p1 + np.array([drag_m, 0.0, 0.0])
    segments = [
        (p0, p1, ATTACK_PITCH_RAD, ATTACK_PITCH_RAD, np.linalg.norm(p1 - p0) / penetrate_speed),
        (p1, p2, ATTACK_PITCH_RAD, ATTACK_PITCH_RAD, drag_m / drag_speed),
        (p2, p2, ATTACK_PITCH_RAD, CLOSING_PITCH_RAD, scoop_s),
    ]
    p3 = p2 + np.array([0.0, 0.0, depth_m + lift_m])
    segments.append((p2, p3, CLOSING_PITCH_RAD, CLOSING_PITCH_RAD, (depth_m + lift_m) / lift_speed))
    for a, b, pitch_a, pitch_b, duration in segments:
        n = max(1, int(round(duration / PERIOD_S)))
        for k in range(1, n + 1):
            u = k / n
            yield pose_from_xyz_rpy(a + u * (b - a), 0.0, pitch_a + u * (pitch_b - pitch_a), 0.0)


def pds_region(
    start_xy: tuple[float, float], depth_m: float = 0.07, drag_m: float = 0.25
) -> tuple[float, float, float, float]:
    """(x_min, x_max, y_min, y_max) of :func:`pds_path`'s tip positions."""
    x0, y0 = start_xy
    return (x0, x0 + depth_m / math.tan(ATTACK_PITCH_RAD) + drag_m, y0, y0)
