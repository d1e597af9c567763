"""One RTDE client connection (port 30004): setup handshake, input packages, output stream.

The reader (the session's own thread) answers exactly one reply per setup request, as the
client expects; the output stream only starts after ``S`` (start), in a second thread that sends
one data package per controller step (or every k-th step for a lower requested frequency).
"""

from __future__ import annotations

import logging
import socket
import struct
import threading
from collections.abc import Callable

from excavate.backends.virtual_ur5e.controller import Controller
from excavate.backends.virtual_ur5e.rtde_protocol import (
    HEADER,
    MSG_DATA_PACKAGE,
    MSG_GET_URCONTROL_VERSION,
    MSG_PAUSE,
    MSG_REQUEST_PROTOCOL_VERSION,
    MSG_SETUP_INPUTS,
    MSG_SETUP_OUTPUTS,
    MSG_START,
    MSG_TEXT_MESSAGE,
    Recipe,
    frame,
    parse_names,
)
from excavate.backends.virtual_ur5e.sockets import close_abruptly

__all__ = ["RtdeSession", "recv_exact"]

_log = logging.getLogger(__name__)


def recv_exact(sock: socket.socket, n: int) -> bytes:
    """Read exactly ``n`` bytes.

    Args:
        sock: a connected socket.
        n: byte count.

    Returns:
        The bytes.

    Raises:
        ConnectionError: the peer closed the connection first.
    """
    chunks = bytearray()
    while len(chunks) < n:
        chunk = sock.recv(n - len(chunks))
        if not chunk:
            raise ConnectionError("peer closed the connection")
        chunks += chunk
    return bytes(chunks)


class RtdeSession:
    """Serves one RTDE connection until the client leaves or :meth:`close` is called.

    Args:
        sock: the accepted connection.
        controller: shared controller state.
        version: (major, minor, bugfix, build) reported for ``v``; major > 3 is e-Series.
        on_text: called with each text message the client sends (``M``).
    """

    def __init__(
        self,
        sock: socket.socket,
        controller: Controller,
        version: tuple[int, int, int, int],
        on_text: Callable[[str], None],
    ) -> None:
        self._sock = sock
        self._controller = controller
        self._version = version
        self._on_text = on_text
        self._send_lock = threading.Lock()
        self._protocol = 2  # ur_rtde skips the version request when it reconnects
        self._outputs: list[tuple[Recipe, int]] = []  # (recipe, send every k-th step)
        self._inputs: dict[int, Recipe] = {}
        self._streaming = threading.Event()
        self._closed = threading.Event()
        self._writer: threading.Thread | None = None

    def run(self) -> None:
        """Read and answer requests until the connection ends (the session thread's body)."""
        try:
            while not self._closed.is_set():
                size, msg_type = HEADER.unpack(recv_exact(self._sock, HEADER.size))
                body = recv_exact(self._sock, size - HEADER.size)
                self._handle(msg_type, body)
        except (OSError, ValueError, struct.error) as exc:
            # Client gone, connection dropped on purpose, or a malformed package: end the
            # session; the client reconnects with a fresh handshake if it wants to.
            _log.debug("RTDE session ended: %r", exc)
        finally:
            self.close()

    def close(self) -> None:
        """End the session abruptly (the client sees a reset or EOF)."""
        self._closed.set()
        self._streaming.clear()
        close_abruptly(self._sock)

    def _send(self, msg_type: int, payload: bytes) -> None:
        with self._send_lock:
            self._sock.sendall(frame(msg_type, payload))

    def _handle(self, msg_type: int, body: bytes) -> None:
        if msg_type != MSG_DATA_PACKAGE:
            _log.debug("RTDE request %r, %d bytes: %r", chr(msg_type), len(body), body[:60])
        if msg_type == MSG_REQUEST_PROTOCOL_VERSION:
            (requested,) = struct.unpack(">H", body)
            accepted = requested in (1, 2)
            if accepted:
                self._protocol = requested
            self._send(msg_type, struct.pack(">B", accepted))
        elif msg_type == MSG_GET_URCONTROL_VERSION:
            self._send(msg_type, struct.pack(">IIII", *self._version))
        elif msg_type == MSG_SETUP_OUTPUTS:
            self._setup_outputs(body)
        elif msg_type == MSG_SETUP_INPUTS:
            names = parse_names(body)
            recipe = Recipe.negotiate(len(self._inputs) + 1, names)
            if recipe.valid:
                self._inputs[recipe.recipe_id] = recipe
                self._controller.note_input_recipe(names)
            self._send(msg_type, recipe.setup_reply())
        elif msg_type == MSG_START:
            self._send(msg_type, struct.pack(">B", True))
            self._start_stream()
        elif msg_type == MSG_PAUSE:
            self._streaming.clear()
            self._send(msg_type, struct.pack(">B", True))
        elif msg_type == MSG_DATA_PACKAGE:
            recipe = self._inputs.get(body[0]) if body else None
            if recipe is not None:
                self._controller.write_inputs(recipe.unpack(body))
        elif msg_type == MSG_TEXT_MESSAGE:
            self._on_text(self._decode_text(body))
        else:
            _log.warning("RTDE message type %r ignored", chr(msg_type))

    def _setup_outputs(self, body: bytes) -> None:
        frequency = 0.0
        if self._protocol >= 2:  # protocol 1 has no frequency field
            (frequency,) = struct.unpack(">d", body[:8])
            body = body[8:]
        recipe = Recipe.negotiate(len(self._outputs) + 1, parse_names(body))
        if recipe.valid:
            rate = 1.0 / self._controller.period_s
            every = max(1, round(rate / frequency)) if frequency > 0 else 1
            self._outputs.append((recipe, every))
        else:
            missing = [
                n for n, t in zip(recipe.names, recipe.types, strict=True) if t == "NOT_FOUND"
            ]
            _log.warning("RTDE outputs not found: %s", missing)
        self._send(MSG_SETUP_OUTPUTS, recipe.setup_reply())

    def _decode_text(self, body: bytes) -> str:
        if self._protocol >= 2 and body:
            # v2: uint8 length + message, uint8 length + source, uint8 warning level
            length = body[0]
            return body[1 : 1 + length].decode("utf-8", errors="replace")
        return body.decode("utf-8", errors="replace")

    def _start_stream(self) -> None:
        self._streaming.set()
        if self._writer is None:
            self._writer = threading.Thread(target=self._stream, name="rtde-stream", daemon=True)
            self._writer.start()

    def _stream(self) -> None:
        tick = self._controller.tick
        try:
            while not self._closed.is_set():
                tick = self._controller.wait_tick(tick, timeout=0.1)
                if not self._streaming.is_set():
                    continue
                for recipe, every in self._outputs:
                    if tick % every == 0:
                        values = self._controller.read_outputs(recipe.names)
                        self._send(MSG_DATA_PACKAGE, recipe.pack(values))
        except OSError as exc:
            _log.debug("RTDE stream ended: %r", exc)
            self.close()
