"""Grain shapes: a small deterministic library per terrain, built into PyBullet collision shapes.

Sizes are sampled at ``size_classes`` discrete values spanning [size_min, size_max] (one PyBullet
shape per class and variant, so a whole class is created with one batched ``createMultiBody``).
Every shape is centred on its volume centroid, so the body frame is its centre of mass.

Shapes (``ParticleSpec.shape``):
* sphere: diameter = size.
* block: a cuboid size x (0.65-0.9) size x (0.5-0.75) size (crushed-rock proportions; box-box
  contacts are about 3x cheaper than hull-hull contacts in Bullet).
* hull: angular convex polyhedron, the hull of 10 random points on an ellipsoid with axes
  (1, 0.6-0.9, 0.45-0.75) x size / 2 (crushed-rock proportions).
* rock: an irregular convex block, the block's cuboid with each of its 8 corners moved inwards
  by a random 0-30 % of each half extent; no two faces are parallel, so grains meet on edges and
  corners as crushed rock does, not face to face (8 vertices: the cheapest hull).
* plate: a flat box, size x (0.6-1.0) size x aspect_ratio * size (slate chips).
* stick: two boxes joined at a 25-50 degree kink, width aspect_ratio * size, thickness 0.6 width;
  non-convex, so neighbours hook into each other (mulch chips).
* clump: three overlapping spheres in a bent row (irregular soil crumbs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pybullet as p
from scipy.spatial import ConvexHull

from excavate.config.terrain import ParticleSpec

HULL_POINTS = 10
#: Largest inward move of a rock's corner, as a fraction of each half extent.
ROCK_CORNER_CUT = 0.3


@dataclass(frozen=True)
class Primitive:
    """One convex part of a grain, in the grain's body frame.

    Attributes:
        kind: "sphere", "box" or "hull".
        size: sphere (radius,), box (half extents), hull: flattened vertices.
        position: part centre in the body frame.
        quaternion: part orientation (x, y, z, w) in the body frame.
    """

    kind: str
    size: tuple[float, ...]
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quaternion: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)


@dataclass(frozen=True)
class GrainShape:
    """One grain shape of the library.

    Attributes:
        parts: its convex parts (one for convex grains).
        volume_m3: solid volume.
        max_dimension_m: largest extent (the sieve size of the material).
    """

    parts: tuple[Primitive, ...]
    volume_m3: float
    max_dimension_m: float
    mass_kg: float = field(default=0.0)


def _sizes(spec: ParticleSpec) -> np.ndarray:
    if spec.size_classes == 1:
        return np.array([(spec.size_min_m + spec.size_max_m) / 2])
    return np.linspace(spec.size_min_m, spec.size_max_m, spec.size_classes)


def _hull(size: float, rng: np.random.Generator) -> tuple[Primitive, float]:
    axes = np.array([1.0, rng.uniform(0.6, 0.9), rng.uniform(0.45, 0.75)]) * size / 2
    d = rng.normal(size=(HULL_POINTS, 3))
    return _centred_hull(d / np.linalg.norm(d, axis=1, keepdims=True) * axes)


def _crushed_rock_half_extents(size: float, rng: np.random.Generator) -> np.ndarray:
    """Half extents of a cuboid of crushed-rock proportions: size x (0.65-0.9) x (0.5-0.75)."""
    return np.array([1.0, rng.uniform(0.65, 0.9), rng.uniform(0.5, 0.75)]) * size / 2


def _rock(size: float, rng: np.random.Generator) -> tuple[Primitive, float]:
    half = _crushed_rock_half_extents(size, rng)
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    corners = signs * half * (1.0 - rng.uniform(0.0, ROCK_CORNER_CUT, size=(8, 3)))
    return _centred_hull(corners)


def _centred_hull(pts: np.ndarray) -> tuple[Primitive, float]:
    """The convex hull of ``pts`` as a hull primitive centred on its volume centroid."""
    hull = ConvexHull(pts)
    # Volume centroid: weighted centroids of the tetrahedra (origin inside the hull) of each facet.
    c0 = pts.mean(axis=0)
    vols, cents = [], []
    for simplex in hull.simplices:
        a, b, c = pts[simplex]
        vols.append(abs(np.dot(a - c0, np.cross(b - c0, c - c0))) / 6.0)
        cents.append((a + b + c + c0) / 4.0)
    vols_arr = np.array(vols)
    centroid = (np.array(cents) * vols_arr[:, None]).sum(axis=0) / vols_arr.sum()
    verts = pts[hull.vertices] - centroid
    return Primitive("hull", tuple(float(v) for v in verts.ravel())), float(hull.volume)


def _block(size: float, rng: np.random.Generator) -> tuple[Primitive, float]:
    half = tuple(float(h) for h in _crushed_rock_half_extents(size, rng))
    return Primitive("box", half), 8.0 * half[0] * half[1] * half[2]


def _plate(size: float, aspect: float, rng: np.random.Generator) -> tuple[Primitive, float]:
    half = (size / 2, rng.uniform(0.6, 1.0) * size / 2, aspect * size / 2)
    return Primitive("box", half), 8.0 * half[0] * half[1] * half[2]


def _stick(
    size: float, aspect: float, rng: np.random.Generator
) -> tuple[tuple[Primitive, ...], float]:
    kink = rng.uniform(math.radians(25), math.radians(50))
    arm = size / (2 * math.cos(kink / 2)) / 2  # half length of each arm so the chip spans ~size
    width = aspect * size
    half = (arm, width / 2, 0.3 * width)
    parts = []
    for sign in (-1.0, 1.0):  # the arms meet end to end at the origin, bent by the kink
        direction = np.array([sign * math.cos(kink / 2), math.sin(kink / 2), 0.0])
        centre = arm * direction
        quat = p.getQuaternionFromEuler((0.0, 0.0, float(math.atan2(direction[1], direction[0]))))
        parts.append(Primitive("box", half, tuple(float(c) for c in centre), tuple(quat)))
    centroid = np.mean([pr.position for pr in parts], axis=0)
    parts = [
        Primitive(
            pr.kind,
            pr.size,
            tuple(float(c) for c in np.array(pr.position) - centroid),
            pr.quaternion,
        )
        for pr in parts
    ]
    return tuple(parts), 2 * 8.0 * half[0] * half[1] * half[2]


def _clump(size: float, rng: np.random.Generator) -> tuple[tuple[Primitive, ...], float]:
    r = size / 3.6
    bend = rng.uniform(0.0, math.radians(60))
    centres = np.array(
        [[-1.2 * r, 0, 0], [0, 0, 0], [1.2 * r * math.cos(bend), 1.2 * r * math.sin(bend), 0]]
    )
    centres -= centres.mean(axis=0)
    parts = tuple(Primitive("sphere", (r,), tuple(float(c) for c in ctr)) for ctr in centres)
    # Two overlaps of spheres at 1.2 r: each lens has volume pi (4r + d)(2r - d)^2 / 12.
    d = 1.2 * r
    lens = math.pi * (4 * r + d) * (2 * r - d) ** 2 / 12
    return parts, 3 * (4 / 3) * math.pi * r**3 - 2 * lens


def shape_library(spec: ParticleSpec, seed: int) -> list[GrainShape]:
    """The grain shapes of one terrain, deterministic in ``seed``.

    Args:
        spec: the terrain's particle description.
        seed: seed of the shapes (from the preset's hash, shared by all beds of the terrain).

    Returns:
        size_classes x shape_variants shapes (spheres: one per size class).
    """
    rng = np.random.default_rng(seed)
    variants = 1 if spec.shape == "sphere" else spec.shape_variants
    library = []
    for size in _sizes(spec):
        for _ in range(variants):
            if spec.shape == "sphere":
                parts, volume = (Primitive("sphere", (size / 2,)),), math.pi / 6 * size**3
            elif spec.shape == "block":
                part, volume = _block(size, rng)
                parts = (part,)
            elif spec.shape == "hull":
                part, volume = _hull(size, rng)
                parts = (part,)
            elif spec.shape == "rock":
                part, volume = _rock(size, rng)
                parts = (part,)
            elif spec.shape == "plate":
                part, volume = _plate(size, spec.aspect_ratio, rng)
                parts = (part,)
            elif spec.shape == "stick":
                parts, volume = _stick(size, spec.aspect_ratio, rng)
            else:
                parts, volume = _clump(size, rng)
            library.append(
                GrainShape(parts, float(volume), float(size), float(volume * spec.density_kg_m3))
            )
    return library


def create_collision_shape(shape: GrainShape, client: int) -> int:
    """Create the PyBullet collision shape of a grain.

    Args:
        shape: the grain shape.
        client: PyBullet physics client id.

    Returns:
        The collision shape id.
    """

    def one(pr: Primitive) -> dict:
        if pr.kind == "sphere":
            return {"shapeType": p.GEOM_SPHERE, "radius": pr.size[0]}
        if pr.kind == "box":
            return {"shapeType": p.GEOM_BOX, "halfExtents": list(pr.size)}
        verts = np.array(pr.size).reshape(-1, 3).tolist()
        return {"shapeType": p.GEOM_MESH, "vertices": verts}

    if len(shape.parts) == 1 and shape.parts[0].position == (0.0, 0.0, 0.0):
        return p.createCollisionShape(physicsClientId=client, **one(shape.parts[0]))
    specs = [one(pr) for pr in shape.parts]
    kwargs: dict = {
        "shapeTypes": [s["shapeType"] for s in specs],
        "collisionFramePositions": [list(pr.position) for pr in shape.parts],
        "collisionFrameOrientations": [list(pr.quaternion) for pr in shape.parts],
    }
    if all("radius" in s for s in specs):
        kwargs["radii"] = [s["radius"] for s in specs]
    else:
        kwargs["halfExtents"] = [s.get("halfExtents", [0, 0, 0]) for s in specs]
    return p.createCollisionShapeArray(physicsClientId=client, **kwargs)
