"""Run a VirtualUR5e in a child process, for clients living in the same Python process.

ur_rtde's pybind11 bindings keep the GIL while the constructors of RTDEReceiveInterface and
RTDEControlInterface wait for the controller's replies. A server running in Python threads of
the same process then never gets to answer: the constructor deadlocks. Running the server in a
child process avoids that; :class:`VirtualUR5eProcess` forwards the same control API to it over
a pipe. Force functions cross the pipe pickled, so pass module-level callables or instances such
as :class:`~excavate.backends.virtual_ur5e.force.SpringWall`, not lambdas.
"""

from __future__ import annotations

import multiprocessing
import threading
from multiprocessing.connection import Connection
from types import TracebackType
from typing import Any

import numpy as np

from excavate.backends.virtual_ur5e.force import ForceFn
from excavate.backends.virtual_ur5e.server import VirtualUR5e

__all__ = ["VirtualUR5eProcess"]

_START_TIMEOUT_S = 30.0
_CALL_TIMEOUT_S = 10.0


def _child_main(conn: Connection, host: str, kwargs: dict[str, Any]) -> None:
    """Child process body: start the server, then serve calls until told to stop."""
    try:
        robot = VirtualUR5e(host, **kwargs).start()
    except Exception as exc:  # report any start failure (port taken, bad args) to the parent
        conn.send(("error", exc))
        return
    conn.send(("ok", None))
    try:
        while True:
            try:
                kind, name, args = conn.recv()
            except EOFError:
                return  # parent gone: shut down
            if kind == "stop":
                conn.send(("ok", None))
                return
            try:
                attr = getattr(robot, name)
                result = attr(*args) if kind == "call" else attr
                conn.send(("ok", result))
            except Exception as exc:  # hand the failure to the caller instead of dying
                conn.send(("error", exc))
    finally:
        robot.stop()


class VirtualUR5eProcess:
    """A :class:`VirtualUR5e` in a child process, with the same control API.

    Args:
        host: address to listen on (one loopback address per concurrent server).
        **kwargs: keyword arguments of :class:`VirtualUR5e` (``unlock_delay_s``,
            ``force_limit_n``, ``initial_pose``, ``force_fn`` (picklable), ...).
    """

    def __init__(self, host: str = "127.0.0.1", **kwargs: Any) -> None:  # noqa: ANN401
        self.host = host
        self._kwargs = kwargs
        self._conn: Connection | None = None
        self._process: multiprocessing.process.BaseProcess | None = None
        self._lock = threading.Lock()

    def start(self) -> VirtualUR5eProcess:
        """Spawn the child and wait until its ports are bound.

        Returns:
            self.

        Raises:
            OSError: the child could not bind (or any other start error, re-raised).
            RuntimeError: the child died or did not report within 30 s.
        """
        ctx = multiprocessing.get_context("spawn")  # no forking of the test process's threads
        parent, child = ctx.Pipe()
        self._process = ctx.Process(
            target=_child_main, args=(child, self.host, self._kwargs), daemon=True
        )
        self._process.start()
        child.close()
        self._conn = parent
        try:
            if not parent.poll(_START_TIMEOUT_S):
                raise TimeoutError(f"virtual UR5e on {self.host} did not start")
            status, payload = parent.recv()
        except (EOFError, TimeoutError) as exc:
            self.stop()
            raise RuntimeError(f"virtual UR5e process on {self.host} failed to start") from exc
        if status == "error":
            self.stop()
            raise payload
        return self

    def stop(self) -> None:
        """Stop the server and end the child (idempotent)."""
        if self._conn is not None:
            try:
                self._conn.send(("stop", "", ()))
                self._conn.poll(_CALL_TIMEOUT_S)
            except (OSError, EOFError):
                pass  # child already gone
            self._conn.close()
            self._conn = None
        if self._process is not None:
            self._process.join(_CALL_TIMEOUT_S)
            if self._process.is_alive():
                self._process.kill()
                self._process.join(_CALL_TIMEOUT_S)
            self._process = None

    def __enter__(self) -> VirtualUR5eProcess:
        return self.start()

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.stop()

    def _request(self, kind: str, name: str, *args: object) -> Any:  # noqa: ANN401
        with self._lock:
            if self._conn is None:
                raise RuntimeError("virtual UR5e process is not running")
            self._conn.send((kind, name, args))
            if not self._conn.poll(_CALL_TIMEOUT_S):
                raise TimeoutError(f"virtual UR5e did not answer {name}")
            status, payload = self._conn.recv()
        if status == "error":
            raise payload
        return payload

    # ----- the VirtualUR5e API, forwarded --------------------------------------------------

    def describe(self) -> str:
        """See :meth:`VirtualUR5e.describe`."""
        return self._request("call", "describe")

    def set_force_fn(self, force_fn: ForceFn | None) -> None:
        """See :meth:`VirtualUR5e.set_force_fn`; ``force_fn`` must be picklable."""
        self._request("call", "set_force_fn", force_fn)

    def trigger_protective_stop(self, reason: str = "triggered by test") -> None:
        """See :meth:`VirtualUR5e.trigger_protective_stop`."""
        self._request("call", "trigger_protective_stop", reason)

    def drop_connections(self) -> None:
        """See :meth:`VirtualUR5e.drop_connections`."""
        self._request("call", "drop_connections")

    @property
    def tcp_pose(self) -> np.ndarray:
        """Current TCP pose [x, y, z, rx, ry, rz]."""
        return self._request("get", "tcp_pose")

    @property
    def tcp_speed(self) -> np.ndarray:
        """TCP velocity [vx, vy, vz, wx, wy, wz] over the last period."""
        return self._request("get", "tcp_speed")

    @property
    def tcp_force(self) -> np.ndarray:
        """actual_TCP_force as reported (after zeroing)."""
        return self._request("get", "tcp_force")

    @property
    def runtime_state(self) -> int:
        """RTDE runtime_state (1 stopped, 2 playing, 4 paused)."""
        return self._request("get", "runtime_state")

    @property
    def robot_mode(self) -> int:
        """RTDE robot_mode (3 power off, 5 idle, 7 running)."""
        return self._request("get", "robot_mode")

    @property
    def safety_mode(self) -> int:
        """RTDE safety_mode (1 normal, 3 protective stop)."""
        return self._request("get", "safety_mode")

    @property
    def safety_status_bits(self) -> int:
        """RTDE safety_status_bits (bit 2 = protective stop)."""
        return self._request("get", "safety_status_bits")

    @property
    def is_protective_stopped(self) -> bool:
        """True while a protective stop is latched."""
        return self._request("get", "is_protective_stopped")

    @property
    def protective_stop_reason(self) -> str:
        """Why the current protective stop happened ("" when none)."""
        return self._request("get", "protective_stop_reason")

    @property
    def program_running(self) -> bool:
        """True while the uploaded control script is "running" (runtime_state PLAYING)."""
        return self._request("get", "program_running")

    @property
    def last_script(self) -> str | None:
        """The last complete program received on the script port."""
        return self._request("get", "last_script")

    @property
    def received_commands(self) -> list[int]:
        """Command ids of every input package the client sent, in order (0 = clear)."""
        return self._request("get", "received_commands")

    @property
    def dashboard_commands(self) -> list[str]:
        """Every dashboard command line received, in order."""
        return self._request("get", "dashboard_commands")

    @property
    def text_messages(self) -> list[str]:
        """Text messages clients sent over RTDE."""
        return self._request("get", "text_messages")

    @property
    def time_s(self) -> float:
        """Controller time (the RTDE timestamp), s."""
        return self._request("get", "time_s")
