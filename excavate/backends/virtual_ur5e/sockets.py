"""Socket helpers shared by the virtual controller's three servers."""

from __future__ import annotations

import socket


def close_abruptly(sock: socket.socket) -> None:
    """Shut a connection down both ways and close it; the client sees a reset or EOF.

    Args:
        sock: a connected socket (already shut down by the peer is fine).
    """
    try:
        sock.shutdown(socket.SHUT_RDWR)
    except OSError:
        pass  # the peer already went away
    sock.close()
