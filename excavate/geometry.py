"""SE(3) helpers: the pose difference ``d`` and integration ``int`` operators of the paper.

Conventions (``docs/method.md``, which follows ``shared/notes/method.md``):

* A pose is a 4x4 homogeneous matrix ``T = (R, p)`` in the world frame (z up).
* ``pose_diff(T_to, T_from)`` is the paper's d(T', T) with one sense for both parts, "from T to T'",
  ordered translation first: ``[p' - p, log(R' R^T)v]`` = ``[x, y, z, rx, ry, rz]``.
* ``pose_int(T, psi)`` is the paper's int(T, psi) = ``(exp(psi_rot^) R, p + psi_pos)`` so that
  ``pose_int(T, pose_diff(T2, T)) == T2`` exactly (up to floating point).
* Orientation from angles: ``R = Rz(yaw) . Ry(pitch) . Rx(roll)`` (the paper's R_prim).

The functions are written with scalar ``math`` on 3x3 blocks because they run inside the 500 Hz
control step, where numpy's per-call overhead on tiny arrays dominates.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "rot_x",
    "rot_y",
    "rot_z",
    "rpy_to_matrix",
    "matrix_to_rpy",
    "so3_exp",
    "so3_log",
    "make_pose",
    "pose_from_xyz_rpy",
    "pose_from_xyz_rotvec",
    "pose_to_xyz_rotvec",
    "pose_diff",
    "pose_diff_flat",
    "pose_int",
    "pose_int_flat",
]

_EPS_SMALL = 1e-8


def rot_x(angle_rad: float) -> np.ndarray:
    """Rotation matrix about the x axis (roll)."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(angle_rad: float) -> np.ndarray:
    """Rotation matrix about the y axis (pitch). Positive pitch turns +x towards -z."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(angle_rad: float) -> np.ndarray:
    """Rotation matrix about the z axis (yaw)."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rpy_to_matrix(roll_rad: float, pitch_rad: float, yaw_rad: float) -> np.ndarray:
    """R = Rz(yaw) . Ry(pitch) . Rx(roll), the paper's R_prim (eq. after the dive primitive)."""
    cr, sr = math.cos(roll_rad), math.sin(roll_rad)
    cp, sp = math.cos(pitch_rad), math.sin(pitch_rad)
    cy, sy = math.cos(yaw_rad), math.sin(yaw_rad)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def matrix_to_rpy(R: np.ndarray) -> tuple[float, float, float]:
    """Inverse of :func:`rpy_to_matrix`: (roll, pitch, yaw) with pitch in [-pi/2, pi/2].

    Args:
        R: 3x3 rotation matrix.

    Returns:
        (roll_rad, pitch_rad, yaw_rad). At the gimbal lock (|pitch| = pi/2) roll is set to 0.
    """
    sp = -float(R[2, 0])
    sp = max(-1.0, min(1.0, sp))
    pitch = math.asin(sp)
    if abs(sp) < 1.0 - 1e-12:
        roll = math.atan2(float(R[2, 1]), float(R[2, 2]))
        yaw = math.atan2(float(R[1, 0]), float(R[0, 0]))
    else:  # gimbal lock: only yaw - sign*roll is defined
        roll = 0.0
        yaw = math.atan2(-float(R[0, 1]), float(R[1, 1]))
    return roll, pitch, yaw


def _exp9(wx: float, wy: float, wz: float) -> list[float]:
    """Row-major 3x3 rotation of the rotation vector (Rodrigues), as a list of 9 floats."""
    theta2 = wx * wx + wy * wy + wz * wz
    if theta2 < _EPS_SMALL:
        # Taylor expansion: sin(t)/t = 1 - t^2/6, (1 - cos t)/t^2 = 1/2 - t^2/24
        a = 1.0 - theta2 / 6.0
        b = 0.5 - theta2 / 24.0
    else:
        theta = math.sqrt(theta2)
        a = math.sin(theta) / theta
        b = (1.0 - math.cos(theta)) / theta2
    bxy, bxz, byz = b * wx * wy, b * wx * wz, b * wy * wz
    return [
        1.0 - b * (wy * wy + wz * wz),
        bxy - a * wz,
        bxz + a * wy,
        bxy + a * wz,
        1.0 - b * (wx * wx + wz * wz),
        byz - a * wx,
        bxz - a * wy,
        byz + a * wx,
        1.0 - b * (wx * wx + wy * wy),
    ]


def _log9(r: list[float]) -> tuple[float, float, float]:
    """Rotation vector (angle in [0, pi]) of a row-major 3x3 rotation given as 9 floats.

    Stable near 0 (series expansion) and near pi (axis from the symmetric part).
    """
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = r
    cos_t = max(-1.0, min(1.0, 0.5 * (r00 + r11 + r22 - 1.0)))
    vx, vy, vz = r21 - r12, r02 - r20, r10 - r01  # 2 sin(theta) * axis
    sin_t = 0.5 * math.sqrt(vx * vx + vy * vy + vz * vz)
    theta = math.atan2(sin_t, cos_t)
    if theta < 1e-6:
        k = 0.5 + theta * theta / 12.0  # theta / (2 sin theta), Taylor
        return k * vx, k * vy, k * vz
    if math.pi - theta > 1e-4:
        k = theta / (2.0 * sin_t)
        return k * vx, k * vy, k * vz
    # Near pi the antisymmetric part vanishes; use the symmetric part instead:
    # (R + R^T)/2 = cos(t) I + (1 - cos(t)) a a^T, so a a^T = (S - cos(t) I) / (1 - cos(t)).
    S = np.array([[r00, r01, r02], [r10, r11, r12], [r20, r21, r22]])
    S = 0.5 * (S + S.T)
    aat = (S - cos_t * np.eye(3)) / (1.0 - cos_t)
    i = int(np.argmax(np.diag(aat)))
    axis = aat[:, i] / math.sqrt(max(aat[i, i], 1e-300))
    axis = axis / np.linalg.norm(axis)
    if axis[0] * vx + axis[1] * vy + axis[2] * vz < 0.0:  # sign from the remaining sin(t) part
        axis = -axis
    return float(axis[0] * theta), float(axis[1] * theta), float(axis[2] * theta)


def _mul9(a: list[float], b: list[float]) -> list[float]:
    """a @ b for row-major 3x3 matrices as lists of 9 floats."""
    return [
        a[0] * b[0] + a[1] * b[3] + a[2] * b[6],
        a[0] * b[1] + a[1] * b[4] + a[2] * b[7],
        a[0] * b[2] + a[1] * b[5] + a[2] * b[8],
        a[3] * b[0] + a[4] * b[3] + a[5] * b[6],
        a[3] * b[1] + a[4] * b[4] + a[5] * b[7],
        a[3] * b[2] + a[4] * b[5] + a[5] * b[8],
        a[6] * b[0] + a[7] * b[3] + a[8] * b[6],
        a[6] * b[1] + a[7] * b[4] + a[8] * b[7],
        a[6] * b[2] + a[7] * b[5] + a[8] * b[8],
    ]


def so3_exp(w: np.ndarray) -> np.ndarray:
    """Rotation matrix of the rotation vector ``w`` (axis * angle), Rodrigues' formula."""
    return np.array(_exp9(float(w[0]), float(w[1]), float(w[2]))).reshape(3, 3)


def so3_log(R: np.ndarray) -> np.ndarray:
    """Rotation vector (axis * angle, angle in [0, pi]) of the rotation matrix ``R``.

    Stable near 0 (first-order expansion) and near pi (axis from the symmetric part).
    """
    return np.array(_log9(np.asarray(R, dtype=float).ravel().tolist()))


def make_pose(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    """4x4 homogeneous pose from a 3x3 rotation and a 3-vector position."""
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def pose_from_xyz_rpy(
    xyz: np.ndarray, roll_rad: float, pitch_rad: float, yaw_rad: float
) -> np.ndarray:
    """Pose from a position and roll/pitch/yaw with R = Rz(yaw) Ry(pitch) Rx(roll)."""
    return make_pose(rpy_to_matrix(roll_rad, pitch_rad, yaw_rad), np.asarray(xyz, dtype=float))


def pose_from_xyz_rotvec(v: np.ndarray) -> np.ndarray:
    """Pose from the UR-style 6-vector [x, y, z, rx, ry, rz] (rotation vector)."""
    v = np.asarray(v, dtype=float)
    return make_pose(so3_exp(v[3:6]), v[0:3])


def pose_to_xyz_rotvec(T: np.ndarray) -> np.ndarray:
    """UR-style 6-vector [x, y, z, rx, ry, rz] of a pose (as ur_rtde sends and receives)."""
    t = T.ravel().tolist()
    return np.array(
        [t[3], t[7], t[11], *_log9([t[0], t[1], t[2], t[4], t[5], t[6], t[8], t[9], t[10]])]
    )


def pose_diff(T_to: np.ndarray, T_from: np.ndarray) -> np.ndarray:
    """The paper's d(T', T): difference from ``T_from`` to ``T_to`` in the world frame.

    Implements the pose-difference operator of the RAIC section, as corrected in method.md:
    ``d(T', T) = [p' - p, log(R' R^T)v]`` (translation first, both parts "from T to T'").

    Args:
        T_to: 4x4 pose T'.
        T_from: 4x4 pose T.

    Returns:
        ndarray(6) ordered [x, y, z, rx, ry, rz].
    """
    return np.array(pose_diff_flat(T_to.ravel().tolist(), T_from.ravel().tolist()))


def pose_diff_flat(a: list[float], b: list[float]) -> list[float]:
    """:func:`pose_diff` on poses given as 16 row-major floats, returning 6 floats.

    The control step's form: it keeps the per-period update free of small numpy arrays.

    Args:
        a: T' as ``T_to.ravel().tolist()``.
        b: T as ``T_from.ravel().tolist()``.

    Returns:
        [x, y, z, rx, ry, rz].
    """
    # The 4x4 entries by name (row, column); the last row is always 0 0 0 1.
    a00, a01, a02, ax, a10, a11, a12, ay, a20, a21, a22, az, _, _, _, _ = a
    b00, b01, b02, bx, b10, b11, b12, by, b20, b21, b22, bz, _, _, _, _ = b
    # log(R_to R_from^T): entry (i, j) of the product is row i of R_to dot row j of R_from.
    rotation = _log9(
        [
            a00 * b00 + a01 * b01 + a02 * b02,
            a00 * b10 + a01 * b11 + a02 * b12,
            a00 * b20 + a01 * b21 + a02 * b22,
            a10 * b00 + a11 * b01 + a12 * b02,
            a10 * b10 + a11 * b11 + a12 * b12,
            a10 * b20 + a11 * b21 + a12 * b22,
            a20 * b00 + a21 * b01 + a22 * b02,
            a20 * b10 + a21 * b11 + a22 * b12,
            a20 * b20 + a21 * b21 + a22 * b22,
        ]
    )
    return [ax - bx, ay - by, az - bz, *rotation]


def pose_int(T: np.ndarray, psi: np.ndarray | list[float]) -> np.ndarray:
    """The paper's int(T, psi): apply a world-frame difference vector to a pose.

    ``int(T, psi) = (exp(psi_rot^) R, p + psi_pos)``, the exact inverse of :func:`pose_diff`:
    ``pose_int(T, pose_diff(T2, T)) == T2``.

    Args:
        T: 4x4 pose.
        psi: 6 numbers (array or list) ordered [x, y, z, rx, ry, rz].

    Returns:
        ndarray(4, 4), a new pose.
    """
    flat = pose_int_flat(T.ravel().tolist(), psi.tolist() if isinstance(psi, np.ndarray) else psi)
    return np.array(flat).reshape(4, 4)


def pose_int_flat(t: list[float], psi: list[float]) -> list[float]:
    """:func:`pose_int` on a pose given as 16 row-major floats, returning 16 floats.

    The control step's form, like :func:`pose_diff_flat`.

    Args:
        t: T as ``T.ravel().tolist()``.
        psi: 6 floats ordered [x, y, z, rx, ry, rz].

    Returns:
        The new pose as 16 row-major floats.
    """
    t00, t01, t02, tx, t10, t11, t12, ty, t20, t21, t22, tz, _, _, _, _ = t
    px, py, pz, wx, wy, wz = psi
    # exp(psi_rot^) R: entry (i, j) is row i of exp(psi_rot^) dot column j of R.
    e00, e01, e02, e10, e11, e12, e20, e21, e22 = _exp9(wx, wy, wz)
    return [
        e00 * t00 + e01 * t10 + e02 * t20,
        e00 * t01 + e01 * t11 + e02 * t21,
        e00 * t02 + e01 * t12 + e02 * t22,
        tx + px,
        e10 * t00 + e11 * t10 + e12 * t20,
        e10 * t01 + e11 * t11 + e12 * t21,
        e10 * t02 + e11 * t12 + e12 * t22,
        ty + py,
        e20 * t00 + e21 * t10 + e22 * t20,
        e20 * t01 + e21 * t11 + e22 * t21,
        e20 * t02 + e21 * t12 + e22 * t22,
        tz + pz,
        0.0,
        0.0,
        0.0,
        1.0,
    ]
