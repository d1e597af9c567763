"""Pluggable force/torque model of the virtual UR5e's TCP sensor.

By default the environment exerts no wrench; tests inject ``force_fn(tcp_pose, t) -> wrench`` to
put, say, a spring wall in the workspace. ``zero()`` mimics ``zero_ftsensor()``: the reading at
that moment becomes the offset subtracted from every later reading.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["ForceFn", "ForceModel", "SpringWall", "TimedPushes"]

ForceFn = Callable[[np.ndarray, float], Sequence[float]]
"""(tcp_pose [x, y, z, rx, ry, rz], controller time s) -> wrench [fx, fy, fz, tx, ty, tz]."""


class ForceModel:
    """Wrench the environment exerts on the tool, plus sensor noise and a zeroing offset.

    Args:
        force_fn: environment wrench function, or None for free space.
        noise_std_n: standard deviation of the Gaussian noise on each force axis, N.
        noise_std_nm: standard deviation of the Gaussian noise on each torque axis, Nm.
        seed: seed of the noise generator, so runs repeat exactly.
    """

    def __init__(
        self,
        force_fn: ForceFn | None = None,
        noise_std_n: float = 0.0,
        noise_std_nm: float = 0.0,
        seed: int = 0,
    ) -> None:
        self.force_fn = force_fn
        self._noise_std = np.array([noise_std_n] * 3 + [noise_std_nm] * 3)
        self._rng = np.random.default_rng(seed)
        self._offset = np.zeros(6)
        self._raw = np.zeros(6)

    def update(self, tcp_pose: np.ndarray, t: float) -> np.ndarray:
        """Sample the sensor once for this control period.

        Args:
            tcp_pose: current TCP pose [x, y, z, rx, ry, rz].
            t: controller time, s.

        Returns:
            The environment wrench without noise or offset (what the safety system judges).
        """
        contact = np.zeros(6)
        if self.force_fn is not None:
            contact = np.asarray(self.force_fn(tcp_pose.copy(), t), dtype=float).reshape(6)
        noise = self._rng.normal(0.0, 1.0, 6) * self._noise_std if self._noise_std.any() else 0.0
        self._raw = contact + noise
        return contact

    @property
    def reading(self) -> np.ndarray:
        """actual_TCP_force as reported: last sample minus the zeroing offset."""
        return self._raw - self._offset

    @property
    def raw(self) -> np.ndarray:
        """Last sample without the zeroing offset (RTDE ft_raw_wrench)."""
        return self._raw.copy()

    def zero(self) -> None:
        """Take the current sample as the new zero (zeroFtSensor)."""
        self._offset = self._raw.copy()


@dataclass(frozen=True)
class SpringWall:
    """A horizontal spring wall: below ``z0`` the tool is pushed up with ``stiffness * depth``.

    A picklable force function (it can be handed to a server in another process).

    Attributes:
        z0: height of the wall surface, m.
        stiffness_n_per_m: spring constant, N/m.
        sensor_bias_fz_n: a constant error of the sensor's fz, N (a payload error, say): in the
            reading until the sensor is zeroed.
    """

    z0: float
    stiffness_n_per_m: float = 5000.0
    sensor_bias_fz_n: float = 0.0

    def __call__(self, tcp_pose: np.ndarray, t: float) -> np.ndarray:
        """Wrench on the tool at ``tcp_pose`` (time is unused: the wall is static).

        Args:
            tcp_pose: [x, y, z, rx, ry, rz].
            t: controller time, s.

        Returns:
            [0, 0, fz, 0, 0, 0]: the wall's push (>= 0) plus the sensor's bias.
        """
        depth = max(0.0, self.z0 - float(tcp_pose[2]))
        fz = self.stiffness_n_per_m * depth + self.sensor_bias_fz_n
        return np.array([0.0, 0.0, fz, 0.0, 0.0, 0.0])


@dataclass(frozen=True)
class TimedPushes:
    """Pushes on the tool at set controller times, wherever it is (an operator with a gauge).

    A picklable force function, for rehearsing ``backends/ur5e/stop_timing.py`` and testing a
    protective stop's timing.

    Attributes:
        times_s: (start, length) of each push in controller time, s.
        force_n: each push's force, N, along ``direction``.
        direction: the push's unit direction in the base frame (default -x).
        torque_nm: a torque about the base frame's z axis during each push, Nm.
    """

    times_s: tuple[tuple[float, float], ...]
    force_n: float = 90.0
    direction: tuple[float, float, float] = (-1.0, 0.0, 0.0)
    torque_nm: float = 0.0

    def __call__(self, tcp_pose: np.ndarray, t: float) -> np.ndarray:
        """Wrench on the tool at controller time ``t`` (the pose is unused).

        Args:
            tcp_pose: [x, y, z, rx, ry, rz].
            t: controller time, s.

        Returns:
            ``force_n`` along ``direction`` and ``torque_nm`` about z during a push, else zero.
        """
        if not any(start <= t < start + length for start, length in self.times_s):
            return np.zeros(6)
        force = self.force_n * np.asarray(self.direction, dtype=float)
        return np.concatenate([force, [0.0, 0.0, self.torque_nm]])
