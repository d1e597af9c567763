"""Settings of the UR5e hardware backend (``backend: {type: ur5e, host: ...}``)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from excavate.config.types import Real, Whole

#: A world coordinate within 2 m of the robot base.
Coordinate = Annotated[Real, Field(ge=-2.0, le=2.0)]
#: A tool offset component (m or rad).
Offset = Annotated[Real, Field(ge=-4.0, le=4.0)]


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
        (0.0, 0.0, 0.20, 0.0, 0.0, 0.0),
        description="Scoop tip relative to the flange [x, y, z, rx, ry, rz].",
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
    servo_lookahead_s: Real = Field(
        0.1, ge=0.03, le=0.2, description="servoL lookahead_time (ur_rtde range)."
    )
    servo_gain: Real = Field(300.0, ge=100.0, le=2000.0, description="servoL gain (ur_rtde range).")
    max_deadline_misses: Whole = Field(
        25, ge=0, description="Loop periods over 2x the period before a scoop is marked late."
    )

    @model_validator(mode="after")
    def _box_not_empty(self) -> UR5eBackendConfig:
        for axis, lo, hi in zip("xyz", self.workspace_min_m, self.workspace_max_m, strict=True):
            if lo >= hi:
                raise ValueError(f"workspace_min_m.{axis} must be below workspace_max_m.{axis}")
        return self
