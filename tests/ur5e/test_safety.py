"""The pure-Python limit checks on commanded poses and planned trajectories."""

from __future__ import annotations

import numpy as np
import pytest

from excavate.backends.base import SafetyViolationError
from excavate.backends.ur5e.safety import (
    SafetyLimits,
    check_command,
    check_pose_valid,
    trajectory_violations,
)
from excavate.config.ur5e import UR5eBackendConfig
from excavate.geometry import make_pose, rot_x, rot_z

LIMITS = SafetyLimits.from_config(UR5eBackendConfig(host="10.0.0.2"))


def pose(x: float = 0.5, y: float = 0.0, z: float = 0.1, yaw: float = 0.0) -> np.ndarray:
    return make_pose(rot_z(yaw), np.array([x, y, z]))


def test_limits_come_from_the_config():
    assert LIMITS.workspace_min_m == (0.05, -0.50, -0.20)
    assert LIMITS.max_translation_per_period_m == pytest.approx(0.0005)  # 0.25 m/s * 2 ms


def test_a_small_step_inside_the_box_passes():
    check_command(pose(x=0.5004), pose(), LIMITS)


@pytest.mark.parametrize(
    ("target", "message"),
    [
        (pose(x=1.0504), "x = 1.0504 m is outside"),
        (pose(y=-0.5001), "y = -0.5001 m is outside"),
        (pose(z=-0.2002), "z = -0.2002 m is outside"),
    ],
)
def test_outside_the_workspace_is_refused(target, message):
    previous = target.copy()  # no step: only the box is at fault
    with pytest.raises(SafetyViolationError, match=message):
        check_command(target, previous, LIMITS)


def test_speed_step_and_rotation_limits():
    with pytest.raises(SafetyViolationError, match="tip speed 0.300 m/s"):
        check_command(pose(x=0.5006), pose(), LIMITS)
    with pytest.raises(SafetyViolationError, match="max_step_m"):
        check_command(pose(x=0.5011), pose(), LIMITS)
    with pytest.raises(SafetyViolationError, match="max_rotation_step_rad"):
        check_command(pose(yaw=0.011), pose(), LIMITS)
    check_command(pose(yaw=0.009), pose(), LIMITS)


def test_corrupt_poses_are_refused():
    with pytest.raises(SafetyViolationError, match="NaN"):
        check_pose_valid(pose(x=float("nan")))
    with pytest.raises(SafetyViolationError, match="not a rotation"):
        bad = pose()
        bad[:3, :3] *= 1.01
        check_pose_valid(bad)
    with pytest.raises(SafetyViolationError, match="4x4"):
        check_pose_valid(np.eye(3))


def test_trajectory_violations_finds_every_kind():
    n = 100
    ok = np.stack(
        [make_pose(rot_x(0.001 * i), np.array([0.5 + 0.0002 * i, 0, 0.1])) for i in range(n)]
    )
    assert trajectory_violations(ok, LIMITS) == []
    bad = ok.copy()
    bad[50:, 2, 3] = 0.5  # a jump up and out of the box
    bad[80, :3, :3] = rot_x(0.5)
    problems = trajectory_violations(bad, LIMITS)
    assert len(problems) == 3
    assert "outside the workspace" in problems[0]
    assert "step or speed" in problems[1]
    assert "rotation" in problems[2]
