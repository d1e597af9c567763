"""The UR5e backend over RTDE: the real ur_rtde 1.6.5 client against the virtual controller."""

from __future__ import annotations

import dataclasses
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from excavate.backends.base import (
    BackendError,
    ConnectionLostError,
    SafetyViolationError,
    ScoopSetup,
)
from excavate.backends.ur5e.backend import UR5eBackend
from excavate.backends.virtual_ur5e import SpringWall
from excavate.config.experiment import PStopLimits
from excavate.config.ur5e import UR5eBackendConfig
from excavate.geometry import rot_y
from excavate.records import TIMESERIES_COLUMNS, ScoopRecord, load_records, read_record
from excavate.runner import plan_for, run_experiment, scoop_tasks

from .conftest import experiment_dict, load, wait_for, write_config

SERVO_L, SERVO_STOP, TRIGGER_PSTOP, STOP_SCRIPT = 24, 16, 31, 255
UNLOCK = "unlock protective stop"
_CLI_TIMEOUT_S = 40.0


def rehearsal_config(host: str, **fields: object) -> UR5eBackendConfig:
    """The backend section of :func:`experiment_dict` (fast moves), with ``fields`` changed."""
    return UR5eBackendConfig(**{**experiment_dict(host)["backend"], **fields})


def _first_setup(tmp_path: Path, host: str) -> ScoopSetup:
    loaded = load(tmp_path / "plan.yaml", experiment_dict(host))
    experiment = loaded.experiment
    task = scoop_tasks(experiment)[0]
    trajectory = plan_for(experiment.conditions[0], task, 0.002)
    return ScoopSetup(
        start_pose=trajectory.poses[0],
        seed=task.seed,
        trial=task.trial,
        condition=task.condition,
        region_xy_m=trajectory.region_xy_m(),
    )


def test_whole_scoop_over_rtde_writes_simulator_format_records(tmp_path, host, start_server):
    robot = start_server()
    loaded = load(tmp_path / "exp.yaml", experiment_dict(host))
    outcome = run_experiment(loaded, tmp_path / "run", cache_dir=tmp_path / "cache")

    assert outcome.status == "completed"
    (record,) = load_records(tmp_path / "run", verify_timeseries=True)
    assert (record.status, record.backend, record.pstop) == ("ok", "ur5e", False)
    assert record.completion_pct == 100.0
    assert record.volume_cm3 == {"operator": None, "camera_heightmap": None}
    timing = record.timing
    assert timing["late"] is (timing["deadline_misses"] > 25)  # max_deadline_misses default
    assert 1.9 < timing["period_mean_ms"] < 3.0  # 2 ms when the machine is not overloaded
    print(f"RTDE loop timing: {timing}")
    # Same JSON fields and CSV columns as every other backend's records.
    data = json.loads((tmp_path / "run/scoops/base/trial_000.json").read_text())
    assert set(data) == {f.name for f in dataclasses.fields(ScoopRecord)}
    csv_lines = (tmp_path / "run/scoops/base/trial_000.csv").read_text().splitlines()
    assert tuple(csv_lines[0].split(",")) == TIMESERIES_COLUMNS
    assert len(csv_lines) - 1 == record.samples
    # Every period was one servoL, and disconnecting stopped servo mode and the script.
    commands = robot.received_commands
    assert commands.count(SERVO_L) == record.samples - 1
    assert commands[-4:] == [SERVO_STOP, 0, STOP_SCRIPT, 0] or commands[-3:] == [
        SERVO_STOP,
        0,
        STOP_SCRIPT,
    ]
    assert not robot.program_running
    assert UNLOCK not in robot.dashboard_commands


def test_unsafe_commands_are_refused_before_they_are_sent(tmp_path, host, start_server):
    robot = start_server()
    config = rehearsal_config(host, workspace_min_m=(0.05, -0.5, 0.0))
    with UR5eBackend(config, PStopLimits()) as backend:
        obs = backend.prepare_scoop(_first_setup(tmp_path, host))
        ok = obs.pose.copy()
        ok[0, 3] += 0.0002  # 0.1 m/s
        backend.command(ok)
        # The virtual controller reads the command on its own thread: wait for it to arrive
        # (counting at once failed under a loaded machine, 0 == 1, before the server had read it).
        assert wait_for(lambda: robot.received_commands.count(SERVO_L) == 1, timeout=5.0)
        sent = 1

        def moved(dx: float = 0.0, dz: float = 0.0, pitch: float = 0.0) -> np.ndarray:
            pose = ok.copy()
            pose[0, 3] += dx
            pose[2, 3] += dz
            pose[:3, :3] = rot_y(pitch) @ pose[:3, :3]
            return pose

        bad_poses = {
            "outside the workspace": moved(dz=-0.0003),  # below workspace_min z = 0
            "tip speed": moved(dx=0.0008),  # 0.4 m/s, within the 1 mm step limit
            "max_step_m": moved(dx=0.002),
            "max_rotation_step_rad": moved(pitch=0.05),
            "NaN": moved(dx=float("nan")),
        }
        for expected, pose in bad_poses.items():
            with pytest.raises(SafetyViolationError, match=expected):
                backend.command(pose)
        time.sleep(0.5)  # anything in flight would have arrived by now, also on a loaded machine
        commands = robot.received_commands
        assert commands.count(SERVO_L) == sent  # nothing unsafe reached the controller
        assert commands.count(SERVO_STOP) >= len(bad_poses)  # each refusal stopped the arm
        tcp = robot.tcp_pose
        assert tcp[2] >= -1e-9  # never went below the workspace
        assert abs(tcp[0] - ok[0, 3]) < 0.0005  # nor towards the too-fast targets


def test_protective_stop_mid_scoop_is_recorded_and_recovered(tmp_path, host, start_server):
    # A stiff wall 5 mm under the surface; the software P-stop trips at the condition's 60 N
    # (the virtual controller's own limit is set higher, at 90 N).
    robot = start_server(
        force_limit_n=90.0, force_fn=SpringWall(z0=-0.005, stiffness_n_per_m=20000.0)
    )
    data = experiment_dict(host, trials=2, pstop_unlock_wait_s=0.2)  # below the server's 0.5 s
    data["controller"] = {"type": "impedance", "stiffness_linear_n_m": 20000.0}
    outcome = run_experiment(
        load(tmp_path / "exp.yaml", data), tmp_path / "run", cache_dir=tmp_path / "cache"
    )

    assert outcome.status == "completed"
    records = load_records(tmp_path / "run", verify_timeseries=True)
    assert len(records) == 2
    for r in records:
        assert (r.status, r.pstop, r.pstop_phase, r.stop_reason) == (
            "ok",
            True,
            "penetrate",
            "protective stop",
        )
        assert 0.0 < r.pstop_time_s < r.phase_start_s["drag"]
        assert 60.0 < r.pstop_wrench[2] < 90.0
        assert r.completion_pct < 100.0
    # Each stop: the software trigger, then unlocks until the controller's 0.5 s had passed
    # (an early one is refused), then the script restarted for the next scoop.
    assert robot.received_commands.count(TRIGGER_PSTOP) == 2
    assert robot.dashboard_commands.count(UNLOCK) >= 3
    assert not robot.is_protective_stopped


def test_withdraw_waits_before_unlocking_then_lifts(tmp_path, host, start_server):
    robot = start_server()
    config = rehearsal_config(host, pstop_unlock_wait_s=0.6)
    with UR5eBackend(config, PStopLimits()) as backend:
        backend.prepare_scoop(_first_setup(tmp_path, host))
        robot.trigger_protective_stop("test")
        assert wait_for(lambda: backend.read().pstop, timeout=2.0)
        stopped_at = time.monotonic()
        z0 = backend.read().pose[2, 3]
        backend.withdraw(0.03)
        waited = time.monotonic() - stopped_at
        assert waited >= 0.6
        assert robot.dashboard_commands.count(UNLOCK) == 1  # waited long enough: no refusal
        assert backend.read().pose[2, 3] == pytest.approx(z0 + 0.03, abs=0.002)
        assert not backend.read().pstop and robot.program_running


#: A slow descent (the config's default speed) from 3 cm above the start, so stopL halts within
#: half a millimetre (0.02**2 / (2 * 0.5) m) of where the guard trips.
SLOW_DESCENT = {"descend_speed_m_s": 0.02, "approach_height_m": 0.03}
STOP_L = 33
#: The sensor reads 7 N too little in fz until it is zeroed (a payload error, say).
SENSOR_BIAS_N = -7.0


def _descend_onto_a_stone(tmp_path, host, start_server, check=None, **backend):
    """prepare_scoop with a stiff stone standing 1 cm above the start pose (2000 N/m: the start
    pose is 20 N into it), the sensor biased until zeroed. ``check(backend, robot)`` runs before
    disconnecting. Returns (the first reading, the stone's top z, the start pose's z)."""
    setup = _first_setup(tmp_path, host)
    start_z = float(setup.start_pose[2, 3])
    stone_z = start_z + 0.01
    wall = SpringWall(z0=stone_z, stiffness_n_per_m=2000.0, sensor_bias_fz_n=SENSOR_BIAS_N)
    robot = start_server(force_fn=wall)
    config = rehearsal_config(host, **SLOW_DESCENT, **backend)
    with UR5eBackend(config, PStopLimits()) as backend:
        obs = backend.prepare_scoop(setup)
        if check is not None:
            check(backend, robot)
    return obs, stone_z, start_z


def test_the_guarded_descent_stops_on_the_stone_and_stays_there(tmp_path, host, start_server):
    def stays(backend, robot):
        z = robot.tcp_pose[2]
        time.sleep(0.3)  # a moveL left running would go on into the stone
        assert robot.tcp_pose[2] == pytest.approx(z, abs=1e-4)
        assert STOP_L in robot.received_commands
        backend.command(backend.read().pose)  # the servo stream starts from the touched pose
        assert wait_for(lambda: robot.received_commands.count(SERVO_L) == 1, timeout=5.0)

    obs, stone_z, _ = _descend_onto_a_stone(
        tmp_path, host, start_server, check=stays, approach_stop_force_n=5.0
    )
    tip_z = obs.pose[2, 3]
    # 5 N is 2.5 mm into the stone; then the stopL's ramp (0.4 mm) and any late polls.
    assert stone_z - 0.005 < tip_z < stone_z - 0.0025
    assert 5.0 <= obs.wrench[2] < 10.0  # touched, not pressed in (the unguarded descent: 20 N)


def test_the_descent_presses_into_the_stone_and_the_first_reading_shows_it(
    tmp_path, host, start_server
):
    """Unguarded, the moveL reaches the start pose, 20 N into the stone. The sensor was zeroed
    in the air above it, so the first reading holds that load and not the bias (zeroed at the
    start it would read 0; never zeroed, 13 N)."""
    obs, _, start_z = _descend_onto_a_stone(tmp_path, host, start_server)
    assert obs.pose[2, 3] == pytest.approx(start_z, abs=0.002)
    assert obs.wrench[2] == pytest.approx(20.0, abs=2.0)


def test_a_guarded_descent_that_touches_too_high_fails_the_scoop_at_rest(
    tmp_path, host, start_server
):
    def never(backend, robot):
        raise AssertionError("prepare_scoop returned")

    # The stone's top is 10 mm above the start; 5 N is 2.5 mm into it, then the stopL's ramp
    # and, on a loaded machine, a few late polls: about 7 mm above the start, more than 4 mm.
    with pytest.raises(BackendError, match=r"touched [4-7]\.\d mm above the start pose, more than"):
        _descend_onto_a_stone(
            tmp_path,
            host,
            start_server,
            check=never,
            approach_stop_force_n=5.0,
            approach_stop_max_gap_m=0.004,
        )


def test_the_guarded_descent_through_air_reaches_the_start(tmp_path, host, start_server):
    start_server()
    setup = _first_setup(tmp_path, host)
    config = rehearsal_config(host, **SLOW_DESCENT, approach_stop_force_n=5.0)
    with UR5eBackend(config, PStopLimits()) as backend:
        obs = backend.prepare_scoop(setup)
    np.testing.assert_allclose(obs.pose[:3, 3], setup.start_pose[:3, 3], atol=0.002)


def test_config_waits_five_seconds_by_default():
    assert UR5eBackendConfig(host="10.0.0.2").pstop_unlock_wait_s == 5.0


# ----------------------------------------------------------------------------- CLI processes


def _start_cli(
    tmp_path: Path, host: str, trials: int, sigint_ignored: bool = False
) -> tuple[subprocess.Popen, Path]:
    """``excavate run ... --set backend.type=ur5e --set backend.host=HOST --yes`` in a child.

    ``sigint_ignored`` starts it as a shell starts a background job (``cmd &``, nohup): with
    SIGINT ignored, which Python then keeps unless told otherwise.
    """
    config = write_config(tmp_path / "exp.yaml", experiment_dict("192.0.2.1", trials=trials))
    run_dir = tmp_path / "run"
    env = {**os.environ, "EXCAVATE_NO_PROMPT": "1", "EXCAVATE_CACHE_DIR": str(tmp_path)}
    argv = [sys.executable, "-m", "excavate", "run", str(config), "--out", str(run_dir)]
    argv += ["--set", "backend.type=ur5e", "--set", f"backend.host={host}", "--yes"]
    log = open(tmp_path / "cli.log", "wb")  # noqa: SIM115 - closed with the process

    def ignore_sigint() -> None:
        signal.signal(signal.SIGINT, signal.SIG_IGN)

    process = subprocess.Popen(
        argv,
        stdin=subprocess.DEVNULL,
        stdout=log,
        stderr=log,
        env=env,
        preexec_fn=ignore_sigint if sigint_ignored else None,  # noqa: PLW1509 - test child only
    )
    return process, run_dir


def _wait_mid_second_scoop(robot, process: subprocess.Popen, run_dir: Path) -> None:
    first = run_dir / "scoops/base/trial_000.json"
    assert wait_for(lambda: first.exists() or process.poll() is not None, timeout=30.0)
    assert process.poll() is None, "the run ended before its second scoop"
    servo_before = robot.received_commands.count(SERVO_L)
    assert wait_for(
        lambda: robot.received_commands.count(SERVO_L) > servo_before + 100, timeout=15.0
    )


def _finish(process: subprocess.Popen, tmp_path: Path) -> int:
    try:
        return process.wait(timeout=_CLI_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        process.kill()
        pytest.fail("the run did not end:\n" + (tmp_path / "cli.log").read_text())


def test_lost_connection_mid_scoop_stops_the_run_and_keeps_records(tmp_path, host, start_server):
    # In a child process: ur_rtde 1.6.5's control interface reconnects by itself after a drop
    # and has been seen to segfault after a few rounds (docs/virtual_ur5e.md).
    robot = start_server()
    process, run_dir = _start_cli(tmp_path, host, trials=3)
    _wait_mid_second_scoop(robot, process, run_dir)
    robot.drop_connections()
    code = _finish(process, tmp_path)

    log = (tmp_path / "cli.log").read_text()
    assert code == 1, log
    assert json.loads((run_dir / "meta.json").read_text())["status"] == "failed"
    first = read_record(run_dir / "scoops/base/trial_000.json")
    second = read_record(run_dir / "scoops/base/trial_001.json")
    assert first is not None and first.status == "ok"
    assert second is not None and second.status == "failed"
    assert second.failure_reason.startswith("ConnectionLostError")
    assert not (run_dir / "scoops/base/trial_002.json").exists()  # the run stopped


@pytest.mark.parametrize(
    ("stop_signal", "sigint_ignored", "exit_code"),
    [(signal.SIGINT, False, 130), (signal.SIGINT, True, 130), (signal.SIGTERM, False, 143)],
    ids=["terminal", "background-job", "sigterm"],
)
def test_ctrl_c_or_sigterm_mid_scoop_stops_the_arm_and_keeps_records(
    tmp_path, host, start_server, stop_signal, sigint_ignored, exit_code
):
    robot = start_server()
    process, run_dir = _start_cli(tmp_path, host, trials=3, sigint_ignored=sigint_ignored)
    _wait_mid_second_scoop(robot, process, run_dir)
    n_before = len(robot.received_commands)
    process.send_signal(stop_signal)
    sent_at = time.monotonic()
    assert wait_for(lambda: not robot.program_running, timeout=5.0, poll_s=0.001)
    stop_latency_s = time.monotonic() - sent_at
    code = _finish(process, tmp_path)

    log = (tmp_path / "cli.log").read_text()
    assert code == exit_code, log
    assert json.loads((run_dir / "meta.json").read_text())["status"] == "interrupted"
    after = robot.received_commands[n_before:]
    assert SERVO_STOP in after and STOP_SCRIPT in after
    assert after.index(SERVO_STOP) < after.index(STOP_SCRIPT)
    assert stop_latency_s < 1.0, stop_latency_s  # includes pipe round trips to the server
    first = read_record(run_dir / "scoops/base/trial_000.json")  # verifies the CSV's hash
    assert first is not None and first.status == "ok"
    assert not (run_dir / "scoops/base/trial_001.json").exists()
    print(f"{stop_signal.name} -> program stopped in {stop_latency_s * 1e3:.0f} ms")


def test_no_controller_is_a_lost_connection(host):
    backend = UR5eBackend(rehearsal_config(host), PStopLimits())
    started = time.monotonic()
    with pytest.raises(ConnectionLostError, match="cannot set up the UR5e"):
        backend.connect()
    assert time.monotonic() - started < 10.0
    backend.disconnect()  # nothing left open; safe again
