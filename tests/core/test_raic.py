"""RAIC's attractor update and the admittance controller, equation by equation (method.md)."""

import math

import numpy as np
import pytest

from excavate.config.experiment import ImpedanceConfig, RAICConfig
from excavate.control.impedance import AdmittanceController, ImpedanceGains
from excavate.control.raic import (
    RAICParams,
    attractor_step,
    exit_gain,
    gate_feedforward,
    load_damping,
)
from excavate.geometry import pose_diff, pose_from_xyz_rpy

PARAMS = RAICParams.from_limits(f_max_n=60, t_max_nm=10)


def line_plan(n=50, step=0.001):
    return [
        pose_from_xyz_rpy([0.4 + i * step, 0.0, -0.05], 0.0, math.pi / 3, 0.0) for i in range(n)
    ]


def test_paper_rule_for_cutoffs_and_scales():
    np.testing.assert_allclose(PARAMS.cutoff, [15, 15, 15, 2.5, 2.5, 2.5])
    np.testing.assert_allclose(PARAMS.scale, [1 / 30] * 3 + [1 / 5] * 3)
    np.testing.assert_allclose(PARAMS.feedback_cutoff, np.zeros(6))
    np.testing.assert_allclose(PARAMS.feedback_scale, [1 / 15] * 3 + [1 / 2.5] * 3)


def test_config_defaults_follow_the_rule_and_overrides_apply():
    default = RAICParams.from_config(RAICConfig())
    for name in ("cutoff", "scale", "feedback_cutoff", "feedback_scale"):
        np.testing.assert_allclose(getattr(default, name), getattr(PARAMS, name))
    p = RAICParams.from_config(RAICConfig(f_max_n=80, cutoff_force_n=5.0))
    np.testing.assert_allclose(p.cutoff, [5, 5, 5, 2.5, 2.5, 2.5])
    np.testing.assert_allclose(p.scale[:3], 1 / 40)


def test_load_damping_hand_values():
    # force axes: c = 15 N, s = 1/30: 1 up to 15 N, 0.5 at 30 N, 0 from 45 N (= 75% of 60 N).
    f = [10.0, -30.0, 45.0, 0.0, 5.0, -10.0]
    got = [load_damping(f[i], PARAMS.cutoff[i], PARAMS.scale[i]) for i in range(6)]
    np.testing.assert_allclose(got, [1.0, 0.5, 0.0, 1.0, 0.5, 0.0])
    # feedback: c = 0, s = 1/15 -> 1 - |f|/15
    assert load_damping(7.5, PARAMS.feedback_cutoff[0], PARAMS.feedback_scale[0]) == pytest.approx(
        0.5
    )


def test_gate_and_exit_hand_values():
    d = [1.0, 1.0, -1.0, 0.0, 2.0, 1.0]
    e = [1.0, -1.0, 1.0, 1.0, 0.0, 0.5]
    assert [gate_feedforward(d[i], e[i]) for i in range(6)] == [1.0, 0.0, 0.0, 0.0, 2.0, 1.0]
    f = [2.0, -2.0, 0.0, 1.0, 1.0, 1.0]
    e2 = [0.5, 0.5, 1, -1, 0, 1]
    got = [exit_gain(f[i], e2[i]) for i in range(6)]
    np.testing.assert_allclose(got, [math.tanh(1.0), 0, 0, 0, 0, math.tanh(1.0)])


def test_zero_wrench_attractor_follows_plan_exactly():
    plan = line_plan()
    att = plan[0].copy()
    for i in range(len(plan) - 1):
        att = attractor_step(att, plan[i], plan[i + 1], np.zeros(6), PARAMS)
        np.testing.assert_allclose(att, plan[i + 1], atol=1e-12)


def test_large_opposing_force_stops_the_attractor_on_that_axis():
    plan = line_plan()
    att = plan[0].copy()
    wrench = np.array([-0.8 * 60, 0, 0, 0, 0, 0])  # beyond 75% of F_max, against the +x motion
    for i in range(20):
        att = attractor_step(att, plan[i], plan[i + 1], wrench, PARAMS)
    assert att[0, 3] == pytest.approx(plan[0][0, 3], abs=1e-12)  # did not advance in x
    np.testing.assert_allclose(att[1:3, 3], plan[20][1:3, 3], atol=1e-12)  # other axes unaffected


def test_exit_term_lets_the_attractor_move_along_the_felt_force():
    # The attractor ran ahead (+x) of a plan that now pulls back (-x); the felt force pushes -x too:
    # e_x < 0 and f_x < 0 -> tanh(f e) > 0, so the feedback term moves the attractor toward the plan.
    plan = line_plan()
    att = pose_from_xyz_rpy([0.45, 0.0, -0.05], 0.0, math.pi / 3, 0.0)
    wrench = np.array([-50.0, 0, 0, 0, 0, 0])
    new = attractor_step(att, plan[10], plan[9], wrench, PARAMS)
    e = pose_diff(plan[10], att)[0]
    d = pose_diff(plan[9], plan[10])[
        0
    ]  # the plan steps back too: d e > 0, the gate lets it through
    assert new[0, 3] < att[0, 3]
    # load damping is 0 at 50 N on both terms, so each is scaled by the exit gain tanh(f e)
    assert new[0, 3] - att[0, 3] == pytest.approx(math.tanh(-50.0 * e) * (d + e), rel=1e-9)
    # The same situation with a force pointing the other way stays put (no exit, gains 0 at 50 N).
    same = attractor_step(att, plan[10], plan[9], -wrench, PARAMS)
    assert same[0, 3] == pytest.approx(att[0, 3], abs=1e-12)


def test_admittance_static_deflection_is_f_over_k():
    gains = ImpedanceGains.from_config(ImpedanceConfig())
    ctl = AdmittanceController(gains, 0.002)
    target = np.eye(4)
    ctl.reset(target)
    wrench = np.array([30.0, 0, 0, 0, 0, 4.0])
    for _ in range(20000):
        pose = ctl.step(target, wrench)
    assert pose[0, 3] == pytest.approx(
        30.0 / 750.0, rel=1e-6
    )  # M x'' = f + K e - B x' at rest: e = -f/K
    assert pose_diff(pose, target)[5] == pytest.approx(4.0 / 80.0, rel=1e-6)


def test_admittance_one_step_hand_computed():
    gains = ImpedanceGains.isotropic(750, 80, 330, 12)
    ctl = AdmittanceController(gains, 0.002)
    ctl.reset(np.eye(4))
    target = pose_from_xyz_rpy([0.01, 0, 0], 0, 0, 0)
    pose = ctl.step(target, np.array([2.0, 0, 0, 0, 0, 0]))
    v = (0.002 * (2.0 + 750 * 0.01)) / (1 + 0.002 * 330)
    assert ctl.velocity[0] == pytest.approx(v)
    assert pose[0, 3] == pytest.approx(v * 0.002)


def test_admittance_tracks_a_moving_plan_with_lag_b_v_over_k():
    gains = ImpedanceGains.from_config(ImpedanceConfig())
    ctl = AdmittanceController(gains, 0.002)
    ctl.reset(np.eye(4))
    speed = 0.05
    for i in range(1, 5000):
        target = pose_from_xyz_rpy([speed * i * 0.002, 0, 0], 0, 0, 0)
        pose = ctl.step(target, np.zeros(6))
    lag = target[0, 3] - pose[0, 3]
    assert lag == pytest.approx(speed * 330 / 750, rel=0.02)
