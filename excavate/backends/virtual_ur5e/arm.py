"""Kinematic TCP model of the virtual UR5e: servoL tracking, moveL profiles, speedL, stops.

The model moves the TCP pose directly (no joints, no dynamics): the joint-free simplification the
virtual controller is allowed. Every motion is bounded by a maximum TCP linear and angular speed,
so a servo target far away is approached at that speed rather than reached in one period.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Sequence

import numpy as np

from excavate.geometry import pose_diff, pose_from_xyz_rotvec, pose_int, pose_to_xyz_rotvec

__all__ = ["ArmMode", "KinematicArm", "PLACEHOLDER_Q"]

# actual_q is not computed (no inverse kinematics): this fixed UR5e home configuration is
# reported so clients that read joints get plausible numbers. It is a placeholder, not the arm.
PLACEHOLDER_Q = (0.0, -1.5708, 1.5708, -1.5708, -1.5708, 0.0)


class ArmMode(enum.Enum):
    """What the arm is doing this period."""

    IDLE = "idle"
    SERVO = "servo"
    MOVE_LINEAR = "move_linear"
    SPEED = "speed"
    STOPPING = "stopping"


class KinematicArm:
    """TCP pose integrator driven once per control period by :meth:`step`.

    Args:
        initial_pose: UR-style [x, y, z, rx, ry, rz] start pose (m, rotation vector rad).
        max_tcp_speed: cap on the TCP linear speed in every mode, m/s.
        max_tcp_rot_speed: cap on the TCP angular speed in every mode, rad/s.
    """

    def __init__(
        self,
        initial_pose: Sequence[float],
        max_tcp_speed: float = 1.0,
        max_tcp_rot_speed: float = 3.0,
    ) -> None:
        self._pose = pose_from_xyz_rotvec(np.asarray(initial_pose, dtype=float))
        self._max_lin = max_tcp_speed
        self._max_rot = max_tcp_rot_speed
        self._twist = np.zeros(6)  # measured TCP velocity of the last period
        self._cmd_twist = np.zeros(6)  # velocity ramp state of speedL and the stops
        self.mode = ArmMode.IDLE
        self._servo_target = self._pose
        self._speed_target = np.zeros(6)
        self._accel = 1.0
        self._stop_decel = 1.0
        self._move_start = self._pose
        self._move_delta = np.zeros(6)
        self._move_length = 0.0
        self._move_s = 0.0
        self._move_v = 0.0
        self._move_speed = 0.0

    @property
    def pose(self) -> np.ndarray:
        """Current TCP pose as [x, y, z, rx, ry, rz]."""
        return pose_to_xyz_rotvec(self._pose)

    @property
    def twist(self) -> np.ndarray:
        """TCP velocity [vx, vy, vz, wx, wy, wz] over the last period (world frame)."""
        return self._twist.copy()

    @property
    def busy(self) -> bool:
        """True while a blocking motion (moveL or a decelerating stop) has not finished."""
        return self.mode in (ArmMode.MOVE_LINEAR, ArmMode.STOPPING)

    def servo(self, target: Sequence[float]) -> None:
        """Track a servo target pose; the approach is capped at the maximum TCP speed.

        Args:
            target: UR-style target pose [x, y, z, rx, ry, rz].
        """
        self._servo_target = pose_from_xyz_rotvec(np.asarray(target, dtype=float))
        self.mode = ArmMode.SERVO

    def move_linear(self, target: Sequence[float], speed: float, accel: float) -> None:
        """Start a straight-line move with a trapezoidal speed profile.

        The rotation is interpolated in proportion to the distance travelled; a pure rotation
        uses the angle as the path length, with ``speed`` and ``accel`` read as rad/s, rad/s^2.

        Args:
            target: UR-style target pose [x, y, z, rx, ry, rz].
            speed: cruise speed, m/s (capped at the maximum TCP speed).
            accel: acceleration and deceleration, m/s^2.
        """
        goal = pose_from_xyz_rotvec(np.asarray(target, dtype=float))
        self._move_start = self._pose
        self._move_delta = pose_diff(goal, self._pose)
        lin = float(np.linalg.norm(self._move_delta[:3]))
        rot = float(np.linalg.norm(self._move_delta[3:]))
        self._move_length = lin if lin > 1e-6 else rot
        self._move_speed = min(max(speed, 1e-6), self._max_lin if lin > 1e-6 else self._max_rot)
        self._accel = max(accel, 1e-6)
        self._move_s = 0.0
        self._move_v = 0.0
        self.mode = ArmMode.MOVE_LINEAR

    def speed(self, twist: Sequence[float], accel: float) -> None:
        """Ramp the TCP velocity towards ``twist`` and integrate it (speedL).

        Args:
            twist: target [vx, vy, vz, wx, wy, wz], m/s and rad/s, world frame.
            accel: linear acceleration of the ramp, m/s^2.
        """
        if self.mode not in (ArmMode.SPEED, ArmMode.STOPPING):
            self._cmd_twist = self._twist.copy()  # ramp from the motion already under way
        self._speed_target = np.asarray(twist, dtype=float)
        self._accel = max(accel, 1e-6)
        self.mode = ArmMode.SPEED

    def stop(self, decel: float) -> None:
        """Decelerate the current velocity to rest (stopL, speedStop, servoStop).

        Args:
            decel: deceleration, m/s^2.
        """
        if self.mode not in (ArmMode.SPEED, ArmMode.STOPPING):
            self._cmd_twist = self._twist.copy()
        self._stop_decel = max(decel, 1e-6)
        self.mode = ArmMode.STOPPING

    def halt(self) -> None:
        """Stop at once (protective stop): no deceleration ramp, velocity zero."""
        self._twist = np.zeros(6)
        self._cmd_twist = np.zeros(6)
        self.mode = ArmMode.IDLE

    def step(self, dt: float) -> None:
        """Advance the model by one control period.

        Args:
            dt: period length, s.
        """
        before = self._pose
        if self.mode is ArmMode.SERVO:
            self._pose = pose_int(
                self._pose, self._capped(pose_diff(self._servo_target, before), dt)
            )
        elif self.mode is ArmMode.MOVE_LINEAR:
            self._step_move_linear(dt)
        elif self.mode in (ArmMode.SPEED, ArmMode.STOPPING):
            self._step_velocity(dt)
        self._twist = pose_diff(self._pose, before) / dt

    def _capped(self, delta: np.ndarray, dt: float) -> np.ndarray:
        """Scale a per-period pose change so neither speed cap is exceeded."""
        lin = float(np.linalg.norm(delta[:3]))
        rot = float(np.linalg.norm(delta[3:]))
        scale = min(
            1.0,
            self._max_lin * dt / lin if lin > 0.0 else 1.0,
            self._max_rot * dt / rot if rot > 0.0 else 1.0,
        )
        return delta * scale

    def _step_move_linear(self, dt: float) -> None:
        remaining = self._move_length - self._move_s
        # Brake in time: never faster than the speed from which accel stops exactly at the goal.
        v = min(
            self._move_speed,
            self._move_v + self._accel * dt,
            math.sqrt(2 * self._accel * remaining),
        )
        # Near the goal sqrt() goes to 0 and the profile would stall short of it; keep a floor.
        v = max(v, min(self._move_speed, self._accel * dt))
        self._move_s = min(self._move_length, self._move_s + v * dt)
        self._move_v = v
        fraction = 1.0 if self._move_length <= 0.0 else self._move_s / self._move_length
        self._pose = pose_int(self._move_start, self._move_delta * fraction)
        if self._move_s >= self._move_length:
            self.mode = ArmMode.IDLE

    def _step_velocity(self, dt: float) -> None:
        if self.mode is ArmMode.SPEED:
            target, rate = self._speed_target, self._accel
        else:
            target, rate = np.zeros(6), self._stop_decel
        change = target - self._cmd_twist
        limit = rate * dt
        lin = float(np.linalg.norm(change[:3]))
        rot = float(np.linalg.norm(change[3:]))
        # One rate for both parts (UR's speedL takes a single acceleration); the larger change
        # sets the pace so the ramp stays a straight line in velocity space.
        scale = min(1.0, limit / lin if lin > limit else 1.0, limit / rot if rot > limit else 1.0)
        self._cmd_twist = self._cmd_twist + change * scale
        self._pose = pose_int(self._pose, self._capped(self._cmd_twist * dt, dt))
        if self.mode is ArmMode.STOPPING and not np.any(self._cmd_twist):
            self.mode = ArmMode.IDLE
