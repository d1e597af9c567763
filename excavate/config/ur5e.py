"""Settings of the UR5e hardware backend (``backend: {type: ur5e, host: ...}``)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from excavate.config.types import Real, Whole

#: A world coordinate within 2 m of the robot base.
Coordinate = Annotated[Real, Field(ge=-2.0, le=2.0)]
#: A tool offset component (m or rad).
Offset = Annotated[Real, Field(ge=-4.0, le=4.0)]
# servoL's settings: ur_rtde's defaults, and the ranges the controller accepts. The simulated arm
# follows its stream with the same types and defaults (``SimBackendConfig.servo_lookahead_s``), so
# that it lags as the real arm does.
#: servoL lookahead_time (s).
ServoLookahead = Annotated[Real, Field(ge=0.03, le=0.2)]
#: servoL gain.
ServoGain = Annotated[Real, Field(ge=100.0, le=2000.0)]
SERVO_LOOKAHEAD_S = 0.1
SERVO_GAIN = 300.0


class CameraConfig(BaseModel):
    """A depth camera looking down at the bed (Intel RealSense through pyrealsense2)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    serial: str | None = Field(
        None, max_length=64, description="Camera serial number (None: the first one found)."
    )
    pose_m_rad: tuple[Offset, Offset, Offset, Offset, Offset, Offset] = Field(
        description="Camera (optical frame) pose in the robot base frame [x, y, z, rx, ry, rz]."
    )
    cell_m: Real = Field(0.005, ge=0.001, le=0.05, description="Height-map grid.")
    margin_m: Real = Field(
        0.08, ge=0.0, le=0.5, description="Height map beyond the planned tip path on every side."
    )
    max_range_m: Real = Field(
        2.0, gt=0.1, le=10.0, description="Depth readings beyond are dropped."
    )


class UR5eBackendConfig(BaseModel):
    """A real UR5e over RTDE (ur-rtde). Every commanded pose is checked against these limits."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    type: Literal["ur5e"] = "ur5e"
    host: str = Field(
        min_length=1, max_length=253, description="Controller IP address or host name."
    )
    workspace_min_m: tuple[Coordinate, Coordinate, Coordinate] = Field(
        (0.05, -0.50, -0.20),
        description="Lower corner of the box every commanded tip pose must stay in.",
    )
    workspace_max_m: tuple[Coordinate, Coordinate, Coordinate] = Field(
        (1.05, 0.50, 0.40), description="Upper corner of that box."
    )
    max_tip_speed_m_s: Real = Field(
        0.25, gt=0.0, le=1.0, description="Largest commanded tip speed."
    )
    max_step_m: Real = Field(
        0.001, gt=0.0, le=0.01, description="Largest commanded tip translation per 2 ms period."
    )
    max_rotation_step_rad: Real = Field(
        0.01, gt=0.0, le=0.1, description="Largest commanded rotation per period."
    )
    tcp_offset_m_rad: tuple[Offset, Offset, Offset, Offset, Offset, Offset] = Field(
        (-0.0573, 0.0, 0.2068, 0.0, -2.8798, 0.0),
        description="Scoop tip relative to the flange [x, y, z, rx, ry, rz]; the default is the "
        "simulator's scoop (excavate.backends.sim.scoop.flange_to_tip). Measure yours (docs/hardware.md).",
    )
    payload_kg: Real = Field(
        0.6, ge=0.0, le=5.0, description="Scoop mass (UR5e payload limit 5 kg)."
    )
    payload_cog_m: tuple[Offset, Offset, Offset] = Field(
        (0.0, 0.0, 0.10), description="Scoop centre of gravity on the flange."
    )
    approach_height_m: Real = Field(
        0.08, gt=0.0, le=0.3, description="Height above the start point moved to with moveL."
    )
    servo_lookahead_s: ServoLookahead = Field(
        SERVO_LOOKAHEAD_S, description="servoL lookahead_time (ur_rtde range)."
    )
    servo_gain: ServoGain = Field(SERVO_GAIN, description="servoL gain (ur_rtde range).")
    max_deadline_misses: Whole = Field(
        25, ge=0, description="Loop periods over 2x the period before a scoop is marked late."
    )
    approach_speed_m_s: Real = Field(
        0.10, gt=0.0, le=1.0, description="moveL speed to and from the approach pose."
    )
    descend_speed_m_s: Real = Field(
        0.02, gt=0.0, le=1.0, description="Slow moveL speed from the approach pose to the start."
    )
    approach_stop_force_n: Real | None = Field(
        None,
        gt=0.0,
        le=60.0,
        description="If set, the descent onto the start pose stops where the tool's load has "
        "reached this for 3 readings in a row (a guarded move, as the simulator's option of the "
        "same name): a stone standing at the start point is touched, not pressed into, and the "
        "scoop starts from there. null (the default): moveL onto the start pose whatever stands "
        "there (the software P-stop still watches the descent).",
    )
    approach_stop_max_gap_m: Real = Field(
        0.03,
        gt=0.0,
        le=0.3,
        description="With approach_stop_force_n: a descent that touches more than this above the "
        "start pose fails the scoop (the arm at rest there), rather than leaving the controller "
        "to close the gap under servo control. 3 cm: a 5 cm stone, the largest of the paper's "
        "gravel and slate, stands up to 2.5 cm above the surface.",
    )
    move_acceleration_m_s2: Real = Field(
        0.5, gt=0.0, le=2.0, description="moveL tool acceleration (and stopL deceleration)."
    )
    stop_deceleration_m_s2: Real = Field(
        10.0, gt=0.0, le=40.0, description="servoStop deceleration (ur_rtde's default 10)."
    )
    pstop_unlock_wait_s: Real = Field(
        5.0,
        ge=0.0,
        le=120.0,
        description="Wait after a protective stop before unlocking (UR refuses before 5 s; lower "
        "only for rehearsals against the virtual controller).",
    )
    pstop_recovery_timeout_s: Real = Field(
        15.0, gt=0.0, le=120.0, description="Time after the wait for unlocking and restarting."
    )
    pstop_debounce_s: Real = Field(
        0.006,
        ge=0.0,
        le=0.1,
        description="The software P-stop trips once the wrench exceeds the limits this long.",
    )
    pstop_load_time_constant_s: Real = Field(
        0.0,
        ge=0.0,
        le=0.5,
        description="The software P-stop reads actual_TCP_force's force through a first-order "
        "lag of this time constant, as the simulator's emulated stop reads the tool's load (0: "
        "the reading of the instant); the torque is always judged at once. Set it only to a "
        "value measured on this arm (`python -m excavate.backends.ur5e.stop_timing`, "
        "docs/hardware.md), with pstop_debounce_s set to the fit's debounce; the controller's "
        "own force limit acts regardless.",
    )
    stale_data_timeout_s: Real = Field(
        0.1, gt=0.0, le=2.0, description="No new RTDE sample this long counts as a lost link."
    )
    camera: CameraConfig | None = Field(
        None, description="Optional depth camera (pyrealsense2) for a height-map volume."
    )

    @model_validator(mode="after")
    def _box_not_empty(self) -> UR5eBackendConfig:
        for axis, lo, hi in zip("xyz", self.workspace_min_m, self.workspace_max_m, strict=True):
            if lo >= hi:
                raise ValueError(f"workspace_min_m.{axis} must be below workspace_max_m.{axis}")
        return self

    @model_validator(mode="after")
    def _moves_within_speed_limit(self) -> UR5eBackendConfig:
        for name in ("approach_speed_m_s", "descend_speed_m_s"):
            if getattr(self, name) > self.max_tip_speed_m_s:
                raise ValueError(f"{name} must not exceed max_tip_speed_m_s")
        return self
