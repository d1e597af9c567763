"""Volumes of one scoop: what the scoop holds, and what an overhead camera sees removed.

* ``held_bulk`` (a measuring cup): grains whose centre lies inside the bowl after the lift, the
  bowl being the box bounded by the bottom plate, the side walls, the back wall, the plane of the
  open front and the rim plane. Counting a grain by its centre is the unbiased estimate for
  grains that straddle the open front or the rim (on average half of such a grain is inside), so
  no tolerance is added and a heap above the rim is not counted. Their solid volume divided by
  the bed's settled packing fraction is the bulk volume they occupied in the bed.
* ``heightmap`` (an overhead camera): a grid of vertical rays over the patch and a margin
  ``HEIGHTMAP_MARGIN_M`` beyond it (the rigid slabs around the patch sit at the surface, so
  grains spilled onto them are seen), before the scoop and after the lift; the rays ignore the
  robot, the scoop and the grains it holds (collision group), so the scoop never shadows the bed.
  The figure is the *net* volume removed from the bed, the integral of (before - after) over the
  whole grid with its sign: the trench minus the material heaped ahead of and beside it, i.e. the
  bulk volume carried out of the box. Material the scoop loosened but left behind reads as a
  heap, so this is lower than ``held_bulk`` by the bed's dilation; a real camera sees the same.
"""

from __future__ import annotations

import numpy as np
import pybullet as p

from excavate.backends.sim.scoop import ScoopGeometry, points_in_bowl
from excavate.backends.sim.world import CAMERA_RAY_MASK, Patch

RAY_TOP_ABOVE_SURFACE_M = 0.5
MAX_RAYS_PER_BATCH = 8000
#: The camera grid extends this far beyond the patch (onto the slabs around it).
HEIGHTMAP_MARGIN_M = 0.04


def height_map(client: int, patch: Patch, cell_m: float) -> np.ndarray:
    """Heights of the first non-robot surface hit by vertical rays over the patch and its margin.

    Args:
        client: PyBullet physics client id.
        patch: the simulated patch (the grid covers it and ``HEIGHTMAP_MARGIN_M`` around it, at
            cell centres).
        cell_m: grid spacing.

    Returns:
        (nx, ny) heights in metres (the floor where a ray hits nothing else).
    """
    m = HEIGHTMAP_MARGIN_M
    xs = np.arange(patch.x_min - m + cell_m / 2, patch.x_max + m, cell_m)
    ys = np.arange(patch.y_min - m + cell_m / 2, patch.y_max + m, cell_m)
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
    """Net bulk volume removed from the bed (cm^3): the signed integral of (before - after).

    The trench counts positive, the heaps the scoop pushed ahead and aside count negative, so the
    result is what left the bed (what the scoop carried out), not the trench alone.
    """
    return float((before - after).sum() * cell_m * cell_m * 1e6)


def held_mask(
    positions: np.ndarray, T_tip: np.ndarray, geometry: ScoopGeometry, grain_radius_m: float
) -> np.ndarray:
    """Which grains are held in the bowl.

    Args:
        positions: (N, 3) world positions of the grains.
        T_tip: 4x4 tip pose.
        geometry: the scoop.
        grain_radius_m: unused (kept for the caller's signature): grains are counted by their
            centre, without tolerance, the unbiased count for grains straddling the open faces.

    Returns:
        Boolean mask (N,): centre inside the bowl (plate, walls, open front plane, rim plane).
    """
    del grain_radius_m
    local = (positions - T_tip[:3, 3]) @ T_tip[:3, :3]
    return points_in_bowl(local, geometry, 0.0, 0.0)


def held_bulk_cm3(held: np.ndarray, solid_volumes_m3: np.ndarray, packing_fraction: float) -> float:
    """Bulk volume (cm^3) of the held grains: their solid volume / the bed's packing fraction.

    Args:
        held: (N,) mask of the held grains.
        solid_volumes_m3: (N,) solid volume of every grain.
        packing_fraction: the bed's settled solid fraction.
    """
    return float(solid_volumes_m3[held].sum() / packing_fraction * 1e6)
