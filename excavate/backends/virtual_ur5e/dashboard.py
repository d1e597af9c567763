"""Dashboard server of the virtual UR5e (port 29999): newline-terminated text commands.

Replies follow the e-Series dashboard server's wording where ur_rtde parses them (version,
serial number, remote control, unlock); the others are the controller's usual sentences.
"""

from __future__ import annotations

import logging
import socket

from excavate.backends.virtual_ur5e.controller import Controller, RobotMode, RuntimeState
from excavate.backends.virtual_ur5e.sockets import close_abruptly

__all__ = ["DashboardSession", "WELCOME"]

_log = logging.getLogger(__name__)

WELCOME = "Connected: Universal Robots Dashboard Server"

_ROBOT_MODE_NAMES = {
    RobotMode.POWER_OFF: "POWER_OFF",
    RobotMode.IDLE: "IDLE",
    RobotMode.RUNNING: "RUNNING",
}
_PROGRAM_STATE_NAMES = {
    RuntimeState.STOPPED: "STOPPED",
    RuntimeState.PLAYING: "PLAYING",
    RuntimeState.PAUSED: "PAUSED",
}
_PROGRAM_NAME = "rtde_control"


class DashboardSession:
    """Serves one dashboard connection until the client quits or the socket closes.

    Args:
        sock: the accepted connection.
        controller: shared controller state.
        polyscope_version: dotted version reported by ``PolyscopeVersion`` (N.N.N.N).
        serial_number: reply to ``get serial number``.
        command_log: list every received command line is appended to (shared across sessions).
    """

    def __init__(
        self,
        sock: socket.socket,
        controller: Controller,
        polyscope_version: str,
        serial_number: str,
        command_log: list[str],
    ) -> None:
        self._sock = sock
        self._controller = controller
        self._version = polyscope_version
        self._serial = serial_number
        self._command_log = command_log

    def run(self) -> None:
        """Greet, then answer one line per command (the session thread's body)."""
        try:
            self._sock.sendall((WELCOME + "\n").encode())
            buffer = b""
            while True:
                chunk = self._sock.recv(4096)
                if not chunk:
                    return
                buffer += chunk
                while b"\n" in buffer:
                    raw, buffer = buffer.split(b"\n", 1)
                    line = raw.decode("utf-8", errors="replace").strip()
                    reply, keep_open = self.answer(line)
                    self._sock.sendall((reply + "\n").encode())
                    if not keep_open:
                        return
        except OSError as exc:
            _log.debug("dashboard session ended: %r", exc)
        finally:
            self.close()

    def close(self) -> None:
        """Close the connection abruptly."""
        close_abruptly(self._sock)

    def answer(self, line: str) -> tuple[str, bool]:
        """Reply to one dashboard command.

        Args:
            line: the command without its newline.

        Returns:
            (reply, keep_open): the reply line and False when the client asked to quit.
        """
        self._command_log.append(line)
        c = self._controller
        cmd = line.strip()
        key = cmd.lower()
        with c.lock:
            if key == "polyscopeversion":
                return f"URSoftware {self._version} (Mar 01 2024)", True
            if key == "get serial number":
                return self._serial, True
            if key == "get robot model":
                return "UR5", True
            if key == "is in remote control":
                return "true", True
            if key == "unlock protective stop":
                return c.safety.unlock(c.time_s), True
            if key == "close safety popup":
                return "closing safety popup", True
            if key == "close popup":
                return "closing popup", True
            if key == "stop":
                c.stop_program()
                return "Stopped", True
            if key == "pause":
                return (
                    "Pausing program" if c.pause_program() else "Failed to execute: pause"
                ), True
            if key == "play":
                return (
                    "Starting program" if c.start_program() else "Failed to execute: play"
                ), True
            if key == "power on":
                if c.robot_mode == RobotMode.POWER_OFF:
                    c.set_robot_mode(RobotMode.IDLE)
                return "Powering on", True
            if key == "power off":
                c.set_robot_mode(RobotMode.POWER_OFF)
                return "Powering off", True
            if key == "brake release":
                c.set_robot_mode(RobotMode.RUNNING)
                return "Brake releasing", True
            if key == "robotmode":
                return f"Robotmode: {_ROBOT_MODE_NAMES.get(c.robot_mode, 'RUNNING')}", True
            if key in ("safetymode", "safetystatus"):
                name = "PROTECTIVE_STOP" if c.safety.protective_stopped else "NORMAL"
                return f"{'Safetymode' if key == 'safetymode' else 'Safetystatus'}: {name}", True
            if key == "programstate":
                state = _PROGRAM_STATE_NAMES.get(c.runtime_state, "STOPPED")
                return f"{state} {_PROGRAM_NAME}", True
            if key == "running":
                playing = c.runtime_state == RuntimeState.PLAYING
                return f"Program running: {str(playing).lower()}", True
            if key == "get loaded program":
                return "No program loaded", True
            if key == "isprogramsaved":
                return f"true {_PROGRAM_NAME}", True
            if key == "restart safety":
                c.safety.clear()
                return "Restarting safety", True
            if key.startswith("addtolog"):
                return "Added log message", True
            if key.startswith("popup"):
                return "showing popup", True
            if key.startswith("setuserrole"):
                return f"Setting user role: {cmd.split(maxsplit=1)[-1]}", True
            if key in ("quit", "close"):
                return "Disconnected", False
            if key == "shutdown":
                return "Shutting down", False
        _log.warning("dashboard command not understood: %r", cmd)
        return f"could not understand: '{cmd}'", True
