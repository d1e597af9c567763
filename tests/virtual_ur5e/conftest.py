"""Fixtures for the virtual UR5e tests: one loopback address per test, servers, real clients.

The server runs in a child process (VirtualUR5eProcess) because ur_rtde's constructors keep the
GIL while they wait for the controller. Every test is guarded by a faulthandler timer that dumps
the stacks and ends the run instead of hanging, since a blocked C++ client call cannot be
interrupted from Python.
"""

from __future__ import annotations

import faulthandler
import os
import time
from collections.abc import Callable, Iterator

import pytest
from loopback import LoopbackHosts

from excavate.backends.virtual_ur5e import VirtualUR5eProcess

rtde_control = pytest.importorskip("rtde_control")
rtde_receive = pytest.importorskip("rtde_receive")
dashboard_client = pytest.importorskip("dashboard_client")

_TEST_TIMEOUT_S = 30.0
# Second octet from the pid (tests/loopback.py): this folder's range.
_HOSTS = LoopbackHosts(100 + os.getpid() % 100)


@pytest.fixture(autouse=True)
def _hang_guard() -> Iterator[None]:
    faulthandler.dump_traceback_later(_TEST_TIMEOUT_S, exit=True)
    try:
        yield
    finally:
        faulthandler.cancel_dump_traceback_later()


@pytest.fixture
def host() -> str:
    """A loopback address no other test of this run uses (127.P.N.X)."""
    return _HOSTS.next()


@pytest.fixture
def robot(host: str) -> Iterator[VirtualUR5eProcess]:
    """A running virtual UR5e with a short unlock delay."""
    server = VirtualUR5eProcess(host, unlock_delay_s=0.5).start()
    try:
        yield server
    finally:
        server.stop()


@pytest.fixture
def receive(robot: VirtualUR5eProcess) -> Iterator[object]:
    """RTDEReceiveInterface connected to ``robot``."""
    client = rtde_receive.RTDEReceiveInterface(robot.host)
    try:
        yield client
    finally:
        client.disconnect()


@pytest.fixture
def control(robot: VirtualUR5eProcess) -> Iterator[object]:
    """RTDEControlInterface connected to ``robot`` with its script uploaded."""
    client = rtde_control.RTDEControlInterface(robot.host)
    try:
        yield client
    finally:
        try:
            if client.isConnected():
                client.stopScript()
        finally:
            client.disconnect()


@pytest.fixture
def dashboard(robot: VirtualUR5eProcess) -> Iterator[object]:
    """DashboardClient connected to ``robot``."""
    client = dashboard_client.DashboardClient(robot.host)
    client.connect()
    try:
        yield client
    finally:
        if client.isConnected():
            client.disconnect()


def wait_for(predicate: Callable[[], bool], timeout: float = 3.0) -> bool:
    """Poll ``predicate`` every 5 ms until it holds or ``timeout`` passes; return its value."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.005)
    return predicate()
