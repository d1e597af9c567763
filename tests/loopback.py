"""Loopback addresses for the virtual UR5e tests: 127.A.B.C, never shared within a run.

The virtual UR5e listens on the real controller's fixed ports, so every server needs an address of
its own. A (the second octet) comes from the pid, so concurrent pytest runs on one machine do not
collide; B from the pytest-xdist worker (gw0, gw1, ...), so the workers of one run never do.
"""

from __future__ import annotations

import itertools
import os

#: This process's pytest-xdist worker index (0 without xdist).
WORKER = int(os.environ.get("PYTEST_XDIST_WORKER", "gw0").removeprefix("gw") or 0)


class LoopbackHosts:
    """Hands out fresh loopback addresses under one second octet.

    Args:
        octet2: the second octet (a range per test folder, offset by the pid).
    """

    def __init__(self, octet2: int) -> None:
        self._octet2 = octet2
        self._counter = itertools.count()

    def next(self) -> str:
        """An address no earlier call of this run returned."""
        n = next(self._counter)
        return f"127.{self._octet2}.{(4 * WORKER + n // 250) % 256}.{n % 250 + 2}"
