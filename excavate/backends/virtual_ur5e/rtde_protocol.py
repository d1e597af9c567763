"""RTDE wire format: message framing, the controller's variable type table, recipes.

Everything here is pure (no sockets, no threads) so it can be tested on its own. The facts come
from Universal Robots' RTDE guide and were checked against the ur_rtde 1.6.5 client
(``docs/virtual_ur5e.md`` lists what was verified).
"""

from __future__ import annotations

import struct
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from types import MappingProxyType

__all__ = [
    "MSG_REQUEST_PROTOCOL_VERSION",
    "MSG_GET_URCONTROL_VERSION",
    "MSG_TEXT_MESSAGE",
    "MSG_DATA_PACKAGE",
    "MSG_SETUP_OUTPUTS",
    "MSG_SETUP_INPUTS",
    "MSG_START",
    "MSG_PAUSE",
    "HEADER",
    "NOT_FOUND",
    "FIXED_TYPES",
    "Recipe",
    "variable_type",
    "zero_value",
    "frame",
    "parse_names",
]

MSG_REQUEST_PROTOCOL_VERSION = ord("V")
MSG_GET_URCONTROL_VERSION = ord("v")
MSG_TEXT_MESSAGE = ord("M")
MSG_DATA_PACKAGE = ord("U")
MSG_SETUP_OUTPUTS = ord("O")
MSG_SETUP_INPUTS = ord("I")
MSG_START = ord("S")
MSG_PAUSE = ord("P")

HEADER = struct.Struct(">HB")  # total size including these 3 bytes, message type
NOT_FOUND = "NOT_FOUND"

# struct codes of the RTDE field types (all big-endian on the wire).
_TYPE_CODES: dict[str, str] = {
    "BOOL": "?",
    "UINT8": "B",
    "UINT32": "I",
    "UINT64": "Q",
    "INT32": "i",
    "DOUBLE": "d",
    "VECTOR3D": "3d",
    "VECTOR6D": "6d",
    "VECTOR6INT32": "6i",
    "VECTOR6UINT32": "6I",
}

# The controller's own type for each named variable. The client decodes data packages with its
# own copy of this table, so a wrong type here garbles every field after it.
_FIXED_TYPES: dict[str, str] = {
    "timestamp": "DOUBLE",
    "target_q": "VECTOR6D",
    "target_qd": "VECTOR6D",
    "target_qdd": "VECTOR6D",
    "target_current": "VECTOR6D",
    "target_moment": "VECTOR6D",
    "actual_q": "VECTOR6D",
    "actual_qd": "VECTOR6D",
    "actual_current": "VECTOR6D",
    "actual_current_window": "VECTOR6D",
    "actual_current_as_torque": "VECTOR6D",
    "joint_control_output": "VECTOR6D",
    "actual_TCP_pose": "VECTOR6D",
    "actual_TCP_speed": "VECTOR6D",
    "actual_TCP_force": "VECTOR6D",
    "target_TCP_pose": "VECTOR6D",
    "target_TCP_speed": "VECTOR6D",
    "ft_raw_wrench": "VECTOR6D",
    "actual_digital_input_bits": "UINT64",
    "actual_digital_output_bits": "UINT64",
    "joint_temperatures": "VECTOR6D",
    "actual_execution_time": "DOUBLE",
    "robot_mode": "INT32",
    "joint_mode": "VECTOR6INT32",
    "safety_mode": "INT32",
    "safety_status": "INT32",
    "actual_tool_accelerometer": "VECTOR3D",
    "speed_scaling": "DOUBLE",
    "target_speed_fraction": "DOUBLE",
    "actual_momentum": "DOUBLE",
    "actual_main_voltage": "DOUBLE",
    "actual_robot_voltage": "DOUBLE",
    "actual_robot_current": "DOUBLE",
    "actual_joint_voltage": "VECTOR6D",
    "runtime_state": "UINT32",
    "elbow_position": "VECTOR3D",
    "elbow_velocity": "VECTOR3D",
    "robot_status_bits": "UINT32",
    "safety_status_bits": "UINT32",
    "analog_io_types": "UINT32",
    "standard_analog_input0": "DOUBLE",
    "standard_analog_input1": "DOUBLE",
    "standard_analog_output0": "DOUBLE",
    "standard_analog_output1": "DOUBLE",
    "io_current": "DOUBLE",
    "euromap67_input_bits": "UINT32",
    "euromap67_output_bits": "UINT32",
    "euromap67_24V_voltage": "DOUBLE",
    "euromap67_24V_current": "DOUBLE",
    "tool_mode": "UINT32",
    "tool_analog_input_types": "UINT32",
    "tool_analog_input0": "DOUBLE",
    "tool_analog_input1": "DOUBLE",
    "tool_output_voltage": "INT32",
    "tool_output_current": "DOUBLE",
    "tool_temperature": "DOUBLE",
    "tcp_force_scalar": "DOUBLE",
    "output_bit_registers0_to_31": "UINT32",
    "output_bit_registers32_to_63": "UINT32",
    "input_bit_registers0_to_31": "UINT32",
    "input_bit_registers32_to_63": "UINT32",
    "tool_output_mode": "UINT8",
    "tool_digital_output0_mode": "UINT8",
    "tool_digital_output1_mode": "UINT8",
    "payload": "DOUBLE",
    "payload_cog": "VECTOR3D",
    "payload_inertia": "VECTOR6D",
    "script_control_line": "UINT32",
    "joint_position_deviation_ratio": "DOUBLE",
    "collision_detection_ratio": "DOUBLE",
    # Controller inputs (what a client may write).
    "speed_slider_mask": "UINT32",
    "speed_slider_fraction": "DOUBLE",
    "standard_digital_output_mask": "UINT8",
    "standard_digital_output": "UINT8",
    "configurable_digital_output_mask": "UINT8",
    "configurable_digital_output": "UINT8",
    "tool_digital_output_mask": "UINT8",
    "tool_digital_output": "UINT8",
    "standard_analog_output_mask": "UINT8",
    "standard_analog_output_type": "UINT8",
    "standard_analog_output_0": "DOUBLE",
    "standard_analog_output_1": "DOUBLE",
    "external_force_torque": "VECTOR6D",
}

FIXED_TYPES = MappingProxyType(_FIXED_TYPES)
"""Read-only view of the named (non-register) variables and their types."""

# Numbered register families: prefix -> (type, first index, last index).
_REGISTER_FAMILIES: dict[str, tuple[str, int, int]] = {
    "output_int_register_": ("INT32", 0, 47),
    "output_double_register_": ("DOUBLE", 0, 47),
    "input_int_register_": ("INT32", 0, 47),
    "input_double_register_": ("DOUBLE", 0, 47),
    "output_bit_register_": ("BOOL", 64, 127),
    "input_bit_register_": ("BOOL", 64, 127),
}


def variable_type(name: str) -> str:
    """Look up the controller's RTDE type of a variable.

    Args:
        name: variable name as the client sends it in a setup request.

    Returns:
        The type name (e.g. ``"VECTOR6D"``), or ``NOT_FOUND`` for a name the controller lacks.
    """
    if name in _FIXED_TYPES:
        return _FIXED_TYPES[name]
    for prefix, (type_name, first, last) in _REGISTER_FAMILIES.items():
        suffix = name.removeprefix(prefix)
        if suffix != name and suffix.isdigit() and first <= int(suffix) <= last:
            return type_name
    return NOT_FOUND


def zero_value(type_name: str) -> object:
    """The zero of an RTDE type, for variables the virtual controller does not model.

    Args:
        type_name: an RTDE type name such as ``"VECTOR6D"``.

    Returns:
        ``False``, ``0``, ``0.0`` or a tuple of zeros.
    """
    code = _TYPE_CODES[type_name]
    if type_name == "BOOL":
        return False
    zero = 0.0 if code.endswith("d") else 0
    return (zero,) * int(code[0]) if type_name.startswith("VECTOR") else zero


def frame(msg_type: int, payload: bytes = b"") -> bytes:
    """Wrap a payload in the RTDE header.

    Args:
        msg_type: message type byte (one of the ``MSG_*`` constants).
        payload: message body.

    Returns:
        The bytes to send.
    """
    return HEADER.pack(HEADER.size + len(payload), msg_type) + payload


def parse_names(raw: bytes) -> list[str]:
    """Split the comma-joined variable list of a setup request.

    Args:
        raw: the name list bytes; ur_rtde appends a trailing comma, which is ignored.

    Returns:
        The variable names in request order.
    """
    return [n.strip() for n in raw.decode("ascii", errors="replace").split(",") if n.strip()]


@dataclass(frozen=True)
class Recipe:
    """One negotiated recipe: the ordered variables of a data package and their packing.

    Attributes:
        recipe_id: the id the controller assigned (sent as the first byte of each package).
        names: variable names in package order.
        types: RTDE type of each name (``NOT_FOUND`` for unknown names).
    """

    recipe_id: int
    names: tuple[str, ...]
    types: tuple[str, ...]

    @classmethod
    def negotiate(cls, recipe_id: int, names: Sequence[str]) -> Recipe:
        """Build a recipe from the names a client asked for.

        Args:
            recipe_id: id to assign.
            names: requested variable names.

        Returns:
            The recipe (check :attr:`valid` before streaming it).
        """
        return cls(recipe_id, tuple(names), tuple(variable_type(n) for n in names))

    @property
    def valid(self) -> bool:
        """True when every variable is known (the client refuses the recipe otherwise)."""
        return NOT_FOUND not in self.types

    def setup_reply(self) -> bytes:
        """Body of the setup reply: recipe id byte + comma-joined type names."""
        return struct.pack(">B", self.recipe_id) + ",".join(self.types).encode("ascii")

    @cached_property
    def _struct(self) -> struct.Struct:
        return struct.Struct(">B" + "".join(_TYPE_CODES[t] for t in self.types))

    def pack(self, values: Mapping[str, object]) -> bytes:
        """Pack one data package body (recipe id + fields) from a name -> value mapping.

        Args:
            values: a value for every name in the recipe; vectors as sequences of numbers.

        Returns:
            The body of a ``U`` message.
        """
        flat: list[object] = [self.recipe_id]
        for name, type_name in zip(self.names, self.types, strict=True):
            value = values[name]
            if type_name.startswith("VECTOR"):
                flat.extend(value)  # type: ignore[arg-type]
            else:
                flat.append(value)
        return self._struct.pack(*flat)

    def unpack(self, body: bytes) -> dict[str, object]:
        """Decode the body of a ``U`` message sent on this (input) recipe.

        Args:
            body: message body including the leading recipe id byte.

        Returns:
            name -> value (vectors as tuples).
        """
        fields = iter(self._struct.unpack(body)[1:])
        out: dict[str, object] = {}
        for name, type_name in zip(self.names, self.types, strict=True):
            if type_name.startswith("VECTOR"):
                n = int(_TYPE_CODES[type_name][0])
                out[name] = tuple(next(fields) for _ in range(n))
            else:
                out[name] = next(fields)
        return out
