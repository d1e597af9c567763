"""Script port of the virtual UR5e (30003): receives the client's URScript program.

RTDEControlInterface only writes its ``def rtde_control(): ... end`` program here and never
reads. The virtual controller does not interpret URScript: a complete program (a top-level
``def`` closed by its final ``end``) counts as "program running"; the commands it would execute
are modelled by :mod:`excavate.backends.virtual_ur5e.controller`.
"""

from __future__ import annotations

import logging
import socket

from excavate.backends.virtual_ur5e.controller import Controller
from excavate.backends.virtual_ur5e.sockets import close_abruptly

__all__ = ["ScriptSession", "is_complete_program"]

_log = logging.getLogger(__name__)


def is_complete_program(text: str) -> bool:
    """Whether ``text`` holds a whole top-level URScript function definition.

    Args:
        text: received script text so far.

    Returns:
        True when it starts with ``def`` and its last non-blank line is an unindented ``end``.
    """
    lines = [line for line in text.splitlines() if line.strip()]
    return bool(lines) and lines[0].startswith("def ") and lines[-1].rstrip() == "end"


class ScriptSession:
    """Reads one script connection; every complete program received (re)starts the program.

    Args:
        sock: the accepted connection.
        controller: shared controller state.
    """

    def __init__(self, sock: socket.socket, controller: Controller) -> None:
        self._sock = sock
        self._controller = controller

    def run(self) -> None:
        """Read until the client closes, starting each complete program (thread body)."""
        text = ""
        try:
            while True:
                chunk = self._sock.recv(65536)
                if not chunk:
                    break
                text += chunk.decode("utf-8", errors="replace")
                # The client may keep the socket open after sending, so start as soon as the
                # program is whole instead of waiting for EOF.
                if is_complete_program(text):
                    started = self._controller.start_program(text)
                    _log.info("script received (%d chars), running: %s", len(text), started)
                    text = ""
        except OSError as exc:
            _log.debug("script session ended: %r", exc)
        finally:
            self.close()

    def close(self) -> None:
        """Close the connection abruptly."""
        close_abruptly(self._sock)
