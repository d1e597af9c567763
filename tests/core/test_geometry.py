"""The pose operators d and int of method.md, against hand-computed cases and as inverses."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from excavate.geometry import (
    matrix_to_rpy,
    pose_diff,
    pose_from_xyz_rpy,
    pose_int,
    rot_x,
    rot_y,
    rot_z,
    rpy_to_matrix,
    so3_exp,
    so3_log,
)

finite = st.floats(-2.0, 2.0, allow_nan=False)
unit = (
    st.tuples(finite, finite, finite)
    .filter(lambda v: np.linalg.norm(v) > 1e-3)
    .map(lambda v: np.array(v) / np.linalg.norm(v))
)


def random_pose(rng):
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    T = np.eye(4)
    T[:3, :3] = so3_exp(axis * rng.uniform(0, math.pi))
    T[:3, 3] = rng.normal(size=3)
    return T


def test_pose_diff_hand_case_translation_first_world_frame():
    # From identity to a pose 10 cm along x and rotated 90 deg about z: d = [0.1, 0, 0, 0, 0, pi/2].
    T_from = np.eye(4)
    T_to = pose_from_xyz_rpy([0.1, 0.0, 0.0], 0.0, 0.0, math.pi / 2)
    np.testing.assert_allclose(pose_diff(T_to, T_from), [0.1, 0, 0, 0, 0, math.pi / 2], atol=1e-12)


def test_pose_diff_rotation_is_world_frame_left_difference():
    # R_from = Rx(90deg); R_to = Rz(30deg) R_from: the world-frame difference is 30 deg about world z,
    # not about the rotated body axis.
    R_from = rot_x(math.pi / 2)
    T_from = np.eye(4)
    T_from[:3, :3] = R_from
    T_to = np.eye(4)
    T_to[:3, :3] = rot_z(math.pi / 6) @ R_from
    np.testing.assert_allclose(pose_diff(T_to, T_from)[3:], [0, 0, math.pi / 6], atol=1e-12)


def test_pose_int_hand_case():
    T = pose_from_xyz_rpy([1.0, 2.0, 3.0], 0.0, 0.0, 0.0)
    out = pose_int(T, np.array([0.5, 0.0, -1.0, 0.0, math.pi / 2, 0.0]))
    np.testing.assert_allclose(out[:3, 3], [1.5, 2.0, 2.0])
    np.testing.assert_allclose(out[:3, :3], rot_y(math.pi / 2), atol=1e-12)


def test_rpy_order_is_rz_ry_rx():
    r, p, y = 0.3, -0.4, 1.2
    np.testing.assert_allclose(rpy_to_matrix(r, p, y), rot_z(y) @ rot_y(p) @ rot_x(r), atol=1e-14)
    np.testing.assert_allclose(matrix_to_rpy(rpy_to_matrix(r, p, y)), (r, p, y), atol=1e-12)


def test_positive_pitch_turns_x_towards_minus_z():
    x_axis = rot_y(math.pi / 3) @ np.array([1.0, 0.0, 0.0])
    assert x_axis[2] < 0 and math.isclose(x_axis[2], -math.sin(math.pi / 3))


@settings(max_examples=300, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_int_of_diff_is_identity(seed):
    rng = np.random.default_rng(seed)
    A, B = random_pose(rng), random_pose(rng)
    np.testing.assert_allclose(pose_int(A, pose_diff(B, A)), B, atol=1e-9)


@settings(max_examples=300, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_diff_of_int_is_identity(seed):
    rng = np.random.default_rng(seed)
    A = random_pose(rng)
    axis = rng.normal(size=3)
    psi = np.concatenate(
        [rng.normal(size=3), axis / np.linalg.norm(axis) * rng.uniform(0, math.pi - 1e-6)]
    )
    np.testing.assert_allclose(pose_diff(pose_int(A, psi), A), psi, atol=1e-7)


@settings(max_examples=200, deadline=None)
@given(axis=unit, exponent=st.floats(-14, -1))
def test_log_near_zero(axis, exponent):
    w = axis * 10.0**exponent
    np.testing.assert_allclose(so3_log(so3_exp(w)), w, atol=1e-15, rtol=1e-6)


@settings(max_examples=200, deadline=None)
@given(axis=unit, exponent=st.floats(-12, -1))
def test_log_near_pi(axis, exponent):
    w = axis * (math.pi - 10.0**exponent)
    R = so3_exp(w)
    w2 = so3_log(R)
    np.testing.assert_allclose(so3_exp(w2), R, atol=1e-9)
    assert abs(np.linalg.norm(w2) - np.linalg.norm(w)) < 1e-6


def test_log_at_exactly_pi():
    R = rot_x(math.pi)
    w = so3_log(R)
    np.testing.assert_allclose(np.abs(w), [math.pi, 0, 0], atol=1e-9)
    np.testing.assert_allclose(so3_exp(w), R, atol=1e-12)
