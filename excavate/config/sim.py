"""Settings of the PyBullet simulator backend (``backend: {type: sim, ...}``)."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

CONTROL_PERIOD_S = 0.002  # the UR5e's 500 Hz


class SimBackendConfig(BaseModel):
    """The particle-bed simulator. Physics settings, not experiment settings."""

    model_config = ConfigDict(extra="forbid")

    type: Literal["sim"] = "sim"
    physics_step_s: float = Field(
        0.002, gt=0.0, le=0.002, description="Physics time step; the 2 ms control period must be a whole multiple of it."
    )
    gui: bool = Field(False, description="Open the PyBullet viewer (never in tests).")
    bed_variants: int = Field(
        4, ge=1, le=64, description="Distinct settled beds per terrain (poured from the seed, cached); trial i uses bed i mod n."
    )
    box_center_xy_m: tuple[float, float] = Field((0.55, 0.0), description="Centre of the 0.9 x 0.6 m box in the world.")
    wrench_noise_force_n: float = Field(0.0, ge=0.0, le=20.0, description="Std of white noise on the force reading.")
    wrench_noise_torque_nm: float = Field(0.0, ge=0.0, le=5.0, description="Std of white noise on the torque reading.")
    wrench_filter_cutoff_hz: float | None = Field(
        None, gt=0.0, le=250.0, description="First-order low-pass on the F/T reading; null = unfiltered."
    )

    @model_validator(mode="after")
    def _whole_steps_per_period(self) -> SimBackendConfig:
        n = CONTROL_PERIOD_S / self.physics_step_s
        if abs(n - round(n)) > 1e-9:
            raise ValueError(
                f"physics_step_s={self.physics_step_s} does not divide the 0.002 s control period "
                "into a whole number of steps"
            )
        return self
