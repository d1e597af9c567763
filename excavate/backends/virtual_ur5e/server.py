"""VirtualUR5e: the listening sockets, the 500 Hz clock and the public test/rehearsal API.

The server listens on the real controller's fixed ports (29999 dashboard, 30003 script,
30004 RTDE) on one host address, because the ur_rtde client takes no port arguments for RTDE
and the script port. Several servers run side by side on different loopback addresses
(127.0.0.2, 127.0.0.3, ...).
"""

from __future__ import annotations

import logging
import math
import socket
import threading
import time
from collections.abc import Callable, Sequence
from types import TracebackType

import numpy as np

from excavate.backends.virtual_ur5e.arm import KinematicArm
from excavate.backends.virtual_ur5e.controller import Controller, RuntimeState
from excavate.backends.virtual_ur5e.dashboard import DashboardSession
from excavate.backends.virtual_ur5e.force import ForceFn, ForceModel
from excavate.backends.virtual_ur5e.rtde_session import RtdeSession
from excavate.backends.virtual_ur5e.safety import SafetySystem
from excavate.backends.virtual_ur5e.script_port import ScriptSession

__all__ = ["VirtualUR5e", "DASHBOARD_PORT", "SCRIPT_PORT", "RTDE_PORT", "DEFAULT_TCP_POSE"]

_log = logging.getLogger(__name__)

DASHBOARD_PORT = 29999
SCRIPT_PORT = 30003
RTDE_PORT = 30004
DEFAULT_TCP_POSE = (0.4, -0.1, 0.3, 0.0, math.pi, 0.0)  # tool pointing down, in front of base
_ACCEPT_POLL_S = 0.1  # how often accept loops look at the stop flag
_JOIN_TIMEOUT_S = 2.0

_Session = RtdeSession | DashboardSession | ScriptSession


class VirtualUR5e:
    """A virtual UR5e controller that the real ur_rtde client can connect to.

    Use as a context manager (``with VirtualUR5e("127.0.0.2") as robot: ...``) or call
    :meth:`start` and :meth:`stop`.

    Args:
        host: address to listen on (one loopback address per concurrent server).
        unlock_delay_s: how long after a protective stop ``unlock protective stop`` is refused.
        force_limit_n: force magnitude that triggers a protective stop, N.
        torque_limit_nm: torque magnitude that triggers a protective stop, Nm.
        pstop_load_time_constant_s: the lag through which the stop reads the wrench, s (0, the
            default: the wrench of the instant).
        pstop_debounce_s: how long the read load must stay beyond a limit before the stop, s.
        initial_pose: start TCP pose [x, y, z, rx, ry, rz] (m, rotation vector).
        max_tcp_speed: TCP linear speed cap for every motion, m/s.
        max_tcp_rot_speed: TCP angular speed cap for every motion, rad/s.
        force_fn: environment wrench function ``(tcp_pose, t) -> wrench6``; None = free space.
        force_noise_n: per-axis Gaussian force noise, N (0 = noiseless).
        torque_noise_nm: per-axis Gaussian torque noise, Nm.
        seed: noise seed.
        controller_version: (major, minor, bugfix, build) reported over RTDE; major > 3 makes
            the client use 500 Hz.
        serial_number: dashboard ``get serial number`` reply.
        period_s: control period, s.
    """

    def __init__(
        self,
        host: str = "127.0.0.1",
        *,
        unlock_delay_s: float = 5.0,
        force_limit_n: float = 60.0,
        torque_limit_nm: float = 10.0,
        pstop_load_time_constant_s: float = 0.0,
        pstop_debounce_s: float = 0.0,
        initial_pose: Sequence[float] = DEFAULT_TCP_POSE,
        max_tcp_speed: float = 1.0,
        max_tcp_rot_speed: float = 3.0,
        force_fn: ForceFn | None = None,
        force_noise_n: float = 0.0,
        torque_noise_nm: float = 0.0,
        seed: int = 0,
        controller_version: tuple[int, int, int, int] = (5, 11, 6, 1188),
        serial_number: str = "20235500001",
        period_s: float = 0.002,
    ) -> None:
        self.host = host
        self.controller = Controller(
            KinematicArm(initial_pose, max_tcp_speed, max_tcp_rot_speed),
            ForceModel(force_fn, force_noise_n, torque_noise_nm, seed),
            SafetySystem(
                force_limit_n,
                torque_limit_nm,
                unlock_delay_s,
                pstop_load_time_constant_s,
                pstop_debounce_s,
                period_s,
            ),
            period_s,
        )
        self._version = controller_version
        self._serial = serial_number
        self._stop = threading.Event()
        self._threads: list[threading.Thread] = []
        self._listeners: list[socket.socket] = []
        self._sessions: set[_Session] = set()
        self._sessions_lock = threading.Lock()
        self.text_messages: list[str] = []
        self.dashboard_commands: list[str] = []

    # ----- lifecycle -----------------------------------------------------------------------

    def start(self) -> VirtualUR5e:
        """Bind the three ports and start the clock and accept threads.

        Returns:
            self, so ``robot = VirtualUR5e(...).start()`` works.

        Raises:
            OSError: a port on ``host`` is taken (another server on the same address).
        """
        factories: dict[int, Callable[[socket.socket], _Session]] = {
            DASHBOARD_PORT: self._dashboard_session,
            SCRIPT_PORT: lambda sock: ScriptSession(sock, self.controller),
            RTDE_PORT: lambda sock: RtdeSession(
                sock, self.controller, self._version, self.text_messages.append
            ),
        }
        try:
            for port, factory in factories.items():
                listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
                # Tests restart servers on the same address at once; skip TIME_WAIT.
                listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
                self._listeners.append(listener)
                listener.bind((self.host, port))
                listener.listen(8)
                listener.settimeout(_ACCEPT_POLL_S)
                self._spawn(f"accept-{port}", self._accept_loop, listener, factory)
        except OSError:
            self.stop()
            raise
        self._spawn("clock", self._clock)
        _log.info("virtual UR5e listening on %s", self.describe())
        return self

    def stop(self) -> None:
        """Stop all threads and close every socket (idempotent)."""
        self._stop.set()
        for listener in self._listeners:
            listener.close()
        self.drop_connections()
        for thread in self._threads:
            if thread is not threading.current_thread():
                thread.join(_JOIN_TIMEOUT_S)
        self._listeners.clear()
        self._threads.clear()

    def __enter__(self) -> VirtualUR5e:
        return self.start()

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.stop()

    def describe(self) -> str:
        """Human-readable listening addresses.

        Returns:
            e.g. ``"127.0.0.2: dashboard 29999, script 30003, RTDE 30004"``.
        """
        return f"{self.host}: dashboard {DASHBOARD_PORT}, script {SCRIPT_PORT}, RTDE {RTDE_PORT}"

    # ----- failure injection and environment -----------------------------------------------

    def set_force_fn(self, force_fn: ForceFn | None) -> None:
        """Replace the environment wrench function (None = free space).

        Args:
            force_fn: ``(tcp_pose [x, y, z, rx, ry, rz], t) -> [fx, fy, fz, tx, ty, tz]``.
        """
        with self.controller.lock:
            self.controller.force.force_fn = force_fn

    def trigger_protective_stop(self, reason: str = "triggered by test") -> None:
        """Latch a protective stop now, as if a limit had been exceeded.

        Args:
            reason: kept in :attr:`protective_stop_reason`.
        """
        self.controller.protective_stop(reason)

    def drop_connections(self) -> None:
        """Close every client connection abruptly; the server keeps listening."""
        with self._sessions_lock:
            sessions = list(self._sessions)
            self._sessions.clear()
        for session in sessions:
            session.close()

    # ----- state for tests -----------------------------------------------------------------

    @property
    def tcp_pose(self) -> np.ndarray:
        """Current TCP pose [x, y, z, rx, ry, rz]."""
        with self.controller.lock:
            return self.controller.arm.pose

    @property
    def tcp_speed(self) -> np.ndarray:
        """TCP velocity [vx, vy, vz, wx, wy, wz] over the last period."""
        with self.controller.lock:
            return self.controller.arm.twist

    @property
    def tcp_force(self) -> np.ndarray:
        """actual_TCP_force as reported (after zeroing)."""
        with self.controller.lock:
            return self.controller.force.reading

    @property
    def runtime_state(self) -> int:
        """RTDE runtime_state (1 stopped, 2 playing, 4 paused)."""
        return self.controller.runtime_state

    @property
    def robot_mode(self) -> int:
        """RTDE robot_mode (3 power off, 5 idle, 7 running)."""
        return self.controller.robot_mode

    @property
    def safety_mode(self) -> int:
        """RTDE safety_mode (1 normal, 3 protective stop)."""
        return self.controller.safety.safety_mode

    @property
    def safety_status_bits(self) -> int:
        """RTDE safety_status_bits (bit 2 = protective stop)."""
        return self.controller.safety.status_bits

    @property
    def is_protective_stopped(self) -> bool:
        """True while a protective stop is latched."""
        return self.controller.safety.protective_stopped

    @property
    def protective_stop_reason(self) -> str:
        """Why the current protective stop happened ("" when none)."""
        return self.controller.safety.reason

    @property
    def program_running(self) -> bool:
        """True while the uploaded control script is "running" (runtime_state PLAYING)."""
        return self.controller.runtime_state == RuntimeState.PLAYING

    @property
    def last_script(self) -> str | None:
        """The last complete program received on the script port."""
        return self.controller.script

    @property
    def received_commands(self) -> list[int]:
        """Command ids of every input package the client sent, in order (0 = clear)."""
        with self.controller.lock:
            return list(self.controller.received_commands)

    @property
    def time_s(self) -> float:
        """Controller time (the RTDE timestamp), s."""
        return self.controller.time_s

    # ----- internals -----------------------------------------------------------------------

    def _spawn(self, name: str, target: Callable[..., None], *args: object) -> None:
        thread = threading.Thread(
            target=target, args=args, name=f"vur5e-{self.host}-{name}", daemon=True
        )
        self._threads.append(thread)
        thread.start()

    def _dashboard_session(self, sock: socket.socket) -> DashboardSession:
        version = ".".join(map(str, self._version))
        return DashboardSession(
            sock, self.controller, version, self._serial, self.dashboard_commands
        )

    def _accept_loop(
        self, listener: socket.socket, factory: Callable[[socket.socket], _Session]
    ) -> None:
        while not self._stop.is_set():
            try:
                sock, _ = listener.accept()
            except TimeoutError:
                continue
            except OSError:
                return  # listener closed by stop()
            sock.settimeout(None)
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            session = factory(sock)
            with self._sessions_lock:
                self._sessions.add(session)
            threading.Thread(
                target=self._run_session, args=(session,), name=f"vur5e-{self.host}", daemon=True
            ).start()

    def _run_session(self, session: _Session) -> None:
        try:
            session.run()
        finally:
            with self._sessions_lock:
                self._sessions.discard(session)

    def _clock(self) -> None:
        """Step the controller at its period against absolute deadlines (no drift)."""
        period = self.controller.period_s
        deadline = time.monotonic()
        while not self._stop.is_set():
            self.controller.step()
            deadline += period
            delay = deadline - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            elif delay < -0.1:
                deadline = time.monotonic()  # fell far behind (debugger, overload): resync
