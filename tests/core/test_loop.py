"""The control loop and runner against a kinematic fake backend: outcomes, records, determinism."""

import numpy as np
import pytest
from fake_backend import FakeBackend

from excavate.backends.base import ScoopSetup
from excavate.config.experiment import Condition
from excavate.control.loop import HeldAttractorPolicy, NonFiniteInputError, run_scoop
from excavate.trajectory import plan_scoop


def condition(controller="impedance", **scoop):
    return Condition.model_validate(
        {"name": "c", "controller": {"type": controller}, "scoop": scoop}
    )


def setup_for(traj, seed=1):
    return ScoopSetup(
        start_pose=traj.poses[0], seed=seed, trial=0, condition="c", region_xy_m=traj.region_xy_m()
    )


def scoop(backend, controller="impedance", seed=1, **kw):
    c = condition(controller, **kw)
    traj = plan_scoop(c.scoop, c.primitives, (0.40, 0.0))
    return run_scoop(backend, c, traj, setup_for(traj, seed)), traj


def test_free_scoop_completes_and_reaches_depth():
    backend = FakeBackend(drag_coeff=0.0)
    result, traj = scoop(backend)
    assert not result.pstop and result.completion_pct == 100.0
    assert result.volume_cm3["held_bulk"] == pytest.approx(70.0, abs=3.0)  # 1000 * max depth (m)
    assert result.rows.shape[1] == 31 and np.all(np.isfinite(result.rows))
    assert result.phases[0] == "penetrate" and result.phases[-1] == "lift"
    assert backend.log[-1] == "halt"


def test_wall_triggers_pstop_then_withdraw_and_measure():
    backend = FakeBackend(wall_x_m=0.50)
    result, traj = scoop(backend)
    assert result.pstop and result.stop_reason == "protective stop"
    assert 0.0 < result.completion_pct < 100.0
    assert result.phases[result.pstop_index] in ("penetrate", "drag")
    assert any(entry.startswith("withdraw") for entry in backend.log)
    t_stop = result.pstop_index * 0.002
    assert result.completion_pct == pytest.approx(100 * t_stop / traj.duration_s, abs=0.1)


def test_raic_lowers_the_peak_force_against_the_wall():
    imp, _ = scoop(FakeBackend(wall_x_m=0.50, force_limit_n=1e9, torque_limit_nm=1e9))
    raic, _ = scoop(
        FakeBackend(wall_x_m=0.50, force_limit_n=1e9, torque_limit_nm=1e9), controller="raic"
    )
    # RAIC holds the attractor once the load passes 75% of F_max: it stays under the P-stop limit
    assert raic.peak_force_n < 60 < 2 * 60 < imp.peak_force_n


def test_non_finite_wrench_stops_at_once():
    with pytest.raises(NonFiniteInputError):
        scoop(FakeBackend(nan_at=100))


def test_same_seed_same_result():
    a, _ = scoop(FakeBackend())
    b, _ = scoop(FakeBackend())
    np.testing.assert_array_equal(a.rows, b.rows)


def test_a_held_attractor_is_the_run_s_until_it_is_held_and_still_after():
    """The diagnostic policy (contacts.py --freeze-attractor-at-s) replays the scoop bit for bit
    up to the freeze, then holds RAIC's attractor; in free space the spring pulls the tip onto
    it."""
    c = condition("raic")
    traj = plan_scoop(c.scoop, c.primitives, (0.40, 0.0))
    hold_from = int(round(traj.phase_start_s["drag"] / 0.002)) + 500  # a second into the drag
    free = run_scoop(FakeBackend(drag_coeff=0.0), c, traj, setup_for(traj))
    held = run_scoop(
        FakeBackend(drag_coeff=0.0),
        c,
        traj,
        setup_for(traj),
        policy=HeldAttractorPolicy(c.controller, hold_from),
    )
    np.testing.assert_array_equal(held.rows[: hold_from + 1], free.rows[: hold_from + 1])
    attractor = held.rows[hold_from:, 7:13]
    assert np.all(attractor == attractor[0])
    assert not np.array_equal(free.rows[-1, 7:10], attractor[0, :3])  # the run's went on
    tip_end = held.rows[-1, 19:22]
    assert np.linalg.norm(tip_end - attractor[0, :3]) < 1e-3
