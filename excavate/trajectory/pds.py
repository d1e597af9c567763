"""Geometry of the penetrate-drag-scoop (PDS) trajectory (paper eq. 1) in its heading plane.

The PDS moves in a vertical plane through the penetration point ``p`` whose horizontal axis is the
heading ``theta_base``. Positions in that plane are written ``(run, rise)``: ``run`` metres along
the heading from ``p`` and ``rise`` metres above the terrain surface (negative below it).

Attack angle (method.md leaves its frame to us; ``ScoopConfig.attack_angle_rad`` fixes it):
``alpha`` is the angle between the scoop axis (heel to tip) and the upward vertical, so the tip
points ``alpha - pi/2`` below the horizontal. With ``R = Rz(yaw) Ry(pitch) Rx(roll)`` a positive
pitch turns the scoop x axis towards -z, hence the attack pitch is ``alpha - pi/2``: the paper's
``5 pi/6`` gives ``+pi/3`` (60 degrees tip down), a scoop that enters the terrain tip first.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["attack_pitch_rad", "penetration_run_m", "heading_plane_to_world"]


def attack_pitch_rad(attack_angle_rad: float) -> float:
    """Scoop pitch that points the tip along the attack direction (paper: attack angle alpha).

    Args:
        attack_angle_rad: alpha, angle between the scoop axis and the upward vertical, in
            (pi/2, pi).

    Returns:
        ``alpha - pi/2``, in (0, pi/2); positive = tip below the horizontal.

    Raises:
        ValueError: alpha outside (pi/2, pi), where the scoop would not enter tip first and down.
    """
    if not (math.pi / 2 < attack_angle_rad < math.pi):
        raise ValueError(f"attack angle must be in (pi/2, pi), got {attack_angle_rad!r}")
    return attack_angle_rad - math.pi / 2


def penetration_run_m(depth_m: float, pitch_rad: float) -> float:
    """Horizontal advance of the straight PDS penetration (paper eq. 1, T_penetrate).

    The tip travels along the scoop axis at the attack pitch until it is ``depth_m`` below the
    surface, so it advances ``d / tan(pitch)`` along the heading.

    Args:
        depth_m: d, penetration depth (> 0).
        pitch_rad: attack pitch in (0, pi/2).

    Returns:
        The run of the PDS drag-start point, in metres.
    """
    return depth_m / math.tan(pitch_rad)


def heading_plane_to_world(
    start_xyz_m: tuple[float, float, float],
    heading_rad: float,
    run_m: np.ndarray,
    rise_m: np.ndarray,
) -> np.ndarray:
    """World positions of heading-plane points.

    Args:
        start_xyz_m: the penetration point p on the surface, world frame.
        heading_rad: theta_base, direction of the run about world z.
        run_m: (N,) distance along the heading from p.
        rise_m: (N,) height above p (the surface).

    Returns:
        ndarray(N, 3) of world positions ``p + run (cos th, sin th, 0) + rise (0, 0, 1)``.
    """
    x0, y0, z0 = start_xyz_m
    out = np.empty((np.shape(run_m)[0], 3))
    out[:, 0] = x0 + run_m * math.cos(heading_rad)
    out[:, 1] = y0 + run_m * math.sin(heading_rad)
    out[:, 2] = z0 + rise_m
    return out
