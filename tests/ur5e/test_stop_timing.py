"""Fitting the protective stop's load time constant to recorded pushes (``stop_timing``).

End to end: the virtual UR5e is given a stop of known timing (a 0.1 s lag, 10 ms debounce), a
schedule of pushes past 60 N is applied to its tool, the real ur_rtde receive interface records
the stream, and the fit must recover the time constant from it.
"""

from __future__ import annotations

import math
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from excavate.backends.ur5e.backend import UR5eBackend
from excavate.backends.ur5e.stop_timing import (
    FORCE_COLUMNS,
    armed_windows,
    consistent_range,
    fit_time_constant,
    load_recording,
    main,
    pushes,
    record,
)
from excavate.backends.virtual_ur5e import TimedPushes
from excavate.config.experiment import PStopLimits
from excavate.config.ur5e import UR5eBackendConfig

from .conftest import experiment_dict

LIMITS = PStopLimits(force_n=60.0, torque_nm=10.0)
TAUS_S = np.arange(0.0, 0.3001, 0.005)
FIT = {"force_limit_n": 60.0, "debounce_s": 0.01, "latency_s": 0.03, "jitter_s": 0.004}


def write_recording(path: Path, time_s, fx_n, mode, tz_nm=None) -> None:
    """A recording in ur_rtde's file format (the columns `record` writes): a force along x and,
    if given, a torque about z; the other components 0."""
    tz_nm = np.zeros(len(time_s)) if tz_nm is None else tz_nm
    header = ["timestamp", *FORCE_COLUMNS, "safety_mode"]
    lines = [",".join(header)]
    for t, fx, tz, m in zip(time_s, fx_n, tz_nm, mode, strict=True):
        zeros = ["0.000000"] * 4
        lines.append(",".join([f"{t:.6f}", f"{fx:.6f}", *zeros, f"{tz:.6f}", str(int(m))]))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def test_the_virtual_arm_s_stop_time_constant_is_recovered(start_server, tmp_path):
    """Pushes of 40 and 80 ms at 90 N pass a 0.1 s lag; a held push trips it after about
    0.1 s ln 3 + 10 ms = 120 ms. The fit keeps 0.1 s and rejects 0.05 s (which trips on the
    80 ms push) and 0.15 s (which trips later than the arm did)."""
    schedule = TimedPushes(((2.0, 0.04), (2.5, 0.08), (3.0, 0.6)))
    robot = start_server(force_fn=schedule, pstop_load_time_constant_s=0.1, pstop_debounce_s=0.01)
    out = tmp_path / "pushes.csv"
    # the recording starts before the first push (controller time 2 s) and covers the held one
    assert robot.time_s < 1.5
    # well past the stop (about 3.12 s), also if the virtual clock falls behind the wall's
    stops = record(robot.host, out, seconds=5.0 - robot.time_s)
    assert robot.is_protective_stopped
    assert stops == 1

    recording = load_recording(out, rest_s=0.2)
    assert [w.stopped for w in armed_windows(recording)] == [True]
    found = pushes(recording, 60.0, 0.03)
    assert [p.stop_after_s is None for p in found] == [True, True, False]
    assert [p.past_limit_s for p in found[:2]] == pytest.approx([0.04, 0.08], abs=0.015)
    assert found[2].stop_after_s == pytest.approx(0.12, abs=0.03)
    assert max(p.peak_force_n for p in found) == pytest.approx(90.0)
    outcomes = {round(o.tau_s, 3): o for o in fit_time_constant(recording, TAUS_S, **FIT)}
    assert outcomes[0.1].consistent, outcomes[0.1]
    assert outcomes[0.05].early == 1  # trips on the 80 ms push, where the arm did not stop
    assert outcomes[0.15].missed == 1  # would trip later than the arm stopped
    low, high = consistent_range(list(outcomes.values()))
    assert low <= 0.1 <= high and high - low <= 0.04


def test_a_synthetic_recording_gives_the_stop_s_lead_and_the_range(tmp_path):
    """A held 80 N push from rest with the stop reported 132 ms later: at 0 s the emulation
    trips after 10 ms, far too early for a 30 ms latency; at 0.1 s, 0.1 ln 4 + 10 ms = 149 ms,
    after the report (missed). The range lies between."""
    period = 0.002
    t = np.arange(0.0, 2.0, period)
    fx = np.where(t >= 1.0, 80.0, 0.0)
    stop_at = 1.0 + 0.132
    mode = np.where(t >= stop_at - 1e-9, 3, 1)
    path = tmp_path / "rec.csv"
    write_recording(path, t, fx, mode)
    recording = load_recording(path)
    outcomes = fit_time_constant(recording, TAUS_S, **{**FIT, "jitter_s": 0.0})
    by_tau = {round(o.tau_s, 3): o for o in outcomes}
    assert by_tau[0.0].early == 1
    assert by_tau[0.1].missed == 1
    low, high = consistent_range(outcomes)
    # the emulated trip comes about tau ln 4 + 10 ms after the push begins (past 60 N once
    # 80 (1 - exp(-t / tau)) > 60, then the debounce's 5 periods), and must fall within the 30 ms
    # before the report at 132 ms: tau ln 4 in about [92, 122] ms, tau in [0.066, 0.088] s
    assert 0.065 <= low <= 0.075 and 0.08 <= high <= 0.09, (low, high)
    for tau in np.arange(low, high + 1e-9, 0.005):
        assert by_tau[round(tau, 3)].consistent
        assert 0.0 <= by_tau[round(tau, 3)].lead_s[0] <= 0.03


def test_gaps_and_repeated_samples_are_held_on_the_grid(tmp_path):
    t = np.array([0.0, 0.002, 0.002, 0.004, 0.012, 0.014] + list(0.016 + 0.002 * np.arange(400)))
    fx = np.where(t >= 0.012, 5.0, 1.0)
    fx[1], fx[2] = 2.0, 3.0  # the first row of a repeated timestamp is kept
    path = tmp_path / "rec.csv"
    write_recording(path, t, fx, np.ones(len(t)))
    recording = load_recording(path, rest_s=0.005)
    assert len(recording.gaps_s) == 1
    assert recording.gaps_s[0] == pytest.approx((0.004, 0.008))
    assert recording.largest_gap_s == pytest.approx(0.008)
    # the rest mean (1, 2, 1 at 0, 2, 4 ms) is the zero; 6-10 ms hold the 4 ms sample
    rest = (1.0 + 2.0 + 1.0) / 3
    np.testing.assert_allclose(recording.wrench[:7, 0], np.array([1, 2, 1, 1, 1, 1, 5]) - rest)


def test_bad_recordings_and_an_existing_output_are_refused(tmp_path, capsys):
    path = tmp_path / "rec.csv"
    path.write_text("timestamp,safety_mode\n0.0,1\n", encoding="utf-8")
    with pytest.raises(SystemExit) as exit_info:
        main(["fit", str(path)])
    assert exit_info.value.code == 2
    assert "no column 'actual_TCP_force_0'" in capsys.readouterr().err

    t = np.arange(0.0, 1.0, 0.002)
    write_recording(path, t, np.zeros(len(t)), np.where(t < 0.1, 3, 1))
    with pytest.raises(SystemExit) as exit_info:
        main(["fit", str(path)])
    assert exit_info.value.code == 2
    assert "not in normal mode during the first 0.5 s" in capsys.readouterr().err

    with pytest.raises(SystemExit) as exit_info:
        main(["record", "--host", "127.0.0.1", "--out", str(path)])
    assert exit_info.value.code == 2
    assert "exists" in capsys.readouterr().err
    assert path.read_text(encoding="utf-8").startswith("timestamp,")  # untouched

    header = ",".join(["timestamp", *FORCE_COLUMNS, "safety_mode"])
    for text, message in [
        (header + "\n", "no samples"),  # a recording stopped at once
        (header + "\n0.0,0,0,0,0,0,0,1\n0.002,0,0\n", "rec.csv:3: 3 fields, 8 expected"),
        (header + "\n0.0,0,0,0,0,0,0,x\n", "rec.csv:2: a field is not a number"),
        (header + "\n0.0,0,0,nan,0,0,0,1\n", "rec.csv:2: a field is not finite"),
    ]:
        path.write_text(text, encoding="utf-8")
        with pytest.raises(SystemExit) as exit_info:
            main(["fit", str(path)])
        assert exit_info.value.code == 2
        assert message in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_info:
        main(["fit", str(tmp_path / "missing.csv")])
    assert exit_info.value.code == 2
    assert "missing.csv" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_info:
        main(["fit", str(path), "--tau-step-s", "0"])
    assert exit_info.value.code == 2
    assert "must be a finite number above 0, got 0" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_info:
        main(["fit", str(path), "--jitter-s", "inf"])
    assert exit_info.value.code == 2
    assert "must be a finite number of 0 or more, got inf" in capsys.readouterr().err


def test_the_fit_judges_the_force_alone_unless_a_torque_limit_is_given(tmp_path):
    """The UR's safety system has no tool-torque limit: a 300 ms lean at 12.5 Nm (50 N) that the
    arm let pass must not count against any time constant unless a torque limit is asked for."""
    t = np.arange(0.0, 2.0, 0.002)
    fx = np.where((t >= 0.7) & (t < 1.0), 50.0, 0.0) + np.where(t >= 1.2, 80.0, 0.0)
    path = tmp_path / "rec.csv"
    torque = np.where((t >= 0.7) & (t < 1.0), 12.5, 0.0)
    write_recording(path, t, fx, np.where(t >= 1.332 - 1e-9, 3, 1), tz_nm=torque)
    recording = load_recording(path)
    force_only = fit_time_constant(recording, TAUS_S, **FIT)
    assert consistent_range(force_only) is not None
    with_torque = fit_time_constant(recording, TAUS_S, **FIT, torque_limit_nm=10.0)
    assert consistent_range(with_torque) is None


def test_a_push_released_just_before_the_stop_shows_is_the_stop_s(tmp_path):
    t = np.arange(0.0, 2.0, 0.002)
    fx = np.where((t >= 1.2) & (t < 1.326), 80.0, 0.0)
    path = tmp_path / "rec.csv"
    write_recording(path, t, fx, np.where(t >= 1.332 - 1e-9, 3, 1))
    (push,) = pushes(load_recording(path), 60.0, 0.03)
    assert push.past_limit_s == pytest.approx(0.126)
    assert push.stop_after_s == pytest.approx(0.132)
    (push,) = pushes(load_recording(path), 60.0, 0.002)  # a latency too short to claim it
    assert push.stop_after_s is None


def test_a_gap_next_to_a_stop_is_warned_of(tmp_path, capsys):
    t = np.arange(0.0, 2.0, 0.002)
    keep = (t < 1.317) | (t > 1.331)  # no sample from 1.316 s to the stop at 1.332 s
    fx = np.where(t >= 1.2, 80.0, 0.0)
    path = tmp_path / "rec.csv"
    write_recording(path, t[keep], fx[keep], np.where(t >= 1.332 - 1e-9, 3, 1)[keep])
    with pytest.raises(SystemExit):
        main(["fit", str(path)])
    printed = capsys.readouterr().out
    assert "1 gaps between samples, the longest 16 ms" in printed
    assert "warning: 16 ms without a sample at 1.316 s, next to the stop at 1.332 s" in printed
    # one skipped sample is within the fit's jitter: no warning
    keep = np.abs(t - 1.330) > 1e-9
    write_recording(path, t[keep], fx[keep], np.where(t >= 1.332 - 1e-9, 3, 1)[keep])
    with pytest.raises(SystemExit):
        main(["fit", str(path)])
    printed = capsys.readouterr().out
    assert "1 gaps between samples, the longest 4 ms" in printed and "warning" not in printed


def test_the_fit_command_prints_the_range_and_the_stretches(tmp_path, capsys):
    t = np.arange(0.0, 2.0, 0.002)
    fx = np.where((t >= 0.8) & (t < 0.84), 90.0, 0.0) + np.where(t >= 1.2, 80.0, 0.0)
    write_recording(tmp_path / "rec.csv", t, fx, np.where(t >= 1.332 - 1e-9, 3, 1))
    with pytest.raises(SystemExit) as exit_info:
        main(["fit", str(tmp_path / "rec.csv"), "--tau-max-s", "0.2"])
    assert exit_info.value.code == 0
    printed = capsys.readouterr().out
    assert "1 armed stretches, 1 protective stops, 2 pushes past 60 N" in printed
    assert "push 0: at 0.80 s, 40 ms past the limit, peak 90 N, passed" in printed
    assert "push 1: at 1.20 s, 132 ms past the limit, peak 80 N, protective stop" in printed
    # the held push alone allows tau from about 0.066 s (above); the 40 ms push passes those
    assert "consistent: pstop_load_time_constant_s from 0.07" in printed
    # a recording nothing explains: a stop with no load at all
    write_recording(tmp_path / "none.csv", t, np.zeros(len(t)), np.where(t >= 1.5, 3, 1))
    with pytest.raises(SystemExit) as exit_info:
        main(["fit", str(tmp_path / "none.csv")])
    assert exit_info.value.code == 1
    assert "no time constant explains every stretch" in capsys.readouterr().out


def _first_software_stop(robot, host: str, tau_s: float, pushes) -> tuple[float, float, float]:
    """Connect the ur5e backend with ``pstop_load_time_constant_s = tau_s``, give the virtual
    arm ``pushes(brief, held)`` (controller times, far enough ahead to be set before they begin)
    and read until the software P-stop trips. Returns (its controller time, brief, held)."""
    config = UR5eBackendConfig(
        **{**experiment_dict(host)["backend"], "pstop_load_time_constant_s": tau_s}
    )
    with UR5eBackend(config, PStopLimits()) as backend:
        brief = robot.time_s + 1.0
        held = brief + 0.5
        robot.set_force_fn(pushes(brief, held))
        assert robot.time_s < brief - 0.1
        while True:
            obs = backend.read()
            if obs.pstop:
                break
            assert obs.t_s < held + 1.0, "no stop"
            time.sleep(0.001)
    assert robot.is_protective_stopped
    return obs.t_s, brief, held


@pytest.mark.parametrize("tau_s", [0.0, 0.1])
def test_the_hardware_backend_s_software_stop_reads_through_the_time_constant(
    start_server, host, tau_s
):
    """The ur5e backend's software P-stop with ``pstop_load_time_constant_s``: at 0 it stops on an
    80 ms push of 90 N; at 0.1 s it lets that push pass (the estimate reaches 50 N) and stops a
    held one about 0.1 s ln 3 = 110 ms (plus the 6 ms debounce) after it begins. The
    controller's own limit is out of reach (200 N)."""
    robot = start_server(force_limit_n=200.0)
    stopped_at, brief, held = _first_software_stop(
        robot, host, tau_s, lambda brief, held: TimedPushes(((brief, 0.08), (held, 0.6)))
    )
    if tau_s == 0.0:
        assert brief <= stopped_at <= brief + 0.08
    else:
        assert held + 0.1 <= stopped_at <= held + 0.1 * math.log(3.0) + 0.006 + 0.05


def test_the_hardware_backend_judges_the_torque_at_once_whatever_the_lag(start_server, host):
    """The software stop is the arm's only tool-torque limit: with a 0.1 s lag on the force, an
    80 ms twist of 12 Nm (no force) still stops the arm within it."""
    robot = start_server(force_limit_n=200.0)
    stopped_at, brief, _ = _first_software_stop(
        robot,
        host,
        0.1,
        lambda brief, held: TimedPushes(((brief, 0.08),), force_n=0.0, torque_nm=12.0),
    )
    assert brief <= stopped_at <= brief + 0.08


def test_record_stops_with_an_error_when_the_link_drops_and_keeps_what_came(start_server, tmp_path):
    robot = start_server()
    out = tmp_path / "pushes.csv"
    threading.Timer(1.0, robot.drop_connections).start()
    with pytest.raises(RuntimeError, match="lost the link to the arm"):
        record(robot.host, out, seconds=10.0)
    assert len(out.read_text(encoding="utf-8").splitlines()) > 100  # about 1 s at 500 Hz


def test_the_software_stop_s_judged_load_force_lagged_torque_at_once(host):
    """The ur5e backend's judged load (no arm needed): at 0 the reading itself; with a lag the
    force follows over the controller time between new samples, the torque is the reading's, a
    non-finite reading is judged as it is, and a clock that runs backwards starts the lag again."""
    config = experiment_dict(host)["backend"]
    instant = UR5eBackend(UR5eBackendConfig(**config), PStopLimits())
    reading = np.array([70.0, 0.0, 0.0, 0.0, 0.0, 11.0])
    assert instant._follow_load(1.0, reading) is reading

    lagged = UR5eBackend(
        UR5eBackendConfig(**{**config, "pstop_load_time_constant_s": 0.1}), PStopLimits()
    )
    first = lagged._follow_load(1.000, reading)
    assert first[0] == pytest.approx(70.0 * (1 - math.exp(-0.002 / 0.1)))  # one period
    assert first[5] == 11.0  # the torque at once
    again = lagged._follow_load(1.000, reading)  # the same sample read again: no step
    np.testing.assert_array_equal(again, first)
    later = lagged._follow_load(1.100, reading)  # 0.1 s on: one time constant closer
    assert later[0] == pytest.approx(70.0 - (70.0 - first[0]) * math.exp(-1.0))
    broken = np.array([np.nan, 0.0, 0.0, 0.0, 0.0, 0.0])
    assert lagged._follow_load(1.102, broken) is broken
    restarted = lagged._follow_load(0.5, np.zeros(6))  # the controller's clock restarted
    assert restarted[0] == pytest.approx(later[0] * math.exp(-0.002 / 0.1))
