"""Unit tests of the virtual UR5e's pure parts (no sockets, no client)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from excavate.backends.virtual_ur5e.arm import ArmMode, KinematicArm
from excavate.backends.virtual_ur5e.rtde_protocol import NOT_FOUND, Recipe, variable_type
from excavate.backends.virtual_ur5e.safety import UNLOCK_OK, UNLOCK_TOO_EARLY, SafetySystem
from excavate.backends.virtual_ur5e.script_port import is_complete_program
from excavate.backends.virtual_ur5e.server import DEFAULT_TCP_POSE, VirtualUR5e


def test_variable_types_match_controller():
    assert variable_type("actual_TCP_pose") == "VECTOR6D"
    assert variable_type("runtime_state") == "UINT32"
    assert variable_type("output_int_register_47") == "INT32"
    assert variable_type("input_double_register_3") == "DOUBLE"
    assert variable_type("output_int_register_48") == NOT_FOUND
    assert variable_type("no_such_thing") == NOT_FOUND


def test_recipe_round_trip():
    recipe = Recipe.negotiate(3, ["input_int_register_0", "external_force_torque"])
    assert recipe.valid
    assert recipe.setup_reply() == b"\x03INT32,VECTOR6D"
    values = {"input_int_register_0": 24, "external_force_torque": (1.0, 2, 3, 4, 5, 6)}
    decoded = recipe.unpack(recipe.pack(values))
    assert decoded == {"input_int_register_0": 24, "external_force_torque": (1, 2, 3, 4, 5, 6)}


def test_movel_profile_reaches_target_within_speed():
    arm = KinematicArm(DEFAULT_TCP_POSE)
    target = np.array(DEFAULT_TCP_POSE) + [0.1, 0, -0.05, 0, 0, 0]
    arm.move_linear(target, speed=0.25, accel=1.2)
    speeds = []
    for _ in range(2000):
        arm.step(0.002)
        speeds.append(np.linalg.norm(arm.twist[:3]))
        if arm.mode is ArmMode.IDLE:
            break
    assert arm.mode is ArmMode.IDLE
    np.testing.assert_allclose(arm.pose, target, atol=1e-9)
    assert max(speeds) <= 0.25 + 1e-9


def test_servo_is_capped_by_max_tcp_speed():
    arm = KinematicArm(DEFAULT_TCP_POSE, max_tcp_speed=1.0)
    arm.servo(np.array(DEFAULT_TCP_POSE) + [0.5, 0, 0, 0, 0, 0])
    arm.step(0.002)
    assert np.isclose(np.linalg.norm(arm.twist[:3]), 1.0)


def test_safety_unlock_delay():
    safety = SafetySystem(force_limit_n=60.0, torque_limit_nm=10.0, unlock_delay_s=5.0)
    assert not safety.check(np.array([0, 0, 59.0, 0, 0, 0]), now=0.0)
    assert safety.check(np.array([0, 0, 0, 0, 10.5, 0]), now=1.0)
    assert safety.status_bits == 4 and safety.safety_mode == 3
    assert safety.unlock(now=5.9) == UNLOCK_TOO_EARLY
    assert safety.unlock(now=6.0) == UNLOCK_OK
    assert not safety.protective_stopped and safety.status_bits == 1


def test_safety_with_a_lag_lets_a_brief_push_pass_and_trips_on_a_held_one():
    """With a 0.1 s lag and a 10 ms debounce (2 ms periods) a 40 ms push of 90 N passes, a held
    one trips once the read load, 90 (1 - exp(-t / 0.1 s)), has been past 60 N for 6 periods."""
    safety = SafetySystem(60.0, 10.0, 5.0, load_time_constant_s=0.1, debounce_s=0.01)
    push = np.array([0, 0, 90.0, 0, 0, 0])
    t = 0.0
    for _ in range(20):
        t += 0.002
        assert not safety.check(push, now=t)
    for _ in range(500):  # the read load falls back to rest
        t += 0.002
        assert not safety.check(np.zeros(6), now=t)
    start, tripped_at = t, None
    while tripped_at is None and t < start + 1.0:
        t += 0.002
        if safety.check(push, now=t):
            tripped_at = t - start
    first_over = math.ceil(0.1 * math.log(3.0) / 0.002) * 0.002  # 90 (1 - e^(-t/tau)) > 60
    assert tripped_at == pytest.approx(first_over + 5 * 0.002, abs=1e-9)
    assert safety.reason.startswith("force 6")  # the read load, just past the limit
    assert safety.unlock(now=t + 5.0) == UNLOCK_OK
    assert not safety.check(push, now=t + 5.002)  # the debounce starts again after the unlock


def test_complete_program_detection():
    assert is_complete_program("def rtde_control():\n  x = 1\n  end\nend\n")
    assert not is_complete_program("def rtde_control():\n  if a:\n  end\n")


def test_server_defaults():
    robot = VirtualUR5e()
    assert robot.controller.safety.unlock_delay_s == 5.0
    assert robot.controller.safety.force_limit_n == 60.0
    assert robot.controller.safety.torque_limit_nm == 10.0
    assert robot.host == "127.0.0.1"
