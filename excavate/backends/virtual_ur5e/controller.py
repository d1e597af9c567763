"""Controller state of the virtual UR5e: registers, program state, command execution.

One :class:`Controller` is shared by every connection of a server. The server's clock thread
calls :meth:`Controller.step` once per period (2 ms); RTDE sessions write input registers and
read outputs between steps. Command execution mirrors the main loop of ur_rtde's control
script: a command id is sampled from ``input_int_register_0`` once per cycle, real-time commands
are applied every cycle and answered "ready" at once, all others run once and answer "done"
(when a blocking motion has finished) until the client clears the register with 0.
"""

from __future__ import annotations

import collections
import logging
import threading
from collections.abc import Iterable, Mapping

import numpy as np

from excavate.backends.virtual_ur5e.arm import PLACEHOLDER_Q, ArmMode, KinematicArm
from excavate.backends.virtual_ur5e.commands import (
    REALTIME_COMMANDS,
    SCRIPT_DONE,
    SCRIPT_READY,
    UPPER_RANGE_OFFSET,
    Command,
)
from excavate.backends.virtual_ur5e.force import ForceModel
from excavate.backends.virtual_ur5e.rtde_protocol import FIXED_TYPES, zero_value
from excavate.backends.virtual_ur5e.safety import SafetySystem

__all__ = ["Controller", "RuntimeState", "RobotMode"]

_log = logging.getLogger(__name__)

_N_REGISTERS = 48
_PROGRAM_STOP_DECEL = 10.0  # m/s^2: how hard the arm brakes when its program is stopped
_ASYNC_RUNNING_BIT = 1 << 15


class RuntimeState:
    """RTDE runtime_state values."""

    STOPPING = 0
    STOPPED = 1
    PLAYING = 2
    PAUSING = 3
    PAUSED = 4
    RESUMING = 5


class RobotMode:
    """RTDE robot_mode values (the ones the virtual controller uses)."""

    POWER_OFF = 3
    IDLE = 5
    RUNNING = 7


class Controller:
    """The virtual controller's whole state, guarded by one lock.

    Args:
        arm: kinematic TCP model.
        force: force/torque sensor model.
        safety: protective-stop logic.
        period_s: control period, s (0.002 for an e-Series at 500 Hz).
    """

    def __init__(
        self, arm: KinematicArm, force: ForceModel, safety: SafetySystem, period_s: float = 0.002
    ) -> None:
        self.lock = threading.RLock()
        self._ticked = threading.Condition(self.lock)
        self.arm = arm
        self.force = force
        self.safety = safety
        self.period_s = period_s
        self.tick = 0
        self.time_s = 0.0
        self.runtime_state = RuntimeState.STOPPED
        self.robot_mode = RobotMode.RUNNING
        self.script: str | None = None
        self.received_commands: collections.deque[int] = collections.deque(maxlen=100_000)
        self._int_in = [0] * _N_REGISTERS
        self._double_in = [0.0] * _N_REGISTERS
        self._int_out = [0] * _N_REGISTERS
        self._double_out = [0.0] * _N_REGISTERS
        self._other_in: dict[str, object] = {}
        self._offset = 0  # 24 when the client uses the upper register range
        self._executing = False
        self._blocking = False
        self._async_move = False
        self._async_count = 0
        self._async_op = 0
        self._outputs: dict[str, object] = {}
        self._refresh_outputs()

    # ----- inputs from RTDE sessions -------------------------------------------------------

    def note_input_recipe(self, names: Iterable[str]) -> None:
        """Learn the register range from an input recipe (upper range uses registers 24..).

        Args:
            names: variable names of the recipe.
        """
        if f"input_int_register_{UPPER_RANGE_OFFSET}" in set(names):
            with self.lock:
                self._offset = UPPER_RANGE_OFFSET

    def write_inputs(self, values: Mapping[str, object]) -> None:
        """Store one input data package (register writes take effect at the next step).

        Args:
            values: name -> value as decoded from the package.
        """
        with self.lock:
            for name, value in values.items():
                if name.startswith("input_int_register_"):
                    index = int(name.rsplit("_", 1)[1])
                    self._int_in[index] = int(value)  # type: ignore[call-overload]
                    if index == self._offset:
                        self.received_commands.append(int(value))  # type: ignore[call-overload]
                elif name.startswith("input_double_register_"):
                    self._double_in[int(name.rsplit("_", 1)[1])] = float(value)  # type: ignore[arg-type]
                else:
                    self._other_in[name] = value

    # ----- outputs to RTDE sessions --------------------------------------------------------

    def read_outputs(self, names: Iterable[str]) -> dict[str, object]:
        """Values of output variables as of the last step.

        Args:
            names: variable names (every one must be known to the type table).

        Returns:
            name -> value, vectors as tuples.
        """
        with self.lock:
            return {name: self._output(name) for name in names}

    def wait_tick(self, after: int, timeout: float) -> int:
        """Block until a step newer than ``after`` has run.

        Args:
            after: the last tick the caller has seen.
            timeout: give up after this many seconds.

        Returns:
            The current tick (equal to ``after`` on timeout).
        """
        with self._ticked:
            self._ticked.wait_for(lambda: self.tick > after, timeout)
            return self.tick

    # ----- program state (script port, dashboard) ------------------------------------------

    def start_program(self, script: str | None = None) -> bool:
        """Start (or restart) the control program, as when a script arrives on port 30003.

        Args:
            script: program text to keep as :attr:`script`; None replays the last one.

        Returns:
            False if the robot cannot run programs now (protective stop, not powered/released).
        """
        with self.lock:
            if script is not None:
                self.script = script
            if self.safety.protective_stopped or self.robot_mode != RobotMode.RUNNING:
                _log.warning("program refused: protective stop or robot not running")
                return False
            if self.script is None:
                return False
            self.runtime_state = RuntimeState.PLAYING
            self._executing = self._blocking = self._async_move = False
            self._async_progress(-1)  # the script's reset_async_progress()
            self._int_out[self._offset] = SCRIPT_READY
            return True

    def stop_program(self) -> None:
        """Stop the program; the arm brakes to rest."""
        with self.lock:
            if self.runtime_state != RuntimeState.STOPPED:
                self.runtime_state = RuntimeState.STOPPED
                self.arm.stop(_PROGRAM_STOP_DECEL)

    def pause_program(self) -> bool:
        """Pause a playing program.

        Returns:
            True if a program was playing.
        """
        with self.lock:
            if self.runtime_state != RuntimeState.PLAYING:
                return False
            self.runtime_state = RuntimeState.PAUSED
            self.arm.stop(_PROGRAM_STOP_DECEL)
            return True

    def set_robot_mode(self, mode: int) -> None:
        """Power the arm off/on or release its brakes; anything but RUNNING stops the program.

        Args:
            mode: a :class:`RobotMode` value.
        """
        with self.lock:
            self.robot_mode = mode
            if mode != RobotMode.RUNNING:
                self.runtime_state = RuntimeState.STOPPED
                self.arm.halt()

    def protective_stop(self, reason: str) -> None:
        """Latch a protective stop now: motion halts and the program is aborted.

        Args:
            reason: why, for logs.
        """
        with self.lock:
            self.safety.trigger(self.time_s, reason)
            self._enter_protective_stop()

    # ----- the clock -----------------------------------------------------------------------

    def step(self) -> None:
        """Run one control period: sensor, safety, command cycle, motion, outputs."""
        with self._ticked:
            self.time_s += self.period_s
            contact = self.force.update(self.arm.pose, self.time_s)
            if self.safety.check(contact, self.time_s):
                _log.warning("protective stop: %s", self.safety.reason)
                self._enter_protective_stop()
            if self.runtime_state == RuntimeState.PLAYING:
                self._script_cycle()
            self.arm.step(self.period_s)
            if self._async_move and self.arm.mode is not ArmMode.MOVE_LINEAR:
                self._async_move = False
                self._async_progress(-1)
            self.tick += 1
            self._refresh_outputs()
            self._ticked.notify_all()

    def _enter_protective_stop(self) -> None:
        self.arm.halt()
        # A protective stop aborts the control script (the client then reuploads it).
        self.runtime_state = RuntimeState.STOPPED
        self._executing = self._blocking = self._async_move = False

    def _script_cycle(self) -> None:
        cmd = self._int_in[self._offset]
        if cmd in REALTIME_COMMANDS:
            self._execute(cmd)
            self._int_out[self._offset] = SCRIPT_READY
        elif cmd == Command.NO_CMD:
            self._executing = self._blocking = False
            self._int_out[self._offset] = SCRIPT_READY
        elif not self._executing:
            self._executing = True
            self._execute(cmd)
            if cmd == Command.STOP_SCRIPT:
                self.runtime_state = RuntimeState.STOPPED
            elif not self._blocking:
                self._int_out[self._offset] = SCRIPT_DONE
        elif self._blocking and not self.arm.busy:
            self._blocking = False
            self._int_out[self._offset] = SCRIPT_DONE

    def _execute(self, cmd: int) -> None:
        d = self._double_in[self._offset :]
        i = self._int_in[self._offset :]
        if cmd == Command.SERVOL:
            self.arm.servo(d[0:6])
        elif cmd == Command.SPEEDL:
            self.arm.speed(d[0:6], d[6])
        elif cmd == Command.MOVEL:
            self.arm.move_linear(d[0:6], d[6], d[7])
            self._async_move = i[1] == 1
            if self._async_move:
                self._async_progress(0)
            else:
                self._blocking = True
        elif cmd in (Command.SERVO_STOP, Command.SPEED_STOP):
            self.arm.stop(d[0])
            self._blocking = True
        elif cmd == Command.STOPL:
            self._async_move = False
            self.arm.stop(d[0])
            self._blocking = i[1] != 1
        elif cmd == Command.ZERO_FT_SENSOR:
            self.force.zero()
        elif cmd == Command.PROTECTIVE_STOP:
            self.safety.trigger(self.time_s, "triggerProtectiveStop() from the client")
            self._enter_protective_stop()
        elif cmd not in (Command.SET_WATCHDOG, Command.WATCHDOG, Command.STOP_SCRIPT):
            _log.warning("command %d is not modelled; answered done without effect", cmd)

    def _async_progress(self, value: int) -> None:
        """Write output_int_register_2 the way the script's write_async_progress_register does.

        Bits 24-30 operation id (incremented when an operation starts), bits 16-23 a change
        counter, bit 15 "running", bits 0-14 progress.
        """
        self._async_count = (self._async_count + 1) % 128
        if value == 0:
            self._async_op = (self._async_op + 1) % 128
        reg = (self._async_op << 24) | (self._async_count << 16)
        if value >= 0:
            reg |= _ASYNC_RUNNING_BIT | min(value, 0x7FFF)
        self._int_out[self._offset + 2] = reg

    # ----- output table --------------------------------------------------------------------

    def _refresh_outputs(self) -> None:
        """Recompute the named outputs once per step (registers are read live)."""
        pose = tuple(float(x) for x in self.arm.pose)
        twist = tuple(float(x) for x in self.arm.twist)
        wrench = tuple(float(x) for x in self.force.reading)
        running = self.runtime_state == RuntimeState.PLAYING
        powered = self.robot_mode != RobotMode.POWER_OFF
        out = self._outputs
        out["timestamp"] = self.time_s
        out["actual_TCP_pose"] = out["target_TCP_pose"] = pose
        out["actual_TCP_speed"] = out["target_TCP_speed"] = twist
        out["actual_TCP_force"] = wrench
        out["ft_raw_wrench"] = tuple(float(x) for x in self.force.raw)
        out["tcp_force_scalar"] = float(np.linalg.norm(wrench[:3]))
        out["actual_q"] = out["target_q"] = PLACEHOLDER_Q
        out["robot_mode"] = self.robot_mode
        out["joint_mode"] = (253,) * 6 if powered else (239,) * 6  # JOINT_RUNNING / POWER_OFF
        out["safety_mode"] = out["safety_status"] = self.safety.safety_mode
        out["safety_status_bits"] = self.safety.status_bits
        out["runtime_state"] = self.runtime_state
        # bit 0 power on, bit 1 program running
        out["robot_status_bits"] = (1 if powered else 0) | (2 if running else 0)
        out["speed_scaling"] = out["target_speed_fraction"] = 1.0
        out["actual_main_voltage"] = out["actual_robot_voltage"] = 48.0 if powered else 0.0
        out["joint_temperatures"] = (30.0,) * 6
        out["actual_execution_time"] = 0.2  # ms spent per cycle; any plausible constant

    def _output(self, name: str) -> object:
        if name in self._outputs:
            return self._outputs[name]
        family, _, index = name.rpartition("_")
        if index.isdigit():
            registers = {
                "output_int_register": self._int_out,
                "output_double_register": self._double_out,
                "input_int_register": self._int_in,
                "input_double_register": self._double_in,
            }.get(family)
            if registers is not None:
                return registers[int(index)]
        if name in self._other_in:
            return self._other_in[name]
        return zero_value(FIXED_TYPES.get(name, "BOOL"))
