"""``tune limits --from-hardware`` against the virtual UR5e: an operator's push, simulated by a
force that ramps with time, ends in a protective stop whose peak loads become F_max and T_max."""

from __future__ import annotations

import faulthandler
import os
from dataclasses import dataclass

import numpy as np
import pytest
from typer.testing import CliRunner

from excavate.cli import app
from excavate.tune.common import TuneError
from excavate.tune.limits import record_push

pytest.importorskip("rtde_receive")
from excavate.backends.virtual_ur5e import VirtualUR5eProcess  # noqa: E402

# Loopback addresses of their own, apart from the virtual_ur5e tests' 127.1xx.* range; the last
# octet follows the pid so concurrent pytest runs do not collide.
_FIRST = 10 + 3 * (os.getpid() % 80)


def _host(i: int) -> str:
    return f"127.0.99.{_FIRST + i}"


@dataclass(frozen=True)
class RampPush:
    """A push on the tip: after ``start_s`` the force grows at ``force_rate`` N/s (downwards) and
    the torque about z at ``torque_rate`` Nm/s. Module level, so it pickles to the child."""

    start_s: float = 1.0
    force_rate: float = 40.0
    torque_rate: float = 1.0

    def __call__(self, tcp_pose: np.ndarray, t: float) -> np.ndarray:
        s = max(0.0, t - self.start_s)
        return np.array([0.0, 0.0, -self.force_rate * s, 0.0, 0.0, self.torque_rate * s])


@pytest.fixture(autouse=True)
def _hang_guard():
    faulthandler.dump_traceback_later(40.0, exit=True)  # a blocked C++ call cannot be interrupted
    yield
    faulthandler.cancel_dump_traceback_later()


def test_the_peak_wrench_up_to_the_protective_stop_gives_the_limits(tmp_path):
    # 60 N after 1.5 s of ramp (t = 2.5 s); the torque is then 1.5 Nm, under its 10 Nm limit.
    host = _host(0)
    with VirtualUR5eProcess(host, force_fn=RampPush(), unlock_delay_s=0.5) as robot:
        push = record_push(host, timeout_s=15.0)
        assert robot.is_protective_stopped
        fragment = tmp_path / "raic.yaml"
        again = CliRunner().invoke(
            app,
            [
                "tune",
                "limits",
                "--from-hardware",
                "--host",
                host,
                "--yes",
                "--fragment",
                str(fragment),
            ],
        )
    # The stop latches on the first period over 60 N; a reading or two may follow it.
    assert 60.0 < push.peak_force_n < 60.0 + 40.0 * 0.02
    assert push.peak_torque_nm == pytest.approx(push.peak_force_n / 40.0, rel=0.02)
    assert push.samples > 100
    # The arm is still stopped: the command refuses to measure a push that cannot happen.
    assert again.exit_code == 1 and "protective stop already" in again.output
    assert not fragment.exists()


def test_the_command_writes_the_measured_limits(tmp_path):
    host = _host(1)
    fragment = tmp_path / "raic.yaml"
    with VirtualUR5eProcess(host, force_fn=RampPush(start_s=1.0, force_rate=60.0)):
        result = CliRunner().invoke(
            app,
            [
                "tune",
                "limits",
                "--from-hardware",
                "--host",
                host,
                "--yes",
                "--fragment",
                str(fragment),
            ],
        )
    assert result.exit_code == 0, result.output
    text = fragment.read_text()
    assert "measured on" in text and "cutoff_force_n: 15." in text


def test_no_protective_stop_within_the_timeout_is_an_error():
    host = _host(2)
    with VirtualUR5eProcess(host):
        with pytest.raises(TuneError, match="no protective stop within 1 s"):
            record_push(host, timeout_s=1.0)
