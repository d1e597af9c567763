"""Volumes of one scoop: what the scoop holds, and what an overhead camera sees removed.

* ``held_bulk``: grains whose centre lies inside the bowl (the box bounded by the bottom plate,
  the side walls, the back wall, the open front and the rim plane, widened by a grain radius on
  the open faces) after the lift; a heap above the rim is not counted. Their solid volume divided by the bed's settled packing fraction is the bulk
  volume they would occupy in the bed, which is what a camera (or a measuring cup) reports.
* ``heightmap``: a grid of vertical rays over the patch, before the scoop and after the lift;
  the rays ignore the robot and scoop (collision group), so the scoop never shadows the bed.
  The volume is the integral of (before - after) where it is positive, as with an RGB-D camera.
"""

from __future__ import annotations

import numpy as np
import pybullet as p

from excavate.backends.sim.scoop import ScoopGeometry, points_in_bowl
from excavate.backends.sim.world import CAMERA_RAY_MASK, Patch

RAY_TOP_ABOVE_SURFACE_M = 0.5
MAX_RAYS_PER_BATCH = 8000


def height_map(client: int, patch: Patch, cell_m: float) -> np.ndarray:
    """Heights of the first non-robot surface hit by vertical rays over the patch.

    Args:
        client: PyBullet physics client id.
        patch: the simulated patch (the grid covers it at cell centres).
        cell_m: grid spacing.

    Returns:
        (nx, ny) heights in metres (the floor where a ray hits nothing else).
    """
    xs = np.arange(patch.x_min + cell_m / 2, patch.x_max, cell_m)
    ys = np.arange(patch.y_min + cell_m / 2, patch.y_max, cell_m)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    top = patch.surface_z + RAY_TOP_ABOVE_SURFACE_M
    starts = np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, top)])
    ends = starts.copy()
    ends[:, 2] = patch.floor_z - 0.01
    heights = np.empty(gx.size)
    for i in range(0, len(starts), MAX_RAYS_PER_BATCH):
        hits = p.rayTestBatch(
            starts[i : i + MAX_RAYS_PER_BATCH].tolist(),
            ends[i : i + MAX_RAYS_PER_BATCH].tolist(),
            collisionFilterMask=CAMERA_RAY_MASK,
            physicsClientId=client,
        )
        fractions = np.array([h[2] if h[0] >= 0 else 1.0 for h in hits])
        heights[i : i + len(hits)] = top + fractions * (ends[0, 2] - top)
    return heights.reshape(gx.shape)


def removed_volume_cm3(before: np.ndarray, after: np.ndarray, cell_m: float) -> float:
    """Integral of (before - after) where positive, in cm^3."""
    return float(np.clip(before - after, 0.0, None).sum() * cell_m * cell_m * 1e6)


def held_mask(
    positions: np.ndarray, T_tip: np.ndarray, geometry: ScoopGeometry, grain_radius_m: float
) -> np.ndarray:
    """Which grains are held in the bowl.

    Args:
        positions: (N, 3) world positions of the grains.
        T_tip: 4x4 tip pose.
        geometry: the scoop.
        grain_radius_m: tolerance on the open front and the sides (half the largest grain).

    Returns:
        Boolean mask (N,): centre inside the bowl, or less than a grain radius outside its open
        front, sides and rim plane (such a grain is at least half inside).
    """
    local = (positions - T_tip[:3, 3]) @ T_tip[:3, :3]
    return points_in_bowl(local, geometry, grain_radius_m, grain_radius_m)


def held_bulk_cm3(held: np.ndarray, solid_volumes_m3: np.ndarray, packing_fraction: float) -> float:
    """Bulk volume (cm^3) of the held grains: their solid volume / the bed's packing fraction.

    Args:
        held: (N,) mask of the held grains.
        solid_volumes_m3: (N,) solid volume of every grain.
        packing_fraction: the bed's settled solid fraction.
    """
    return float(solid_volumes_m3[held].sum() / packing_fraction * 1e6)
