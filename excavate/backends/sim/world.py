"""Engine settings and the static world: the box, the simulated patch, the hidden obstacles.

Only a patch of the 0.9 x 0.6 x 0.2 m box around the planned tip path holds grains (the planned
path's xy extent plus ``bed_margin_m`` on every side, rounded outwards to ``bed_grid_m``). The
rest of the box is a rigid slab up to the surface, whose inner faces are the patch walls: grains
the scoop cannot disturb cost as much simulation time as disturbed ones (PyBullet spends ~10 us per
grain per step), and a full box of pebbles would be ~30 times slower for the same scoop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pybullet as p

from excavate.config.sim import PYBULLET_WARM_STARTING_FACTOR, SimBackendConfig
from excavate.config.terrain import RockObstacle, SlopeObstacle, TerrainPreset

BOX_SIZE_M = (0.6, 0.9, 0.2)  # along world x, along world y, height
WALL_THICKNESS_M = 0.02
GRAVITY_M_S2 = 9.81
#: Collision group of the robot and scoop: rays of the overhead camera skip it.
ROBOT_GROUP = 4
#: PyBullet's default group of dynamic bodies (the grains).
GRAIN_GROUP = 1
CAMERA_RAY_MASK = 1 | 2


@dataclass(frozen=True)
class Patch:
    """The simulated part of the bed, in world coordinates (metres).

    Attributes:
        x_min, x_max, y_min, y_max: horizontal extent.
        floor_z: the box floor (top face).
        surface_z: the settled surface.
    """

    x_min: float
    x_max: float
    y_min: float
    y_max: float
    floor_z: float
    surface_z: float

    @property
    def area_m2(self) -> float:
        """Horizontal area."""
        return (self.x_max - self.x_min) * (self.y_max - self.y_min)

    def key(self) -> str:
        """A stable text form for cache keys."""
        return f"{self.x_min:.4f},{self.x_max:.4f},{self.y_min:.4f},{self.y_max:.4f},{self.floor_z:.4f},{self.surface_z:.4f}"


def box_interior(config: SimBackendConfig) -> tuple[float, float, float, float]:
    """(x_min, x_max, y_min, y_max) of the inside of the box."""
    cx, cy = config.box_center_xy_m
    return (
        cx - BOX_SIZE_M[0] / 2,
        cx + BOX_SIZE_M[0] / 2,
        cy - BOX_SIZE_M[1] / 2,
        cy + BOX_SIZE_M[1] / 2,
    )


def patch_for_region(
    region_xy_m: tuple[float, float, float, float],
    config: SimBackendConfig,
    surface_z_m: float,
    fill_height_m: float,
) -> Patch:
    """The simulated patch for a planned tip path.

    Args:
        region_xy_m: (x_min, x_max, y_min, y_max) of the planned tip path.
        config: backend settings (margin, grid, box position).
        surface_z_m: world height of the settled surface.
        fill_height_m: bed depth.

    Returns:
        The path's extent plus the margin, rounded outwards to the grid and clipped to the box.
    """
    g, m = config.bed_grid_m, config.bed_margin_m
    bx0, bx1, by0, by1 = box_interior(config)
    x0, x1, y0, y1 = region_xy_m

    def down(v: float) -> float:
        return math.floor(round(v / g, 6)) * g

    def up(v: float) -> float:
        return math.ceil(round(v / g, 6)) * g

    return Patch(
        x_min=max(bx0, down(x0 - m)),
        x_max=min(bx1, up(x1 + m)),
        y_min=max(by0, down(y0 - m)),
        y_max=min(by1, up(y1 + m)),
        floor_z=surface_z_m - fill_height_m,
        surface_z=surface_z_m,
    )


#: PyBullet's own defaults of the parameters ``configure_engine`` tunes (the bench's reference).
PYBULLET_DEFAULT_ENGINE = {
    "numSolverIterations": 50,
    "contactBreakingThreshold": 0.02,
    "deterministicOverlappingPairs": 1,
    "warmStartingFactor": PYBULLET_WARM_STARTING_FACTOR,
}


def configure_engine(config: SimBackendConfig, client: int) -> None:
    """Gravity, time step and solver settings (identical for pouring and for scoops).

    With ``engine_preset: pybullet_defaults`` every parameter is PyBullet's default except the
    time step (``physics_step_s``: PyBullet's 1/240 s does not divide the 2 ms control period).
    The defaults are set explicitly because Bullet's contact breaking threshold is global to the
    process: a world made earlier in the same process would otherwise leave its value behind.

    Args:
        config: backend settings (step, iterations, contact breaking threshold, friction ERP,
            warm starting, preset).
        client: PyBullet physics client id.
    """
    p.setGravity(0.0, 0.0, -GRAVITY_M_S2, physicsClientId=client)
    if config.engine_preset == "pybullet_defaults":
        tuned = dict(PYBULLET_DEFAULT_ENGINE)
    else:
        tuned = {
            "numSolverIterations": config.solver_iterations,
            "contactBreakingThreshold": config.contact_breaking_threshold_m,
            "deterministicOverlappingPairs": 0,
            "frictionERP": config.friction_erp,
            "warmStartingFactor": config.warm_starting_factor,
        }
    p.setPhysicsEngineParameter(
        fixedTimeStep=config.physics_step_s, numSubSteps=0, physicsClientId=client, **tuned
    )


def anchor_friction(bodies: list[int], config: SimBackendConfig, client: int) -> None:
    """Give the grains Bullet's friction anchors (``friction_anchors``, tuned engine only).

    A grain contact whose friction force stays inside its Coulomb cone keeps the point where it
    began, and the solver adds ``frictionERP`` x (the tangential drift since then) / step to its
    friction rows: static friction becomes a stiff tangential spring that lets go when the contact
    slides, as the tangential spring with history of a DEM contact (Cundall and Strack 1979).
    Without it a contact's friction is a velocity constraint only, and what 20 solver iterations
    leave unsolved integrates into drift: a loaded bed creeps away from a held blade.
    """
    if config.engine_preset != "tuned" or not config.friction_anchors:
        return
    for body in bodies:
        p.changeDynamics(body, -1, frictionAnchor=1, physicsClientId=client)


def _static_body(
    shape: int,
    centre: tuple[float, float, float],
    rigid: bool,
    client: int,
    quaternion: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0),
) -> int:
    """A fixed body: a plain rigid body (``rigid``) or a fixed-base PyBullet multibody.

    Grain contacts with a fixed multibody go through Bullet's multibody constraint path (a
    Jacobian per contact); with a static rigid body they are ordinary rigid-body contacts, which
    cost less to set up and solve. Either body is immovable, so the contact physics is the same.
    """
    return p.createMultiBody(
        0.0,
        shape,
        basePosition=list(centre),
        baseOrientation=list(quaternion),
        useMaximalCoordinates=rigid,
        physicsClientId=client,
    )


def _static_box(
    half: tuple[float, float, float],
    centre: tuple[float, float, float],
    rigid: bool,
    client: int,
    quaternion: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0),
) -> int:
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=list(half), physicsClientId=client)
    return _static_body(shape, centre, rigid, client, quaternion)


def build_container(
    patch: Patch, config: SimBackendConfig, wall_top_z: float | None, client: int
) -> list[int]:
    """Static bodies around the patch.

    Args:
        patch: the simulated patch.
        config: backend settings (box position).
        wall_top_z: ``None`` for the scoop world (the box with rigid slabs up to the surface around
            the patch), or a height for pouring (plain walls on the patch boundary up to there).
        client: PyBullet physics client id.

    Returns:
        Body ids of the static bodies.
    """
    t = WALL_THICKNESS_M
    rigid = config.static_bodies == "rigid"
    bx0, bx1, by0, by1 = box_interior(config)
    fz = patch.floor_z
    bodies = [
        _static_box(
            ((bx1 - bx0) / 2 + t, (by1 - by0) / 2 + t, t / 2),
            ((bx0 + bx1) / 2, (by0 + by1) / 2, fz - t / 2),
            rigid,
            client,
        )
    ]

    def block(x0: float, x1: float, y0: float, y1: float, z1: float) -> None:
        if x1 - x0 > 1e-6 and y1 - y0 > 1e-6:
            bodies.append(
                _static_box(
                    ((x1 - x0) / 2, (y1 - y0) / 2, (z1 - fz) / 2),
                    ((x0 + x1) / 2, (y0 + y1) / 2, (fz + z1) / 2),
                    rigid,
                    client,
                )
            )

    if wall_top_z is None:
        top = fz + BOX_SIZE_M[2]
        for x0, x1, y0, y1 in (
            (bx0 - t, bx0, by0 - t, by1 + t),
            (bx1, bx1 + t, by0 - t, by1 + t),
            (bx0, bx1, by0 - t, by0),
            (bx0, bx1, by1, by1 + t),
        ):
            block(x0, x1, y0, y1, top)
        s = patch.surface_z
        block(bx0, bx1, by0, patch.y_min, s)
        block(bx0, bx1, patch.y_max, by1, s)
        block(bx0, patch.x_min, patch.y_min, patch.y_max, s)
        block(patch.x_max, bx1, patch.y_min, patch.y_max, s)
    else:
        x0, x1, y0, y1 = patch.x_min, patch.x_max, patch.y_min, patch.y_max
        for wx0, wx1, wy0, wy1 in (
            (x0 - t, x0, y0 - t, y1 + t),
            (x1, x1 + t, y0 - t, y1 + t),
            (x0, x1, y0 - t, y0),
            (x0, x1, y1, y1 + t),
        ):
            block(wx0, wx1, wy0, wy1, wall_top_z)
    return bodies


def build_obstacles(terrain: TerrainPreset, config: SimBackendConfig, client: int) -> list[int]:
    """The terrain's rigid hidden obstacles, all static (the paper fixes its slope; its rock lies in
    refilled soil, and a fixed one is a simplification, docs/fidelity.md session 7).

    Args:
        terrain: the terrain with its obstacles.
        config: backend settings (``static_bodies``).
        client: PyBullet physics client id.

    Returns:
        Body ids.
    """
    rigid = config.static_bodies == "rigid"
    bodies = []
    for ob in terrain.bed.obstacles:
        if isinstance(ob, RockObstacle):
            shape = p.createCollisionShape(
                p.GEOM_SPHERE, radius=ob.radius_m, physicsClientId=client
            )
            bodies.append(_static_body(shape, tuple(ob.center_m), rigid, client))
        elif isinstance(ob, SlopeObstacle):
            quat = p.getQuaternionFromEuler((0.0, ob.pitch_rad, 0.0))
            half = tuple(s / 2 for s in ob.size_m)
            bodies.append(_static_box(half, tuple(ob.center_m), rigid, client, tuple(quat)))
    return bodies


def inside_obstacles(points: np.ndarray, terrain: TerrainPreset, clearance_m: float) -> np.ndarray:
    """Which points lie within ``clearance_m`` of an obstacle (used to keep poured grains out).

    Args:
        points: (N, 3) world positions.
        terrain: the terrain with its obstacles.
        clearance_m: extra distance around every obstacle.

    Returns:
        Boolean mask (N,).
    """
    hit = np.zeros(len(points), dtype=bool)
    for ob in terrain.bed.obstacles:
        rel = points - np.asarray(ob.center_m)
        if isinstance(ob, RockObstacle):
            hit |= np.linalg.norm(rel, axis=1) < ob.radius_m + clearance_m
        else:
            c, s = math.cos(ob.pitch_rad), math.sin(ob.pitch_rad)
            local = rel @ np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])  # R^T applied
            half = np.asarray(ob.size_m) / 2 + clearance_m
            hit |= np.all(np.abs(local) < half, axis=1)
    return hit
