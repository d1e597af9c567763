"""Impedance (admittance) control: a simulated spring-damper between the command and a target.

Implements the paper's spring-damper (eq. "spring-damper") with the sign settled in method.md:
with ``e = d(T_target, T)``, ``M x'' = f + K e - B x'``, where ``T`` is the commanded pose (the
admittance state), ``f`` the measured wrench on the tool and ``M = I`` by default. ``x''`` is
integrated twice per control period and applied as ``T <- int(T, dx)``.

Integration: velocity first, with the damping term implicit,
``v <- (v + dt (f + K e) / M) / (1 + dt B / M)``, then ``T <- int(T, v dt)``. The implicit damping
keeps the paper's heavily over-damped gains (B/M = 330 1/s) stable at any period; for
``dt B / M << 1`` it equals semi-implicit Euler.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from excavate.config.experiment import ImpedanceConfig
from excavate.geometry import pose_diff_flat, pose_int_flat


@dataclass(frozen=True)
class ImpedanceGains:
    """Diagonal M, K, B on [x, y, z, rx, ry, rz] (isotropic in translation and in rotation)."""

    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray

    @classmethod
    def from_config(cls, cfg: ImpedanceConfig) -> ImpedanceGains:
        """Gains from a controller config (paper: K = 750 N/m, 80 Nm/rad; B = 330 Ns/m, 12 Nms/rad)."""
        return cls.isotropic(
            cfg.stiffness_linear_n_m,
            cfg.stiffness_rotational_nm_rad,
            cfg.damping_linear_ns_m,
            cfg.damping_rotational_nms_rad,
            cfg.mass_linear_kg,
            cfg.inertia_rotational_kg_m2,
        )

    @classmethod
    def isotropic(
        cls,
        k_lin: float,
        k_rot: float,
        b_lin: float,
        b_rot: float,
        m_lin: float = 1.0,
        m_rot: float = 1.0,
    ) -> ImpedanceGains:
        """Gains with one value for the three translational and one for the rotational axes."""
        return cls(
            mass=np.array([m_lin] * 3 + [m_rot] * 3, dtype=float),
            stiffness=np.array([k_lin] * 3 + [k_rot] * 3, dtype=float),
            damping=np.array([b_lin] * 3 + [b_rot] * 3, dtype=float),
        )


class AdmittanceController:
    """The commanded pose as a mass-spring-damper pulled toward a target and pushed by the wrench.

    Args:
        gains: M, K, B.
        dt_s: control period (the loop's 0.002 s).
    """

    def __init__(self, gains: ImpedanceGains, dt_s: float) -> None:
        self.gains = gains
        self.dt_s = dt_s
        # Per-axis constants of the update, as floats (the step runs every 2 ms).
        self._dt_over_m = (dt_s / gains.mass).tolist()
        self._k = gains.stiffness.tolist()
        self._damping_factor = (1.0 / (1.0 + dt_s * gains.damping / gains.mass)).tolist()
        self.pose_flat = np.eye(4).ravel().tolist()
        self._v = [0.0] * 6

    @property
    def pose(self) -> np.ndarray:
        """The commanded pose (4x4), a copy of :attr:`pose_flat` (16 row-major floats)."""
        return np.array(self.pose_flat).reshape(4, 4)

    @property
    def velocity(self) -> np.ndarray:
        """The commanded pose's velocity [vx, vy, vz, wx, wy, wz] (m/s, rad/s)."""
        return np.array(self._v)

    def reset(self, pose: np.ndarray) -> None:
        """Start at rest at ``pose`` (the measured pose at the start of a scoop)."""
        self.pose_flat = np.asarray(pose, dtype=float).ravel().tolist()
        self._v = [0.0] * 6

    def step(self, target: np.ndarray, wrench: np.ndarray) -> np.ndarray:
        """One control period of M x'' = f + K e - B x' with e = d(target, pose).

        Args:
            target: 4x4 target pose (the plan for impedance control, the attractor for RAIC).
            wrench: ndarray(6) environment's wrench on the tool, world frame, about the tip.

        Returns:
            The new commanded pose (4x4).
        """
        self.step_flat(target.ravel().tolist(), np.asarray(wrench, dtype=float).tolist())
        return self.pose

    def step_flat(self, target: list[float], wrench: list[float]) -> list[float]:
        """:meth:`step` on a target given as 16 row-major floats: the control loop's form.

        Args:
            target: the target pose as ``target.ravel().tolist()``.
            wrench: [fx, fy, fz, tx, ty, tz] as floats.

        Returns:
            The new commanded pose as 16 row-major floats (also :attr:`pose_flat`).
        """
        e = pose_diff_flat(target, self.pose_flat)
        dt = self.dt_s
        # v <- (v + dt (f + K e) / M) / (1 + dt B / M), per axis
        self._v = v = [
            (v_i + dt_m_i * (f_i + k_i * e_i)) * damp_i
            for v_i, dt_m_i, f_i, k_i, e_i, damp_i in zip(
                self._v, self._dt_over_m, wrench, self._k, e, self._damping_factor, strict=True
            )
        ]
        # T <- int(T, v dt)
        self.pose_flat = pose_int_flat(self.pose_flat, [v_i * dt for v_i in v])
        return self.pose_flat
