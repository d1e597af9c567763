"""Terrain presets: the particle-bed description of one material (``configs/terrains/*.yaml``).

One parameter set per material, the same for every condition, seed and command. An experiment
names a preset and may override fields (``terrain: {preset: gravel, overrides: {...}}``); the
merged result is validated by :class:`TerrainPreset`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

#: Where the shipped presets live (repository ``configs/terrains``).
PRESET_DIR = Path(__file__).resolve().parents[2] / "configs" / "terrains"


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", validate_assignment=True)


class ParticleSpec(_Strict):
    """Shape, size distribution and contact properties of the bed's grains."""

    shape: Literal["sphere", "block", "rock", "hull", "plate", "stick", "clump"] = Field(
        description="sphere: rounded grains; block: angular cuboids of random proportions; rock: "
        "those cuboids with their corners moved inwards at random (no parallel faces); hull: "
        "angular convex polyhedra (rock and hull: about 3x slower than blocks in PyBullet); plate: thin flat "
        "plates; stick: elongated irregular pieces; clump: rigid clumps of spheres."
    )
    size_min_m: float = Field(gt=0.0, le=0.2, description="Smallest grain's largest dimension.")
    size_max_m: float = Field(gt=0.0, le=0.2, description="Largest grain's largest dimension.")
    aspect_ratio: float = Field(
        1.0, gt=0.0, le=1.0, description="Thickness (plates) or width (sticks) over length."
    )
    density_kg_m3: float = Field(gt=50.0, le=20000.0, description="Grain (solid) density.")
    friction: float = Field(ge=0.0, le=5.0, description="Coulomb friction coefficient.")
    rolling_friction: float = Field(0.0, ge=0.0, le=1.0, description="Rolling resistance (m).")
    spinning_friction: float = Field(0.0, ge=0.0, le=1.0, description="Spinning resistance (m).")
    restitution: float = Field(0.1, ge=0.0, le=1.0, description="Grain-grain restitution.")
    tool_friction: float = Field(
        0.45, ge=0.0, le=5.0, description="Coulomb friction between a grain and the steel scoop."
    )
    wall_friction: float = Field(
        0.5,
        ge=0.0,
        le=5.0,
        description="Coulomb friction between a grain and the box or an obstacle.",
    )
    size_classes: int = Field(
        4,
        strict=True,
        ge=1,
        le=12,
        description="Discrete sizes the size range is sampled at (one shape each).",
    )
    shape_variants: int = Field(
        3,
        strict=True,
        ge=1,
        le=12,
        description="Random shapes per size class (hulls, plates, sticks, clumps).",
    )
    size_grading: Literal["equal_count", "equal_mass"] | None = Field(
        None,
        description="How the grains share the size classes. equal_mass: each class holds the same "
        "mass, as a sieve grading quotes a size range (the bed's mass median lies mid-range); "
        "equal_count (or unset, as older presets): each holds the same number of grains, so the "
        "largest class holds most of the mass.",
    )

    @model_validator(mode="after")
    def _size_range_ordered(self) -> ParticleSpec:
        if self.size_min_m > self.size_max_m:
            raise ValueError(f"size_min_m={self.size_min_m} exceeds size_max_m={self.size_max_m}")
        return self


class SlopeObstacle(_Strict):
    """A rigid inclined plate embedded in the bed (the paper's hidden slope)."""

    type: Literal["slope"] = "slope"
    center_m: tuple[float, float, float]
    size_m: tuple[float, float, float] = Field(description="Plate length, width, thickness.")
    pitch_rad: float = Field(ge=-1.6, le=1.6, description="Incline about the world y axis.")


class RockObstacle(_Strict):
    """A large fixed rock under the surface (the paper's hidden boulder)."""

    type: Literal["rock"] = "rock"
    center_m: tuple[float, float, float]
    radius_m: float = Field(gt=0.0, le=0.3)


Obstacle = Annotated[SlopeObstacle | RockObstacle, Field(discriminator="type")]


class BedSpec(_Strict):
    """How the bed is built in the 0.9 x 0.6 x 0.2 m box."""

    fill_height_m: float = Field(
        0.12, gt=0.0, le=0.2, description="Settled surface height above the box floor."
    )
    compaction_passes: int = Field(
        0, strict=True, ge=0, le=10, description="Tamping passes after settling."
    )
    cohesion_n: float = Field(
        0.0,
        ge=0.0,
        le=50.0,
        description="Pairwise cohesive pull (soil). The PyBullet backend has no cohesion model and "
        "refuses a value > 0 (docs/simulator.md); soil strength comes from friction and rolling "
        "resistance instead.",
    )
    compaction_pressure_pa: float = Field(
        1500.0, ge=0.0, le=50000.0, description="Pressure of the tamping plate per compaction pass."
    )
    pour_friction: float | None = Field(
        None,
        ge=0.0,
        le=5.0,
        description="Grain-grain friction while pouring and tamping (then the material's own): a "
        "low value packs the bed densely, as vibrating or repeatedly digging and levelling a real "
        "box does; null pours at the material's friction (a loose pour).",
    )
    obstacles: list[Obstacle] = Field(default_factory=list, max_length=8)


class TerrainPreset(_Strict):
    """One material as a particle bed."""

    name: str = Field(min_length=1, max_length=64)
    description: str = ""
    particle: ParticleSpec
    bed: BedSpec = Field(default_factory=BedSpec)
    coarse_graining: str = Field(
        "", description="Why grains are larger than the real material, if they are."
    )


def preset_names() -> list[str]:
    """Names of the shipped presets."""
    return sorted(p.stem for p in PRESET_DIR.glob("*.yaml"))
