"""Pure-Python limit checks on commanded tip poses, run before anything is sent to the arm.

Every check raises :class:`~excavate.backends.base.SafetyViolationError` with the offending
numbers; none clamps. The same functions serve the live backend (one pose per period, scalar
code) and the preview (a whole planned trajectory, :func:`trajectory_violations`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from excavate.backends.base import SafetyViolationError
from excavate.config.ur5e import UR5eBackendConfig
from excavate.geometry import so3_log

# Rotation-matrix sanity: |R^T R - I| and |det R - 1| beyond this mean a corrupt pose.
_ORTHONORMAL_TOL = 1e-6


@dataclass(frozen=True)
class SafetyLimits:
    """The limits every commanded tip pose must meet.

    Attributes:
        workspace_min_m: lower corner of the allowed box (robot base frame).
        workspace_max_m: upper corner.
        max_tip_speed_m_s: largest tip speed implied by two consecutive commands.
        max_step_m: largest tip translation between two consecutive commands.
        max_rotation_step_rad: largest rotation between two consecutive commands.
        period_s: the control period the speed is measured over.
    """

    workspace_min_m: tuple[float, float, float]
    workspace_max_m: tuple[float, float, float]
    max_tip_speed_m_s: float
    max_step_m: float
    max_rotation_step_rad: float
    period_s: float = 0.002

    @classmethod
    def from_config(cls, config: UR5eBackendConfig, period_s: float = 0.002) -> SafetyLimits:
        """The limits of a UR5e backend config.

        Args:
            config: the backend section.
            period_s: the control period.

        Returns:
            The limits.
        """
        return cls(
            workspace_min_m=tuple(config.workspace_min_m),  # type: ignore[arg-type]
            workspace_max_m=tuple(config.workspace_max_m),  # type: ignore[arg-type]
            max_tip_speed_m_s=config.max_tip_speed_m_s,
            max_step_m=config.max_step_m,
            max_rotation_step_rad=config.max_rotation_step_rad,
            period_s=period_s,
        )

    @property
    def max_translation_per_period_m(self) -> float:
        """The tighter of the step limit and the speed limit over one period."""
        return min(self.max_step_m, self.max_tip_speed_m_s * self.period_s)


def check_pose_valid(pose: np.ndarray) -> None:
    """Refuse a pose that is not a finite rigid transform.

    Args:
        pose: 4x4 tip pose.

    Raises:
        SafetyViolationError: wrong shape, non-finite entries, or a non-rotation block.
    """
    if np.shape(pose) != (4, 4):
        raise SafetyViolationError(f"a pose must be 4x4, got shape {np.shape(pose)}")
    if not math.isfinite(float(np.sum(pose))):
        raise SafetyViolationError("the commanded pose holds NaN or infinite values")
    R = pose[:3, :3]
    if (
        float(np.max(np.abs(R.T @ R - np.eye(3)))) > _ORTHONORMAL_TOL
        or abs(float(np.linalg.det(R)) - 1.0) > _ORTHONORMAL_TOL
    ):
        raise SafetyViolationError("the commanded pose's rotation block is not a rotation")


def check_workspace(position_m: np.ndarray, limits: SafetyLimits) -> None:
    """Refuse a tip position outside the workspace box.

    Args:
        position_m: [x, y, z] in the robot base frame.
        limits: the limits.

    Raises:
        SafetyViolationError: a coordinate is outside the box.
    """
    for axis, value, lo, hi in zip(
        "xyz", position_m, limits.workspace_min_m, limits.workspace_max_m, strict=True
    ):
        if not lo <= value <= hi:
            raise SafetyViolationError(
                f"tip {axis} = {value:.4f} m is outside the workspace [{lo:.3f}, {hi:.3f}] m"
            )


def check_step(pose: np.ndarray, previous: np.ndarray, limits: SafetyLimits) -> None:
    """Refuse a command too far from the previous one (step, speed and rotation limits).

    Args:
        pose: 4x4 pose about to be sent.
        previous: 4x4 pose sent (or measured) one period before.
        limits: the limits.

    Raises:
        SafetyViolationError: the translation exceeds ``max_step_m`` or implies a speed over
            ``max_tip_speed_m_s``, or the rotation exceeds ``max_rotation_step_rad``.
    """
    step = float(np.linalg.norm(pose[:3, 3] - previous[:3, 3]))
    if step > limits.max_step_m:
        raise SafetyViolationError(
            f"tip step {step * 1e3:.3f} mm in one period exceeds max_step_m "
            f"({limits.max_step_m * 1e3:.3f} mm)"
        )
    speed = step / limits.period_s
    if speed > limits.max_tip_speed_m_s:
        raise SafetyViolationError(
            f"tip speed {speed:.3f} m/s exceeds max_tip_speed_m_s ({limits.max_tip_speed_m_s} m/s)"
        )
    rotation = float(np.linalg.norm(so3_log(pose[:3, :3] @ previous[:3, :3].T)))
    if rotation > limits.max_rotation_step_rad:
        raise SafetyViolationError(
            f"tip rotation {rotation:.4f} rad in one period exceeds max_rotation_step_rad "
            f"({limits.max_rotation_step_rad} rad)"
        )


def check_command(pose: np.ndarray, previous: np.ndarray, limits: SafetyLimits) -> None:
    """Every check a servo command must pass: valid pose, workspace, step, speed, rotation.

    Args:
        pose: 4x4 pose about to be sent.
        previous: 4x4 pose sent (or measured) one period before.
        limits: the limits.

    Raises:
        SafetyViolationError: the first check that fails.
    """
    check_pose_valid(pose)
    check_workspace(pose[:3, 3], limits)
    check_step(pose, previous, limits)


def trajectory_violations(poses: np.ndarray, limits: SafetyLimits) -> list[str]:
    """Every limit a planned trajectory breaks, checked on all samples at once.

    Args:
        poses: (n, 4, 4) planned tip poses, one per control period.
        limits: the limits.

    Returns:
        One message per kind of violation (empty when the plan is within every limit).
    """
    problems: list[str] = []
    p = poses[:, :3, 3]
    lo, hi = np.array(limits.workspace_min_m), np.array(limits.workspace_max_m)
    outside = np.any((p < lo) | (p > hi), axis=1)
    if outside.any():
        first = int(np.argmax(outside))
        problems.append(
            f"{int(outside.sum())} samples outside the workspace (first at "
            f"{np.round(p[first], 4).tolist()} m)"
        )
    if len(poses) < 2:
        return problems
    steps = np.linalg.norm(np.diff(p, axis=0), axis=1)
    if float(steps.max()) > limits.max_translation_per_period_m:
        problems.append(
            f"largest step {steps.max() * 1e3:.3f} mm/period (speed "
            f"{steps.max() / limits.period_s:.3f} m/s) exceeds the step or speed limit"
        )
    rotations = _rotation_steps(poses[:, :3, :3])
    if float(rotations.max()) > limits.max_rotation_step_rad:
        problems.append(
            f"largest rotation {rotations.max():.4f} rad/period exceeds max_rotation_step_rad"
        )
    return problems


def _rotation_steps(R: np.ndarray) -> np.ndarray:
    """Angle between consecutive rotations, from the trace of R_{i+1} R_i^T."""
    relative_trace = np.einsum("nij,nij->n", R[1:], R[:-1])
    return np.arccos(np.clip((relative_trace - 1.0) / 2.0, -1.0, 1.0))
