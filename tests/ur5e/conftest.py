"""Fixtures for the UR5e backend tests: the virtual controller in a child process, one loopback
address per test, small configs, and a hang guard (a blocked C++ client call cannot be
interrupted from Python, so a stuck test dumps its stacks and ends the run instead)."""

from __future__ import annotations

import faulthandler
import os
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml
from loopback import LoopbackHosts

from excavate.backends.virtual_ur5e import VirtualUR5eProcess
from excavate.config.loader import LoadedExperiment, load_experiment

pytest.importorskip("rtde_control")

_TEST_TIMEOUT_S = 60.0
# Second octet from the pid (tests/loopback.py): this folder's range.
_HOSTS = LoopbackHosts(200 + os.getpid() % 50)

#: The simulator's scoop mounting (sim.scoop.flange_to_tip of the default geometry) as a UR TCP.
SCOOP_TCP = [-0.0608, 0.0, 0.2129, 0.0, -2.8798, 0.0]
#: Near the first approach pose, so the rehearsal's first moveL is short.
NEAR_START = (0.40, -0.07, 0.10, 0.0, 1.047, 0.0)


@pytest.fixture(autouse=True)
def _hang_guard() -> Iterator[None]:
    faulthandler.dump_traceback_later(_TEST_TIMEOUT_S, exit=True)
    try:
        yield
    finally:
        faulthandler.cancel_dump_traceback_later()


@pytest.fixture(autouse=True)
def _no_prompt(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("EXCAVATE_NO_PROMPT", "1")


@pytest.fixture
def host() -> str:
    """A loopback address no other test of this run uses."""
    return _HOSTS.next()


@pytest.fixture
def start_server(host: str) -> Iterator[Callable[..., VirtualUR5eProcess]]:
    """Start a virtual UR5e on ``host`` with test-friendly defaults (stopped at teardown)."""
    servers: list[VirtualUR5eProcess] = []

    def start(**kwargs: Any) -> VirtualUR5eProcess:  # noqa: ANN401
        kwargs.setdefault("unlock_delay_s", 0.5)
        kwargs.setdefault("initial_pose", NEAR_START)
        server = VirtualUR5eProcess(host, **kwargs).start()
        servers.append(server)
        return server

    try:
        yield start
    finally:
        for server in servers:
            server.stop()


def experiment_dict(host: str, trials: int = 1, **backend: Any) -> dict[str, Any]:  # noqa: ANN401
    """A short scoop (about 1.3 s, a small rotation: the preview must pass) on a UR5e at ``host``, with a short P-stop wait."""
    return {
        "name": "hw_rehearsal",
        "seed": 0,
        "trials": trials,
        "backend": {
            "type": "ur5e",
            "host": host,
            "tcp_offset_m_rad": SCOOP_TCP,
            "pstop_unlock_wait_s": 0.6,
            "approach_speed_m_s": 0.25,
            "descend_speed_m_s": 0.1,
            # The virtual controller is a process of its own: on a 2-core CI machine with the
            # other test worker simulating beside it, it was once starved for 105 ms, past the
            # 0.1 s default. A dropped link (test_lost_connection_...) is still seen within 0.5 s.
            "stale_data_timeout_s": 0.5,
            **backend,
        },
        "scoop": {
            "depth_m": 0.02,
            "drag_length_m": 0.02,
            "penetrate_speed_m_s": 0.1,
            "drag_speed_m_s": 0.1,
            "scoop_duration_s": 0.4,
            "closing_angle_rad": 0.5,
            "lift_height_m": 0.03,
            "lift_speed_m_s": 0.1,
        },
    }


def write_config(path: Path, data: dict[str, Any]) -> Path:
    """Write an experiment dict as YAML."""
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def load(path: Path, data: dict[str, Any], sets: list[str] | None = None) -> LoadedExperiment:
    """Write and load an experiment."""
    return load_experiment(write_config(path, data), sets or [])


def wait_for(predicate: Callable[[], bool], timeout: float = 10.0, poll_s: float = 0.01) -> bool:
    """Poll ``predicate`` until it holds or ``timeout`` passes; return its last value."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(poll_s)
    return predicate()
