"""Particle beds: poured and settled deterministically from a seed, cached on disk, restored.

A bed is identified by (terrain preset content, variant index, patch, surface height, engine
settings, PyBullet version). Its seed comes from the terrain name, the variant and the preset's
hash only, so every condition of an experiment scoops the same beds and each is poured once.

Pouring: grains on a jittered lattice above the patch (random shape and orientation per site),
enough for ``fill_height`` at a typical packing plus 30 %, dropped into walls on the patch
boundary; settle until no grain moves faster than ``settle_speed_m_s``; tamp with a plate
(``compaction_passes``); strike off every grain whose centre lies above the surface, as one levels
a real bed with a straight edge; settle again, then relax ``FINAL_RELAX_S`` more. The packing
fraction of the settled bed (solid volume / bulk volume over the patch) converts a held solid
volume into a bulk volume.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet as p

from excavate.backends.base import BackendError
from excavate.backends.sim.particles import (
    GrainShape,
    Primitive,
    create_collision_shape,
    shape_library,
)
from excavate.backends.sim.world import (
    GRAVITY_M_S2,
    Patch,
    build_container,
    build_obstacles,
    configure_engine,
    inside_obstacles,
)
from excavate.config.sim import PYBULLET_WARM_STARTING_FACTOR, SimBackendConfig
from excavate.config.terrain import TerrainPreset

BED_FORMAT_VERSION = 4
#: Packing fraction assumed when estimating how many grains to pour.
TYPICAL_PACKING = {
    "sphere": 0.6,
    "block": 0.55,
    "rock": 0.55,
    "hull": 0.55,
    "plate": 0.55,
    "stick": 0.4,
    "clump": 0.5,
}
OVERFILL = 1.3
SETTLE_CHECK_STEPS = 50
RESETTLE_S = 0.4
#: Fixed extra settling after the last settle: a bed that just passed the speed test still relaxes
#: (its heightmap sank ~80 cm^3 in the next second, gravel), which a scoop would read as volume.
FINAL_RELAX_S = 2.0
COMPACTION_S = 0.3


@dataclass
class SettledBed:
    """A settled bed: which shape every grain has and where it rests.

    Attributes:
        shapes: the terrain's grain library.
        shape_index: (N,) library index of every grain.
        positions: (N, 3) world positions of the grains' centres of mass.
        orientations: (N, 4) quaternions (x, y, z, w).
        packing_fraction: solid volume / bulk volume of the settled bed.
        max_speed_m_s: fastest grain when settling stopped.
    """

    shapes: list[GrainShape]
    shape_index: np.ndarray
    positions: np.ndarray
    orientations: np.ndarray
    packing_fraction: float
    max_speed_m_s: float

    @property
    def volumes_m3(self) -> np.ndarray:
        """(N,) solid volume of every grain."""
        return np.array([s.volume_m3 for s in self.shapes])[self.shape_index]


def preset_hash(terrain: TerrainPreset) -> str:
    """SHA-256 of the preset's physics content (name and description excluded)."""
    # exclude_none: an unset optional field (bed.pour_friction) leaves the hash of older presets as is
    content = terrain.model_dump(
        mode="json", exclude={"description", "coarse_graining"}, exclude_none=True
    )
    return hashlib.sha256(json.dumps(content, sort_keys=True).encode()).hexdigest()


def bed_seed(terrain: TerrainPreset, variant: int) -> int:
    """The pouring seed of bed ``variant``: from the terrain name, the variant and the preset hash."""
    text = f"{terrain.name}|{variant}|{preset_hash(terrain)}"
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:8], "little")


def _cache_path(
    terrain: TerrainPreset, variant: int, patch: Patch, config: SimBackendConfig, cache_dir: Path
) -> Path:
    engine = (
        config.physics_step_s,
        config.solver_iterations,
        config.contact_breaking_threshold_m,
        config.settle_max_s,
        config.settle_speed_m_s,
    )
    key = "|".join(
        [
            preset_hash(terrain),
            str(variant),
            patch.key(),
            repr(engine),
            str(p.getAPIVersion()),
            str(BED_FORMAT_VERSION),
        ]
    )
    digest = hashlib.sha256(key.encode()).hexdigest()[:20]
    return cache_dir / "beds" / f"{terrain.name}-v{variant}-{digest}.npz"


def set_grain_dynamics(body: int, terrain: TerrainPreset, client: int) -> None:
    """Contact properties of one grain.

    Bullet combines two bodies' friction and restitution as products and their rolling friction as
    r_a f_b + r_b f_a; each grain gets sqrt of the preset's grain-grain values so that the contact
    between two grains has exactly the preset's coefficients.
    """
    spec = terrain.particle
    f = float(np.sqrt(spec.friction))
    p.changeDynamics(
        body,
        -1,
        lateralFriction=f,
        rollingFriction=spec.rolling_friction / (2 * f) if f > 0 else 0.0,
        spinningFriction=spec.spinning_friction / (2 * f) if f > 0 else 0.0,
        restitution=float(np.sqrt(spec.restitution)),
        physicsClientId=client,
    )


def spawn_grains(
    shapes: list[GrainShape],
    shape_index: np.ndarray,
    positions: np.ndarray,
    orientations: np.ndarray,
    terrain: TerrainPreset,
    client: int,
) -> list[int]:
    """Create the grains (one batched ``createMultiBody`` per shape) and place them.

    Args:
        shapes: the grain library.
        shape_index, positions, orientations: per-grain shape, position and quaternion.
        terrain: for the contact properties.
        client: PyBullet physics client id.

    Returns:
        Body ids in the order of ``shape_index``.
    """
    ids = np.empty(len(shape_index), dtype=np.int64)
    for k, shape in enumerate(shapes):
        members = np.flatnonzero(shape_index == k)
        if len(members) == 0:
            continue
        collision = create_collision_shape(shape, client)
        created = p.createMultiBody(
            baseMass=shape.mass_kg,
            baseCollisionShapeIndex=collision,
            batchPositions=positions[members].tolist(),
            useMaximalCoordinates=True,
            physicsClientId=client,
        )
        created = [created] if isinstance(created, int) else list(created)
        ids[members] = created
    for i, body in enumerate(ids.tolist()):
        p.resetBasePositionAndOrientation(
            body, positions[i].tolist(), orientations[i].tolist(), physicsClientId=client
        )
        set_grain_dynamics(body, terrain, client)
    return ids.tolist()


def grain_states(bodies: list[int], client: int) -> tuple[np.ndarray, np.ndarray]:
    """(N, 3) positions and (N, 4) quaternions of the grains."""
    states = [p.getBasePositionAndOrientation(b, physicsClientId=client) for b in bodies]
    return np.array([s[0] for s in states]), np.array([s[1] for s in states])


def grain_speeds(bodies: list[int], client: int) -> np.ndarray:
    """(N,) linear speeds of the grains."""
    return np.array(
        [np.linalg.norm(p.getBaseVelocity(b, physicsClientId=client)[0]) for b in bodies]
    )


def random_quaternions(n: int, rng: np.random.Generator) -> np.ndarray:
    """(n, 4) uniformly random unit quaternions (x, y, z, w)."""
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def settle(
    bodies: list[int], config: SimBackendConfig, min_s: float, max_s: float, client: int
) -> int:
    """Step until every grain is slower than ``settle_speed_m_s`` (after ``min_s``, at most
    ``max_s``); returns the physics steps taken."""
    steps, max_steps = 0, int(round(max_s / config.physics_step_s))
    min_steps = int(round(min_s / config.physics_step_s))
    speed = float("inf")
    while steps < max_steps:
        for _ in range(SETTLE_CHECK_STEPS):
            p.stepSimulation(physicsClientId=client)
        steps += SETTLE_CHECK_STEPS
        speed = float(grain_speeds(bodies, client).max()) if bodies else 0.0
        if steps >= min_steps and speed < config.settle_speed_m_s:
            break
    return steps


def _compact(
    bodies: list[int], patch: Patch, terrain: TerrainPreset, config: SimBackendConfig, client: int
) -> None:
    """One tamping pass: a plate of the patch's size pressing at ``compaction_pressure_pa``."""
    positions, _ = grain_states(bodies, client)
    top = float(positions[:, 2].max()) + terrain.particle.size_max_m
    half = ((patch.x_max - patch.x_min) / 2 - 0.002, (patch.y_max - patch.y_min) / 2 - 0.002, 0.01)
    mass = terrain.bed.compaction_pressure_pa * patch.area_m2 / GRAVITY_M_S2
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=list(half), physicsClientId=client)
    plate = p.createMultiBody(
        mass,
        shape,
        basePosition=[(patch.x_min + patch.x_max) / 2, (patch.y_min + patch.y_max) / 2, top + 0.01],
        physicsClientId=client,
    )
    p.createConstraint(
        plate,
        -1,
        -1,
        -1,
        p.JOINT_PRISMATIC,
        [0, 0, 1],
        [0, 0, 0],
        [(patch.x_min + patch.x_max) / 2, (patch.y_min + patch.y_max) / 2, top + 0.01],
        physicsClientId=client,
    )
    for _ in range(int(round(COMPACTION_S / config.physics_step_s))):
        p.stepSimulation(physicsClientId=client)
    p.removeBody(plate, physicsClientId=client)


def _packing_fraction(
    volumes: np.ndarray, patch: Patch, terrain: TerrainPreset, rng: np.random.Generator
) -> float:
    """Solid volume of the bed over its bulk volume (patch x depth, minus the obstacles in it).

    Measured over the whole patch rather than a core: with 5 cm grains in a 20 cm wide patch a
    core away from the walls holds too few grains for a stable estimate.
    """
    lo = np.array([patch.x_min, patch.y_min, patch.floor_z])
    hi = np.array([patch.x_max, patch.y_max, patch.surface_z])
    samples = rng.uniform(lo, hi, size=(20000, 3))
    free = 1.0 - float(inside_obstacles(samples, terrain, 0.0).mean())
    return float(volumes.sum() / (float(np.prod(hi - lo)) * free))


def size_grading_shares(shapes: list[GrainShape], grading: str | None) -> np.ndarray:
    """The share of the grain count that each library shape gets.

    Args:
        shapes: the terrain's shape library (``size_classes`` x ``shape_variants`` shapes).
        grading: ``ParticleSpec.size_grading``: ``equal_mass`` gives each shape a count share
            inversely proportional to its volume, so every size class holds the same mass (the
            grains of a 2-5 cm gravel then number 15x more at 2 cm than at 5 cm); ``equal_count``
            or ``None`` gives every shape the same count.

    Returns:
        (len(shapes),) shares summing to 1.
    """
    if grading == "equal_mass":
        weights = 1.0 / np.array([s.volume_m3 for s in shapes])
    else:
        weights = np.ones(len(shapes))
    return weights / weights.sum()


def mean_grain_volume_m3(shapes: list[GrainShape], grading: str | None) -> float:
    """Expected solid volume of one grain drawn by the size grading."""
    volumes = np.array([s.volume_m3 for s in shapes])
    if grading == "equal_mass":
        return float(size_grading_shares(shapes, grading) @ volumes)
    return float(volumes.mean())  # as before size grading, to the last bit (it sets grain counts)


def draw_grain_shapes(
    shapes: list[GrainShape], grading: str | None, n: int, rng: np.random.Generator
) -> np.ndarray:
    """Library indices of ``n`` grains drawn by the size grading (beds and repose piles alike).

    Args:
        shapes: the terrain's shape library.
        grading: ``ParticleSpec.size_grading`` (see ``size_grading_shares``).
        n: how many grains.
        rng: the pour's generator.

    Returns:
        (n,) indices into ``shapes``.
    """
    if grading == "equal_mass":
        return rng.choice(len(shapes), size=n, p=size_grading_shares(shapes, grading))
    # The draw of every bed poured before size grading existed: kept, and so are their beds.
    return rng.integers(0, len(shapes), size=n)


def pour_bed(
    terrain: TerrainPreset, variant: int, patch: Patch, config: SimBackendConfig
) -> SettledBed:
    """Pour and settle bed ``variant`` in its own PyBullet world (deterministic in its seed).

    Args:
        terrain: the material.
        variant: bed variant index.
        patch: the simulated patch.
        config: engine and settling settings.

    Returns:
        The settled bed.

    Raises:
        BackendError: the patch would need more than ``max_bed_particles`` grains.
    """
    seed = bed_seed(terrain, variant)
    rng = np.random.default_rng(seed)
    shapes = shape_library(terrain.particle, int(preset_hash(terrain)[:8], 16))
    mean_volume = mean_grain_volume_m3(shapes, terrain.particle.size_grading)
    depth = patch.surface_z - patch.floor_z
    bulk = patch.area_m2 * depth * OVERFILL
    n_target = int(bulk * TYPICAL_PACKING[terrain.particle.shape] / mean_volume)
    if n_target * 0.85 > config.max_bed_particles:
        raise BackendError(
            f"terrain {terrain.name!r} needs ~{int(n_target / OVERFILL)} grains for the "
            f"{patch.x_max - patch.x_min:.2f} x {patch.y_max - patch.y_min:.2f} m patch, more than "
            f"max_bed_particles={config.max_bed_particles}; coarsen the grains or shrink the region"
        )
    spacing = 1.05 * max(s.max_dimension_m for s in shapes)
    nx = max(1, int((patch.x_max - patch.x_min) / spacing))
    ny = max(1, int((patch.y_max - patch.y_min) / spacing))
    sites = []
    layer = 0
    while len(sites) < n_target:
        ix, iy = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
        layer_sites = np.column_stack(
            [
                patch.x_min + (ix.ravel() + 0.5) * (patch.x_max - patch.x_min) / nx,
                patch.y_min + (iy.ravel() + 0.5) * (patch.y_max - patch.y_min) / ny,
                np.full(ix.size, patch.floor_z + (layer + 0.5) * spacing),
            ]
        )
        layer_sites = layer_sites[~inside_obstacles(layer_sites, terrain, spacing / 2)]
        sites.extend(layer_sites.tolist())
        layer += 1
        if layer > 400:
            raise BackendError(
                f"cannot place {n_target} grains around the obstacles of {terrain.name!r}"
            )
    positions = np.array(sites[:n_target])
    positions[:, :2] += rng.uniform(-0.05, 0.05, size=(n_target, 2)) * spacing
    shape_index = draw_grain_shapes(shapes, terrain.particle.size_grading, n_target, rng)
    orientations = random_quaternions(n_target, rng)

    # Every scene (tuned or PyBullet defaults, either kind of static body) restores the same beds,
    # poured against static rigid walls: the beds whose packing was calibrated (docs/fidelity.md),
    # and the same grains in every scene of the bench's physics check, at PyBullet's own warm starting
    # (warm_starting_factor is the scoops' setting, and not part of the cache key).
    config = config.model_copy(
        update={
            "engine_preset": "tuned",
            "static_bodies": "rigid",
            "warm_starting_factor": PYBULLET_WARM_STARTING_FACTOR,
        }
    )
    client = p.connect(p.DIRECT)
    try:
        configure_engine(config, client)
        build_container(patch, config, float(positions[:, 2].max()) + spacing, client)
        build_obstacles(terrain, config, client)
        # bed.pour_friction: poured and tamped with lower grain friction (densifies as vibration
        # does), then the material's own friction for the strike-off, the last settle and scoops.
        pour = terrain
        if terrain.bed.pour_friction is not None:
            particle = terrain.particle.model_copy(update={"friction": terrain.bed.pour_friction})
            pour = terrain.model_copy(update={"particle": particle})
        bodies = spawn_grains(shapes, shape_index, positions, orientations, pour, client)
        settle(bodies, config, 0.6, config.settle_max_s, client)
        for _ in range(terrain.bed.compaction_passes):
            _compact(bodies, patch, terrain, config, client)
            settle(bodies, config, 0.1, config.settle_max_s / 2, client)
        if pour is not terrain:
            for body in bodies:
                set_grain_dynamics(body, terrain, client)
        positions, _ = grain_states(bodies, client)
        above = positions[:, 2] > patch.surface_z
        for body in np.array(bodies)[above].tolist():
            p.removeBody(body, physicsClientId=client)
        bodies = np.array(bodies)[~above].tolist()
        shape_index = shape_index[~above]
        settle(bodies, config, RESETTLE_S, config.settle_max_s, client)
        for _ in range(int(round(FINAL_RELAX_S / config.physics_step_s))):
            p.stepSimulation(physicsClientId=client)
        speed = float(grain_speeds(bodies, client).max()) if bodies else 0.0
        positions, orientations = grain_states(bodies, client)
    finally:
        p.disconnect(client)
    volumes = np.array([s.volume_m3 for s in shapes])[shape_index]
    packing = _packing_fraction(volumes, patch, terrain, rng)
    return SettledBed(shapes, shape_index, positions, orientations, packing, speed)


def _save(bed: SettledBed, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f"{path.stem}.{os.getpid()}.tmp.npz")
    shapes_json = json.dumps([dataclasses.asdict(s) for s in bed.shapes])
    np.savez(
        tmp,
        shape_index=bed.shape_index,
        positions=bed.positions,
        orientations=bed.orientations,
        packing_fraction=bed.packing_fraction,
        max_speed=bed.max_speed_m_s,
        shapes=shapes_json,
    )
    os.replace(tmp, path)


def _load(path: Path) -> SettledBed:
    with np.load(path) as data:
        shapes = [
            GrainShape(
                parts=tuple(
                    Primitive(
                        pr["kind"],
                        tuple(pr["size"]),
                        tuple(pr["position"]),
                        tuple(pr["quaternion"]),
                    )
                    for pr in s["parts"]
                ),
                volume_m3=s["volume_m3"],
                max_dimension_m=s["max_dimension_m"],
                mass_kg=s["mass_kg"],
            )
            for s in json.loads(str(data["shapes"]))
        ]
        return SettledBed(
            shapes,
            data["shape_index"].copy(),
            data["positions"].copy(),
            data["orientations"].copy(),
            float(data["packing_fraction"]),
            float(data["max_speed"]),
        )


def pouring_engine(config: SimBackendConfig) -> SimBackendConfig:
    """The engine settings a bed is poured and cached at: the scoops' own, except the solver
    iterations where ``bed_solver_iterations`` is set.

    Args:
        config: the backend's settings.

    Returns:
        ``config`` with ``solver_iterations`` replaced by ``bed_solver_iterations`` (if set).
    """
    if config.bed_solver_iterations is None:
        return config
    return config.model_copy(
        update={"solver_iterations": config.bed_solver_iterations, "bed_solver_iterations": None}
    )


def load_or_pour_bed(
    terrain: TerrainPreset, variant: int, patch: Patch, config: SimBackendConfig, cache_dir: Path
) -> SettledBed:
    """The settled bed ``variant`` for ``patch``: from the cache, or poured and cached.

    Args:
        terrain: the material.
        variant: bed variant index.
        patch: the simulated patch.
        config: engine and settling settings (part of the cache key); a bed is poured at
            ``bed_solver_iterations`` where that is set.
        cache_dir: the backend's cache directory (beds go to ``cache_dir/beds``).

    Returns:
        The settled bed.
    """
    config = pouring_engine(config)
    path = _cache_path(terrain, variant, patch, config, cache_dir)
    if path.exists():
        return _load(path)
    bed = pour_bed(terrain, variant, patch, config)
    _save(bed, path)
    return bed
