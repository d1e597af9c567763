"""UR5e kinematics from Universal Robots' DH table, and a verified damped-least-squares IK.

Standard DH: T_i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i); the tip (TCP) is the flange frame times
the scoop's fixed ``T_flange_tip``. The IK is warm-started from the previous solution (the joint
targets of the last control period), so consecutive solutions stay on one branch. Every solution
is checked by forward kinematics and against the joint limits; a pose that fails either raises
:class:`~excavate.backends.base.UnreachablePoseError` (never clamped).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from excavate.backends.base import UnreachablePoseError
from excavate.geometry import so3_log

#: Universal Robots' published UR5e DH parameters (``shared/notes/ur-rtde-wire.md``).
DH_A_M = (0.0, -0.425, -0.3922, 0.0, 0.0, 0.0)
DH_D_M = (0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996)
DH_ALPHA_RAD = (math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0)
LINK_MASSES_KG = (3.761, 8.058, 2.846, 1.37, 1.3, 0.365)
#: Joint position limits: +-2 pi except the elbow (+-pi), as on the real arm.
JOINT_LIMITS_RAD = tuple(
    (-math.pi, math.pi) if i == 2 else (-2 * math.pi, 2 * math.pi) for i in range(6)
)
JOINT_SPEED_LIMIT_RAD_S = math.pi  # 180 deg/s on every joint
JOINT_TORQUE_LIMITS_NM = (150.0, 150.0, 150.0, 28.0, 28.0, 28.0)
#: The iterations stop once the FK residual is below these (far tighter than the acceptance).
CONVERGED_POSITION_M = 1e-7
CONVERGED_ROTATION_RAD = 1e-6


def _dh(q: float, d: float, a: float, alpha: float) -> np.ndarray:
    cq, sq, ca, sa = math.cos(q), math.sin(q), math.cos(alpha), math.sin(alpha)
    return np.array(
        [
            [cq, -sq * ca, sq * sa, a * cq],
            [sq, cq * ca, -cq * sa, a * sq],
            [0.0, sa, ca, d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def joint_frames(q: np.ndarray, T_flange_tip: np.ndarray) -> list[np.ndarray]:
    """World frames of the base, every DH frame and the tip.

    Args:
        q: six joint angles (rad).
        T_flange_tip: the tool transform.

    Returns:
        [T_0 (base), T_1, ..., T_6 (flange), T_tip]: eight 4x4 matrices.
    """
    frames = [np.eye(4)]
    for i in range(6):
        frames.append(frames[-1] @ _dh(float(q[i]), DH_D_M[i], DH_A_M[i], DH_ALPHA_RAD[i]))
    frames.append(frames[-1] @ T_flange_tip)
    return frames


def forward(q: np.ndarray, T_flange_tip: np.ndarray) -> np.ndarray:
    """The tip pose (4x4, world frame) for joint angles ``q``."""
    return joint_frames(q, T_flange_tip)[-1]


def _jacobian(frames: list[np.ndarray]) -> np.ndarray:
    """Geometric Jacobian of the tip, rows [v; w] in the world frame."""
    stacked = np.array(frames[:6])
    axes, origins = stacked[:, :3, 2], stacked[:, :3, 3]
    J = np.empty((6, 6))
    J[:3] = np.cross(axes, frames[-1][:3, 3] - origins).T
    J[3:] = axes.T
    return J


def tip_error(T_target: np.ndarray, T: np.ndarray) -> np.ndarray:
    """[p_target - p, log(R_target R^T)]: the world-frame error from ``T`` to ``T_target``."""
    e = np.empty(6)
    e[:3] = T_target[:3, 3] - T[:3, 3]
    e[3:] = so3_log(T_target[:3, :3] @ T[:3, :3].T)
    return e


@dataclass(frozen=True)
class IKTolerance:
    """Acceptance bounds of an IK solution, checked by forward kinematics.

    Attributes:
        position_m: largest tip position error accepted.
        rotation_rad: largest tip rotation error accepted.
    """

    position_m: float = 0.002
    rotation_rad: float = 0.02


def solve_ik(
    T_target: np.ndarray,
    q_seed: np.ndarray,
    T_flange_tip: np.ndarray,
    tolerance: IKTolerance = IKTolerance(),
    max_iterations: int = 30,
    damping: float = 1e-3,
    max_step_rad: float = 0.3,
) -> np.ndarray:
    """Joint angles that put the tip at ``T_target``, from damped least squares.

    Args:
        T_target: 4x4 desired tip pose (world).
        q_seed: starting joint angles (the previous solution).
        T_flange_tip: the tool transform.
        tolerance: acceptance bounds (checked by FK after the iterations).
        max_iterations: Newton iterations at most.
        damping: Levenberg damping lambda^2 of (J J^T + lambda^2 I).
        max_step_rad: largest joint change per iteration (keeps far seeds on their branch).

    Returns:
        ndarray(6) joint angles within the joint limits.

    Raises:
        UnreachablePoseError: the tip error after the iterations exceeds ``tolerance`` or a joint
            limit would be exceeded.
    """
    q = np.array(q_seed, dtype=float)
    for iteration in range(max_iterations + 1):
        frames = joint_frames(q, T_flange_tip)
        e = tip_error(T_target, frames[-1])
        pos_err, rot_err = float(np.linalg.norm(e[:3])), float(np.linalg.norm(e[3:]))
        converged = pos_err < CONVERGED_POSITION_M and rot_err < CONVERGED_ROTATION_RAD
        if converged or iteration == max_iterations:
            break
        J = _jacobian(frames)
        dq = J.T @ np.linalg.solve(J @ J.T + damping * np.eye(6), e)
        largest = float(np.max(np.abs(dq)))
        if largest > max_step_rad:
            dq *= max_step_rad / largest
        q += dq
    if pos_err > tolerance.position_m or rot_err > tolerance.rotation_rad:
        raise UnreachablePoseError(
            f"no IK solution for tip position {np.round(T_target[:3, 3], 4).tolist()}: "
            f"residual {pos_err * 1000:.1f} mm / {rot_err:.3f} rad after {max_iterations} iterations"
        )
    for i, (lo, hi) in enumerate(JOINT_LIMITS_RAD):
        if not lo <= q[i] <= hi:
            raise UnreachablePoseError(
                f"IK solution for tip position {np.round(T_target[:3, 3], 4).tolist()} needs joint "
                f"{i + 1} at {q[i]:.3f} rad, outside its limits [{lo:.3f}, {hi:.3f}]"
            )
    return q
