"""Virtual UR5e controller: a test double and rehearsal tool for the real ur_rtde client.

It speaks the controller side of RTDE (30004), the dashboard server (29999) and the script port
(30003) well enough for ``rtde_control``, ``rtde_receive`` and ``dashboard_client`` (ur_rtde
1.6.5) to connect and command a kinematic TCP model with a pluggable force model and a
protective stop. It is never a substitute for the real arm; see docs/virtual_ur5e.md.

Use :class:`VirtualUR5eProcess` when the ur_rtde client runs in the same Python process (tests):
the client's constructors hold the GIL while they wait for the server, so an in-process
:class:`VirtualUR5e` could never answer them.
"""

from __future__ import annotations

import threading

from excavate.backends.virtual_ur5e.commands import Command
from excavate.backends.virtual_ur5e.force import ForceFn, SpringWall, TimedPushes
from excavate.backends.virtual_ur5e.process import VirtualUR5eProcess
from excavate.backends.virtual_ur5e.server import (
    DASHBOARD_PORT,
    DEFAULT_TCP_POSE,
    RTDE_PORT,
    SCRIPT_PORT,
    VirtualUR5e,
)

__all__ = [
    "Command",
    "DASHBOARD_PORT",
    "DEFAULT_TCP_POSE",
    "ForceFn",
    "RTDE_PORT",
    "SCRIPT_PORT",
    "SpringWall",
    "TimedPushes",
    "VirtualUR5e",
    "VirtualUR5eProcess",
    "serve",
]


def serve(host: str, unlock_delay_s: float = 5.0) -> None:
    """Run a virtual UR5e on ``host`` until Ctrl-C (backs ``excavate virtual-ur5e``).

    Args:
        host: address to listen on, e.g. ``127.0.0.1`` (any 127.0.0.0/8 address works).
        unlock_delay_s: seconds after a protective stop before an unlock is accepted.
    """
    with VirtualUR5e(host, unlock_delay_s=unlock_delay_s) as robot:
        print(f"virtual UR5e listening on {robot.describe()} (Ctrl-C to stop)", flush=True)
        try:
            threading.Event().wait()
        except KeyboardInterrupt:
            print("virtual UR5e stopped", flush=True)
