"""The experiment file: one YAML document that says what to run.

Defaults are the paper's values (Franceschini et al., Experiments section); units are in the
field names. ``docs/configs.md`` describes every field.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from excavate.config.kinematic import KinematicBackendConfig
from excavate.config.sim import SimBackendConfig
from excavate.config.types import Angle, Real, Whole
from excavate.config.ur5e import UR5eBackendConfig


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


#: A world coordinate: within 2 m of the robot base (the UR5e reaches 0.85 m).
Coordinate = Annotated[Real, Field(ge=-2.0, le=2.0)]

Backend = Annotated[
    SimBackendConfig | UR5eBackendConfig | KinematicBackendConfig, Field(discriminator="type")
]


class TerrainRef(_Strict):
    """A named material preset (``configs/terrains/<preset>.yaml``) plus overrides."""

    preset: str = Field("pebbles", min_length=1, max_length=64, pattern=r"^[A-Za-z0-9_\-]+$")
    overrides: dict[str, Any] = Field(
        default_factory=dict,
        description="Nested fields of the preset to replace, e.g. {particle: {friction: 0.9}}.",
    )


class ScoopConfig(_Strict):
    """The penetrate-drag-scoop (PDS) motion (paper: Parameterized Scooping Primitive)."""

    start_points_m: list[tuple[Coordinate, Coordinate]] = Field(
        default_factory=lambda: [(0.40, -0.08), (0.40, 0.08)],
        min_length=1,
        max_length=64,
        description="Penetration points p (x, y) on the terrain surface; trial i uses point i mod n.",
    )
    start_jitter_m: Real = Field(
        0.01, ge=0.0, le=0.05, description="Uniform random offset of p per trial (seeded)."
    )
    surface_z_m: Real = Field(
        0.0, ge=-0.5, le=0.5, description="World height of the terrain surface."
    )
    heading_rad: Angle = Field(
        0.0, ge=-math.pi, le=math.pi, description="theta_base: drag direction about world z."
    )
    depth_m: Real = Field(
        0.07, gt=0.0, le=0.18, description="d: penetration depth below the surface."
    )
    drag_length_m: Real = Field(0.25, ge=0.0, le=0.6, description="l: horizontal drag at depth.")
    attack_angle_rad: Angle = Field(
        5 * math.pi / 6,
        gt=math.pi / 2,
        lt=math.pi,
        description="alpha: angle between the scoop axis (heel to tip) and the upward vertical; "
        "the tip points (alpha - pi/2) below horizontal. The paper's 5*pi/6 gives 60 degrees.",
    )
    closing_angle_rad: Angle = Field(
        0.0,
        ge=-math.pi / 2,
        le=math.pi / 2,
        description="beta: scoop pitch at the end of the scoop phase (negative = tip raised); "
        "0, the scoop level as the paper ends it (docs/trajectory.md).",
    )
    lift_height_m: Real = Field(
        0.10, gt=0.0, le=0.4, description="h: end height of the tip above the surface."
    )
    penetrate_speed_m_s: Real = Field(
        0.04, gt=0.0, le=0.25, description="Tip speed along the penetration path."
    )
    drag_speed_m_s: Real = Field(0.05, gt=0.0, le=0.25, description="Tip speed along the drag.")
    scoop_duration_s: Real = Field(
        1.5, gt=0.0, le=10.0, description="Time to rotate the pitch to beta."
    )
    lift_speed_m_s: Real = Field(0.05, gt=0.0, le=0.25, description="Vertical speed of the lift.")


class PrimitivesConfig(_Strict):
    """Swivel, twist and dive (paper: Swivel, Twist and Dive Primitive). All zero = plain PDS."""

    swivel_amplitude_rad: Angle = Field(
        0.0, ge=0.0, le=math.pi / 3, description="A_swivel (paper: pi/16, pi/8, 3pi/16)."
    )
    swivel_frequency_hz: Real = Field(
        0.5, gt=0.0, le=5.0, description="f_swivel (paper: 0.5, 1, 2 Hz)."
    )
    twist_amplitude_rad: Angle = Field(
        0.0, ge=0.0, le=math.pi / 3, description="A_twist (paper: pi/12, pi/6, pi/4)."
    )
    twist_frequency_hz: Real = Field(
        0.5, gt=0.0, le=5.0, description="f_twist (paper: 0.5, 1, 2 Hz)."
    )
    dive_curve: Real = Field(
        0.0, ge=0.0, le=1.0, description="s: 0 = PDS, 1 = fully smoothed Bezier path."
    )


#: The paper's best primitives (parameter tuning section): High swivel amplitude at the Low
#: frequency, a small twist at the Low frequency, and the dive; the ablation's "primitives".
PAPER_BEST_PRIMITIVES = PrimitivesConfig(
    swivel_amplitude_rad=3 * math.pi / 16,
    swivel_frequency_hz=0.5,
    twist_amplitude_rad=math.pi / 12,
    twist_frequency_hz=0.5,
    dive_curve=0.66,
)


class ImpedanceConfig(_Strict):
    """Admittance control toward the plan: M x'' = f + K e - B x' (method.md sign)."""

    type: Literal["impedance"] = "impedance"
    stiffness_linear_n_m: Real = Field(750.0, gt=0.0, le=1e5)
    stiffness_rotational_nm_rad: Real = Field(80.0, gt=0.0, le=1e4)
    damping_linear_ns_m: Real = Field(330.0, ge=0.0, le=1e5)
    damping_rotational_nms_rad: Real = Field(12.0, ge=0.0, le=1e4)
    mass_linear_kg: Real = Field(
        1.0, gt=0.0, le=1e3, description="M on the translational axes (paper: identity)."
    )
    inertia_rotational_kg_m2: Real = Field(
        1.0, gt=0.0, le=1e3, description="M on the rotational axes (paper: identity)."
    )


class RAICConfig(ImpedanceConfig):
    """RAIC: the impedance gains plus the attractor's cut-offs and scales.

    Every cut-off and scale left empty follows the paper's rule from ``f_max_n``/``t_max_nm``:
    c = 0.25 max, s = 1/(0.5 max), c_fb = 0, s_fb = 1/(0.25 max).
    """

    type: Literal["raic"] = "raic"  # type: ignore[assignment]
    f_max_n: Real = Field(
        60.0, gt=0.0, le=1000.0, description="Force that trips the P-stop (paper: 60 N)."
    )
    t_max_nm: Real = Field(
        10.0, gt=0.0, le=200.0, description="Torque that trips the P-stop (paper: 10 Nm)."
    )
    cutoff_force_n: Real | None = Field(None, ge=0.0)
    cutoff_torque_nm: Real | None = Field(None, ge=0.0)
    scale_force_per_n: Real | None = Field(None, gt=0.0)
    scale_torque_per_nm: Real | None = Field(None, gt=0.0)
    feedback_cutoff_force_n: Real | None = Field(None, ge=0.0)
    feedback_cutoff_torque_nm: Real | None = Field(None, ge=0.0)
    feedback_scale_force_per_n: Real | None = Field(None, gt=0.0)
    feedback_scale_torque_per_nm: Real | None = Field(None, gt=0.0)


Controller = Annotated[ImpedanceConfig | RAICConfig, Field(discriminator="type")]


class PStopLimits(_Strict):
    """Loads that trigger a protective stop (paper: 60 N, 10 Nm at the tip)."""

    force_n: Real = Field(60.0, gt=0.0, le=1000.0)
    torque_nm: Real = Field(10.0, gt=0.0, le=200.0)


class Setup(_Strict):
    """The physics of one scoop: what a condition may override."""

    terrain: TerrainRef = Field(
        default_factory=TerrainRef, description="Material preset and overrides."
    )
    scoop: ScoopConfig = Field(default_factory=ScoopConfig, description="The PDS motion.")
    primitives: PrimitivesConfig = Field(
        default_factory=PrimitivesConfig, description="Swivel, twist, dive."
    )
    controller: Controller = Field(
        default_factory=ImpedanceConfig, description="impedance or raic (by type)."
    )
    limits: PStopLimits = Field(default_factory=PStopLimits, description="Protective-stop loads.")


class Condition(Setup):
    """One named method or setting: the base setup with this condition's overrides applied."""

    name: str = Field(min_length=1, max_length=120, pattern=r"^[A-Za-z0-9_.=\-+]+$")
    description: str = ""
    method: str | None = Field(
        None,
        max_length=80,
        description="What a report row calls this condition (default: its name); "
        "conditions of one method on several terrains share it.",
    )
    trials: Whole | None = Field(
        None,
        ge=1,
        le=10000,
        description="Scoops of this condition (default: the experiment's trials).",
    )
    grid_point: dict[str, Any] = Field(
        default_factory=dict,
        description="Filled in by the grid expansion: the swept fields and their values.",
    )


class Experiment(Setup):
    """A whole experiment file, after the conditions and grid have been expanded."""

    name: str = Field(
        min_length=1,
        max_length=80,
        pattern=r"^[A-Za-z0-9_\-]+$",
        description="Names the run folder runs/<name>/.",
    )
    description: str = ""
    seed: Whole = Field(
        0,
        ge=0,
        lt=2**31,
        description="Experiment seed; trial i's seed derives from it and i alone.",
    )
    trials: Whole = Field(12, ge=1, le=10000, description="Scoops per condition.")
    backend: Backend = Field(
        default_factory=SimBackendConfig,
        description="sim, ur5e or kinematic (discriminated by type).",
    )
    conditions: list[Condition] = Field(
        default_factory=list,
        max_length=1000,
        description="Named methods or settings; empty = the base setup alone.",
    )

    @field_validator("conditions")
    @classmethod
    def _unique_names(cls, conditions: list[Condition]) -> list[Condition]:
        seen: set[str] = set()
        for c in conditions:
            if c.name in seen:
                raise ValueError(f"condition name {c.name!r} appears twice")
            seen.add(c.name)
        return conditions

    @model_validator(mode="after")
    def _at_least_one_condition(self) -> Experiment:
        if not self.conditions:
            self.conditions = [Condition(name="base", **self.setup_fields())]
        return self

    def setup_fields(self) -> dict[str, Any]:
        """The base setup (terrain, scoop, primitives, controller, limits) as model objects."""
        return {k: getattr(self, k) for k in Setup.model_fields}

    def condition(self, name: str) -> Condition:
        """The condition called ``name``.

        Raises:
            KeyError: no such condition, with the names that exist.
        """
        for c in self.conditions:
            if c.name == name:
                return c
        raise KeyError(
            f"no condition {name!r}; the config has: {', '.join(c.name for c in self.conditions)}"
        )
