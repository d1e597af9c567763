"""Command ids and register layout of ur_rtde 1.6.5's control script, as the controller sees them.

RTDEControlInterface writes a command id to ``input_int_register_0`` and its arguments to
``input_double_register_0..`` / ``input_int_register_1..`` (all shifted by 24 with the upper-range
flag). The script it uploads answers through ``output_int_register_0``: 1 ready, 2 done. These
numbers were read from the script the 1.6.5 client uploaded to this server and from the
packages it sent (see docs/virtual_ur5e.md).
"""

from __future__ import annotations

import enum

__all__ = [
    "Command",
    "REALTIME_COMMANDS",
    "SCRIPT_READY",
    "SCRIPT_DONE",
    "UPPER_RANGE_OFFSET",
]


class Command(enum.IntEnum):
    """Command ids the virtual controller executes (value of input_int_register_0)."""

    NO_CMD = 0  # idle; also the "clear" the client sends after each done
    MOVEL = 3  # d0..5 pose, d6 speed, d7 acceleration, i1 async (1) / blocking (0)
    ZERO_FT_SENSOR = 8  # no arguments
    SPEEDL = 10  # d0..5 TCP velocity, d6 acceleration, d7 time (0 = until changed)
    SPEED_STOP = 15  # d0 deceleration
    SERVO_STOP = 16  # d0 deceleration
    SERVOL = 24  # d0..5 pose, d6 speed, d7 acc, d8 time, d9 lookahead, d10 gain
    PROTECTIVE_STOP = 31  # triggerProtectiveStop(): the script calls protective_stop()
    STOPL = 33  # d0 deceleration, i1 async
    SET_WATCHDOG = 35  # d0 minimum frequency; accepted, not enforced by the virtual controller
    WATCHDOG = 99  # kick in older releases; 1.6.5's kickWatchdog() sends 0 instead
    STOP_SCRIPT = 255  # the script leaves its loop: program stops, no done signal


# The script handles these every cycle and signals ready at once (no done/clear handshake).
REALTIME_COMMANDS = frozenset({Command.SERVOL, Command.SPEEDL, 9, 11, 6, 25, 26, 27, 38, 58})

SCRIPT_READY = 1  # output_int_register_0: waiting for a command
SCRIPT_DONE = 2  # output_int_register_0: finished the command, waiting for the clear (0)
UPPER_RANGE_OFFSET = 24  # register shift with FLAG_UPPER_RANGE_REGISTERS
