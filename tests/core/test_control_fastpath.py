"""The control step's float forms equal the equations they inline (method.md, RAIC section).

``attractor_step_flat``, ``AdmittanceController.step_flat``, ``pose_diff_flat`` and
``pose_int_flat`` are written on 16-float poses for the 500 Hz loop; here each is checked against
a plain composition of the paper's operators, and the loop's recording against a replay.
"""

import numpy as np
import pytest
from fake_backend import FakeBackend

from excavate.backends.base import ScoopSetup
from excavate.config.experiment import Condition, ImpedanceConfig
from excavate.control.impedance import AdmittanceController, ImpedanceGains
from excavate.control.loop import run_scoop
from excavate.control.raic import (
    RAICParams,
    attractor_step,
    attractor_step_flat,
    exit_gain,
    gate_feedforward,
    load_damping,
)
from excavate.geometry import (
    pose_diff,
    pose_diff_flat,
    pose_from_xyz_rpy,
    pose_int,
    pose_int_flat,
    pose_to_xyz_rotvec,
    so3_exp,
    so3_log,
)
from excavate.trajectory import plan_scoop

PARAMS = RAICParams.from_limits(f_max_n=60, t_max_nm=10)


def random_pose(rng, spread=1.0):
    roll, pitch, yaw = rng.uniform(-spread, spread, 3)
    return pose_from_xyz_rpy(rng.uniform(-0.5, 0.5, 3), roll, pitch, yaw)


def reference_attractor_step(T_att, T_plan, T_plan_next, wrench, params):
    """T_att(t+1) = int(T_att, D d' + F e), composed of the per-axis helper functions."""
    d = pose_diff(T_plan_next, T_plan)
    e = pose_diff(T_plan, T_att)
    step = np.zeros(6)
    for i in range(6):
        exit_term = exit_gain(wrench[i], e[i])
        feedforward = max(load_damping(wrench[i], params.cutoff[i], params.scale[i]), exit_term)
        feedback = max(
            load_damping(wrench[i], params.feedback_cutoff[i], params.feedback_scale[i]),
            exit_term,
        )
        step[i] = feedforward * gate_feedforward(d[i], e[i]) + feedback * e[i]
    return pose_int(T_att, step)


@pytest.mark.parametrize("seed", range(5))
def test_pose_operators_match_numpy_compositions(seed):
    rng = np.random.default_rng(seed)
    for _ in range(50):
        A, B = random_pose(rng, 3.0), random_pose(rng, 3.0)
        diff = pose_diff_flat(A.ravel().tolist(), B.ravel().tolist())
        expected = np.concatenate([A[:3, 3] - B[:3, 3], so3_log(A[:3, :3] @ B[:3, :3].T)])
        np.testing.assert_allclose(diff, expected, rtol=0, atol=1e-12)
        psi = rng.uniform(-0.5, 0.5, 6)
        out = np.array(pose_int_flat(A.ravel().tolist(), psi.tolist())).reshape(4, 4)
        np.testing.assert_allclose(out[:3, :3], so3_exp(psi[3:]) @ A[:3, :3], rtol=0, atol=1e-12)
        np.testing.assert_allclose(out[:3, 3], A[:3, 3] + psi[:3], rtol=0, atol=1e-15)
        np.testing.assert_array_equal(out[3], [0.0, 0.0, 0.0, 1.0])


@pytest.mark.parametrize("seed", range(5))
def test_attractor_step_matches_the_per_axis_helpers(seed):
    rng = np.random.default_rng(seed)
    # Loads from well below the cut-offs to beyond the limits, of either sign, so that every
    # branch (no damping, linear damping, full stop, exit gain, gate) is taken on some axis.
    scale = np.array([60.0] * 3 + [10.0] * 3)
    for trial in range(200):
        T_plan = random_pose(rng, 0.5)
        T_plan_next = pose_int(T_plan, rng.normal(0.0, 0.002, 6))
        # Every fourth attractor sits on the plan (e = 0, where the gate lets d through).
        T_att = T_plan.copy() if trial % 4 == 0 else pose_int(T_plan, rng.normal(0.0, 0.02, 6))
        wrench = rng.uniform(-1.2, 1.2, 6) * scale
        wrench[rng.random(6) < 0.2] = 0.0
        expected = reference_attractor_step(T_att, T_plan, T_plan_next, wrench, PARAMS)
        flat = attractor_step_flat(
            T_att.ravel().tolist(),
            T_plan.ravel().tolist(),
            T_plan_next.ravel().tolist(),
            wrench.tolist(),
            PARAMS,
        )
        np.testing.assert_allclose(np.reshape(flat, (4, 4)), expected, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(
            attractor_step(T_att, T_plan, T_plan_next, wrench, PARAMS), np.reshape(flat, (4, 4))
        )


def test_admittance_step_matches_the_integration_rule():
    # v <- (v + dt (f + K e) / M) / (1 + dt B / M), T <- int(T, v dt), with M = I here.
    gains = ImpedanceGains.from_config(ImpedanceConfig())
    dt = 0.002
    ctl = AdmittanceController(gains, dt)
    rng = np.random.default_rng(7)
    pose = random_pose(rng, 0.5)
    ctl.reset(pose)
    v = np.zeros(6)
    for _ in range(200):
        target = pose_int(pose, rng.normal(0.0, 0.01, 6))
        wrench = rng.normal(0.0, 20.0, 6)
        e = pose_diff(target, pose)
        v = (v + dt * (wrench + gains.stiffness * e) / gains.mass) / (
            1.0 + dt * gains.damping / gains.mass
        )
        pose = pose_int(pose, v * dt)
        flat = ctl.step_flat(target.ravel().tolist(), wrench.tolist())
        np.testing.assert_allclose(np.reshape(flat, (4, 4)), pose, rtol=0, atol=1e-12)
        np.testing.assert_allclose(ctl.velocity, v, rtol=0, atol=1e-12)
        np.testing.assert_array_equal(ctl.pose, np.reshape(flat, (4, 4)))


@pytest.mark.parametrize("controller", ["impedance", "raic"])
def test_loop_records_what_a_replay_of_the_controllers_gives(controller):
    # The loop keeps its poses as floats and looks the plan and the phases up after the scoop;
    # replaying the ndarray forms on the recorded wrenches must give the recorded columns.
    c = Condition.model_validate({"name": "c", "controller": {"type": controller}})
    traj = plan_scoop(c.scoop, c.primitives, (0.40, 0.0))
    setup = ScoopSetup(traj.poses[0], seed=1, trial=0, condition="c", region_xy_m=(0, 1, 0, 1))
    result = run_scoop(FakeBackend(wall_x_m=0.50), c, traj, setup)
    rows = result.rows
    n_plan = len(traj.poses)
    gains = ImpedanceGains.from_config(c.controller)
    admittance = AdmittanceController(gains, 0.002)
    admittance.reset(traj.poses[0])
    attractor = traj.poses[0].copy()
    params = RAICParams.from_config(c.controller) if controller == "raic" else None

    for i in range(len(rows) - 1):
        k, k_next = min(i, n_plan - 1), min(i + 1, n_plan - 1)
        assert result.phases[i] == traj.phase_at(k)
        for j, pose in enumerate((traj.poses[k], attractor, admittance.pose)):
            recorded = rows[i, 1 + 6 * j : 7 + 6 * j]  # [xyz, rotvec]
            np.testing.assert_allclose(recorded, pose_to_xyz_rotvec(pose), rtol=0, atol=1e-9)
        wrench = rows[i, 25:31]
        if params is None:
            attractor = traj.poses[k_next]
        else:
            attractor = attractor_step(attractor, traj.poses[k], traj.poses[k_next], wrench, params)
        admittance.step(attractor, wrench)
    # The wall loads both controllers: it trips the P-stop under impedance control, not RAIC.
    assert result.pstop == (controller == "impedance")
