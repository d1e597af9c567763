"""Helpers of the trajectory tests (a module of its own, not ``conftest``, so that a run of only
some test folders imports the right one)."""

from __future__ import annotations

import math

import numpy as np

from excavate.trajectory import PHASES, Trajectory


def phase_mask(traj: Trajectory, name: str) -> np.ndarray:
    """Boolean mask of the samples in phase ``name``."""
    return traj.phase_index == PHASES.index(name)


def step_rotation_rad(poses: np.ndarray) -> np.ndarray:
    """Rotation angle between consecutive sampled orientations, (N-1,)."""
    R = poses[:, :3, :3]
    M = R[1:] @ np.swapaxes(R[:-1], 1, 2)
    v = np.stack(
        [M[:, 2, 1] - M[:, 1, 2], M[:, 0, 2] - M[:, 2, 0], M[:, 1, 0] - M[:, 0, 1]], axis=1
    )
    cos_t = 0.5 * (np.trace(M, axis1=1, axis2=2) - 1.0)
    return np.arctan2(0.5 * np.linalg.norm(v, axis=1), cos_t)


PAPER_ATTACK_PITCH = math.pi / 3
