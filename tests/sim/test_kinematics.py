"""UR5e model: the DH kinematics agree with PyBullet, IK is verified, unreachable poses raise."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest

from excavate.backends.base import UnreachablePoseError
from excavate.backends.sim.kinematics import JOINT_LIMITS_RAD, forward, solve_ik
from excavate.backends.sim.scoop import ScoopGeometry, flange_to_tip
from excavate.backends.sim.ur5e_model import SCOOP_LINK, write_urdf
from excavate.geometry import pose_from_xyz_rpy

T_FLANGE_TIP = flange_to_tip(ScoopGeometry())
SEED = np.array([2.9, -1.2, 1.8, -1.5, -1.7, 1.4])


def test_urdf_forward_kinematics_matches_dh(tmp_path):
    client = p.connect(p.DIRECT)
    try:
        arm = p.loadURDF(
            str(write_urdf(ScoopGeometry(), tmp_path)), useFixedBase=True, physicsClientId=client
        )
        rng = np.random.default_rng(3)
        for _ in range(5):
            q = rng.uniform(-math.pi, math.pi, 6)
            for j in range(6):
                p.resetJointState(arm, j, q[j], physicsClientId=client)
            state = p.getLinkState(
                arm, SCOOP_LINK, computeForwardKinematics=True, physicsClientId=client
            )
            T = forward(q, T_FLANGE_TIP)
            R = np.array(p.getMatrixFromQuaternion(state[5])).reshape(3, 3)
            assert np.allclose(state[4], T[:3, 3], atol=1e-6)
            assert np.allclose(R, T[:3, :3], atol=1e-6)
    finally:
        p.disconnect(client)


@pytest.mark.parametrize("y", [-0.09, 0.09])
def test_ik_follows_a_pds_path_through_the_workspace(y):
    """Start from the home seed, then warm-start each pose from the last, as the backend does."""
    waypoints = [
        (0.40, 0.0, 60.0),
        (0.44, -0.07, 60.0),
        (0.69, -0.07, 60.0),
        (0.69, -0.07, 15.0),
        (0.69, -0.07, -30.0),
        (0.69, 0.10, -30.0),
    ]
    q = SEED
    for (xa, za, pa), (xb, zb, pb) in zip(waypoints, waypoints[1:], strict=False):
        for u in np.linspace(0.0, 1.0, 20):
            T = pose_from_xyz_rpy(
                [xa + u * (xb - xa), y, za + u * (zb - za)],
                0.0,
                math.radians(pa + u * (pb - pa)),
                0.0,
            )
            q = solve_ik(T, q, T_FLANGE_TIP, max_iterations=200)
            assert np.allclose(forward(q, T_FLANGE_TIP), T, atol=1e-5)
            assert all(lo <= qi <= hi for qi, (lo, hi) in zip(q, JOINT_LIMITS_RAD, strict=True))


def test_ik_out_of_reach_raises():
    T = pose_from_xyz_rpy([1.6, 0.0, 0.0], 0.0, 1.0, 0.0)
    with pytest.raises(UnreachablePoseError, match="no IK solution"):
        solve_ik(T, SEED, T_FLANGE_TIP, max_iterations=200)
