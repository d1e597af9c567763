"""The gain tuner's measurements: reversals with hysteresis, depth reached, ringing window."""

import numpy as np

from excavate.tune.metrics import RingingSpec, depth_reached_m, reversals, ringing

T = np.arange(0.0, 1.0, 0.002)


def test_an_overdamped_rise_has_no_reversal():
    assert reversals(0.003 * (1 - np.exp(-5 * T)), 5e-4) == (0, 0.0)


def test_noise_below_the_deadband_never_counts():
    noise = np.random.default_rng(0).normal(0.0, 5e-5, len(T))
    assert reversals(noise, 5e-4)[0] == 0


def test_one_overshoot_is_one_reversal_and_ringing_counts_each_turn():
    overshoot = np.where(T < 0.5, 4e-3 * T / 0.5, 4e-3 - 2e-3 * (T - 0.5) / 0.5)
    count, swing = reversals(overshoot, 5e-4)
    assert count == 1 and abs(swing - (overshoot[250] - overshoot[-1])) < 1e-12
    # 5 Hz over 1 s: ten turning points (the last one followed by the fall back towards 0).
    count, swing = reversals(2e-3 * np.sin(2 * np.pi * 5 * T), 5e-4)
    assert count == 10 and abs(swing - 4e-3) < 1e-5


def _series(meas_z, force_z, phase="penetrate"):
    n = len(meas_z)
    ts = {"t_s": T[:n], "phase": np.array([phase] * n)}
    for a in "xyz":
        ts[f"plan_{a}_m"] = np.zeros(n)
        ts[f"meas_{a}_m"] = np.zeros(n)
    ts["meas_z_m"] = np.asarray(meas_z, dtype=float)
    ts["fx_n"], ts["fy_n"], ts["fz_n"] = np.zeros(n), np.zeros(n), np.asarray(force_z, float)
    return ts


def test_depth_reached_counts_only_penetrate_and_drag_below_the_start_height():
    ts = _series(-np.linspace(0, 0.05, len(T)), np.zeros(len(T)))
    assert abs(depth_reached_m(ts) - 0.05) < 1e-12
    ts["phase"][:] = "lift"
    assert depth_reached_m(ts) == 0.0


def test_ringing_is_judged_only_in_the_window_after_first_contact():
    z = np.where(T < 0.6, 0.0, 2e-3 * np.sin(2 * np.pi * 10 * T))  # rings from 0.6 s on
    force = np.where(T >= 0.2, 10.0, 0.0)
    spec = RingingSpec(contact_force_n=6.0, window_s=0.3, deadband_m=5e-4)
    early = ringing(_series(z, force), spec)
    assert early.contact_t_s == 0.2 and early.reversals == 0
    late = ringing(_series(z, np.where(T >= 0.55, 10.0, 0.0)), spec)
    assert late.reversals >= 4 and late.ringing_m > 3e-3
    assert ringing(_series(z, np.zeros(len(T))), spec).contact_t_s is None
