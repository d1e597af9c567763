"""The joints' gear compliance: the arm gives way under load by J K^-1 J^T W."""

from __future__ import annotations

import numpy as np
import pytest

from excavate.backends.sim.backend import HOME_Q_RAD
from excavate.backends.sim.compliance import JointCompliance
from excavate.backends.sim.kinematics import solve_ik, tip_jacobian
from excavate.backends.sim.scoop import ScoopGeometry, flange_to_tip
from excavate.config.experiment import PStopLimits
from excavate.config.sim import CONTROL_PERIOD_S as DT_S
from excavate.config.sim import UR5E_JOINT_STIFFNESS_NM_PER_RAD
from excavate.geometry import pose_from_xyz_rpy

from .paths import ATTACK_PITCH_RAD
from .plate import STIFFNESS, press_on_a_rigid_plate

T_FLANGE_TIP = flange_to_tip(ScoopGeometry())


def _paper_start_q() -> np.ndarray:
    start = pose_from_xyz_rpy([0.40, -0.08, 0.0], 0.0, ATTACK_PITCH_RAD, 0.0)
    return solve_ik(start, np.array(HOME_Q_RAD), T_FLANGE_TIP, max_iterations=200)


def test_the_deflection_settles_on_the_gears_twist_under_the_load():
    q = _paper_start_q()
    wrench = np.array([-40.0, 5.0, 30.0, 1.0, -2.0, 0.5])
    compliance = JointCompliance(UR5E_JOINT_STIFFNESS_NM_PER_RAD, 0.02, DT_S)
    first = compliance.update(q, wrench, T_FLANGE_TIP)
    steady = (tip_jacobian(q, T_FLANGE_TIP).T @ wrench) / STIFFNESS
    # First-order: one period covers 1 - exp(-dt / tau) of the way.
    np.testing.assert_allclose(first, (1 - np.exp(-DT_S / 0.02)) * steady, rtol=1e-9)
    for _ in range(200):  # 20 time constants
        last = compliance.update(q, wrench, T_FLANGE_TIP)
    np.testing.assert_allclose(last, steady, rtol=1e-6)
    compliance.reset()
    assert not compliance.deflection_rad.any()


def test_the_tip_stiffness_at_the_paper_start_pose_is_tens_of_newtons_per_millimetre():
    J = tip_jacobian(_paper_start_q(), T_FLANGE_TIP)
    translational = (J @ np.diag(1 / STIFFNESS) @ J.T)[:3, :3]
    stiffness_n_mm = 1e-3 / np.diag(translational)
    # The wrist's size-14 gears dominate: 40-60 N/mm along the drag and sideways, stiffer along z.
    assert 40 < stiffness_n_mm[0] < 60
    assert 40 < stiffness_n_mm[1] < 60
    assert 100 < stiffness_n_mm[2] < 250


def test_bad_parameters_are_refused():
    with pytest.raises(ValueError, match="six positive"):
        JointCompliance((5e4,) * 5, 0.02, DT_S)
    with pytest.raises(ValueError, match="six positive"):
        JointCompliance((5e4, 5e4, 5e4, 6e3, 0.0, 6e3), 0.02, DT_S)
    with pytest.raises(ValueError, match="positive"):
        JointCompliance(UR5E_JOINT_STIFFNESS_NM_PER_RAD, 0.0, DT_S)


def test_pressed_onto_a_rigid_plate_the_arm_gives_as_its_gears_do(make_backend):
    """0.2 mm past first contact the load is the push over the tip's compliance, held steadily;
    with rigid joints the position servo drives the same push to about ten times that load."""
    no_pstop = PStopLimits(force_n=1000, torque_nm=200)
    compliant = make_backend("pebbles", no_pstop, servo_lookahead_s=None)
    press = press_on_a_rigid_plate(compliant, 0.0002)
    held = press.loads_n[-250:]  # the last 0.5 s
    assert float(np.mean(held)) == pytest.approx(0.0002 / press.compliance_m_n, rel=0.05)
    assert float(np.std(held)) < 0.05 * float(np.mean(held))  # no chatter on the rigid plate
    rigid = make_backend(
        "pebbles", no_pstop, servo_lookahead_s=None, joint_stiffness_nm_per_rad=None
    )
    rigid_held = press_on_a_rigid_plate(rigid, 0.0002).loads_n[-250:]
    assert float(np.mean(rigid_held)) > 8 * float(np.mean(held))


def test_a_pstop_holds_the_motors_so_the_gears_keep_the_load(make_backend):
    """Stopped on the rigid plate (limit 30 N), the arm keeps pressing with the load it had at
    the stop: the motors hold where they were, and the links stay deflected (holding the links'
    angles instead would unwind the gears and release the plate, to about 2 N)."""
    backend = make_backend(
        "pebbles", PStopLimits(force_n=30, torque_nm=200), servo_lookahead_s=None
    )
    press = press_on_a_rigid_plate(backend, 0.001)
    assert press.pstop_index is not None
    at_stop = float(press.loads_n[press.pstop_index])
    assert at_stop > 30  # the stop's load estimate lags the load (protective_stop.py)
    after = press.loads_n[press.pstop_index :]
    # A dip as the hold drops the servo's tracking error, then a steady press within 10 ms that
    # keeps most of the load (about 42 of 66 N at the default 20 ms lag of the stop's estimate).
    settled = after[5:]
    assert float(np.min(settled)) > 0.5 * at_stop
    assert float(np.max(settled) - np.min(settled)) < 0.1 * float(np.mean(settled))
