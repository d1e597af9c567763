"""The grain library: every shape is centred on its centre of mass, has the sieve size asked for
and the volume it claims, and the same seed gives the same grains."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest
from scipy.spatial import ConvexHull, Delaunay

from excavate.backends.sim.bed import draw_grain_shapes, preset_hash, size_grading_shares
from excavate.backends.sim.particles import (
    ROCK_CORNER_CUT,
    create_collision_shape,
    shape_library,
)
from excavate.config.loader import load_terrain
from excavate.config.terrain import ParticleSpec

SHAPES = ["sphere", "block", "rock", "hull", "plate", "stick", "clump"]


def _spec(shape: str) -> ParticleSpec:
    return ParticleSpec(
        shape=shape,
        size_min_m=0.02,
        size_max_m=0.05,
        aspect_ratio=0.3,
        density_kg_m3=2650.0,
        friction=0.7,
    )


@pytest.mark.parametrize("shape", SHAPES)
def test_every_shape_is_deterministic_sized_and_massive(shape):
    library = shape_library(_spec(shape), seed=3)
    assert library == shape_library(_spec(shape), seed=3)
    sizes = sorted({g.max_dimension_m for g in library})
    assert sizes[0] == pytest.approx(0.02) and sizes[-1] == pytest.approx(0.05)
    for grain in library:
        assert 0.0 < grain.volume_m3 < grain.max_dimension_m**3
        assert grain.mass_kg == pytest.approx(grain.volume_m3 * 2650.0)


@pytest.mark.parametrize("shape", ["rock", "hull"])
def test_hull_grains_are_centred_on_their_volume_centroid(shape):
    for grain in shape_library(_spec(shape), seed=5):
        verts = np.array(grain.parts[0].size).reshape(-1, 3)
        hull = ConvexHull(verts)
        assert hull.volume == pytest.approx(grain.volume_m3, rel=1e-9)
        # The centroid by another decomposition than the library's: a Delaunay tetrahedralisation.
        tets = verts[Delaunay(verts).simplices]  # (T, 4, 3)
        edges = tets[:, 1:] - tets[:, :1]
        vols = np.abs(np.linalg.det(edges)) / 6
        assert vols.sum() == pytest.approx(grain.volume_m3, rel=1e-9)
        centroid = (tets.mean(axis=1) * vols[:, None]).sum(axis=0) / vols.sum()
        assert np.linalg.norm(centroid) < 1e-9


def test_rocks_are_cuboids_with_their_corners_moved_in_and_no_parallel_faces():
    for grain in shape_library(_spec("rock"), seed=7):
        verts = np.array(grain.parts[0].size).reshape(-1, 3)
        assert len(verts) == 8  # every corner stays a vertex of the hull
        extent = verts.max(axis=0) - verts.min(axis=0)
        assert extent[0] <= grain.max_dimension_m + 1e-12
        assert extent[0] >= (1 - ROCK_CORNER_CUT) * grain.max_dimension_m
        hull = ConvexHull(verts)
        box = np.prod(extent)
        assert (1 - ROCK_CORNER_CUT) ** 3 * box * 0.5 < hull.volume < box
        # The facets' planes, merged where coplanar: no two distinct faces face opposite ways
        # (a cuboid's six faces are three parallel pairs).
        planes = np.unique(np.round(hull.equations[:, :3], 9), axis=0)
        dots = planes @ planes.T
        np.fill_diagonal(dots, 0.0)
        assert dots.min() > -1.0 + 1e-6


@pytest.mark.parametrize("shape", SHAPES)
def test_every_shape_builds_a_pybullet_collision_shape(shape):
    cid = p.connect(p.DIRECT)
    try:
        for grain in shape_library(_spec(shape), seed=1)[:3]:
            shape_id = create_collision_shape(grain, cid)
            body = p.createMultiBody(1.0, shape_id, physicsClientId=cid)
            lo, hi = p.getAABB(body, physicsClientId=cid)
            span = max(h - lo_ for lo_, h in zip(lo, hi, strict=True))
            # Bullet pads an AABB with its collision margin (a few mm).
            assert 0.5 * grain.max_dimension_m < span < grain.max_dimension_m + 0.02
    finally:
        p.disconnect(cid)


def _mass_per_size_class(library, shares):
    sizes = np.array([g.max_dimension_m for g in library])
    mass = shares * np.array([g.mass_kg for g in library])
    return np.array([mass[sizes == s].sum() for s in np.unique(sizes)]) / mass.sum()


def test_equal_mass_grading_puts_the_same_mass_in_every_size_class():
    library = shape_library(_spec("block"), seed=3)
    shares = size_grading_shares(library, "equal_mass")
    assert shares.sum() == pytest.approx(1.0)
    assert _mass_per_size_class(library, shares) == pytest.approx(np.full(4, 0.25))
    # The 2 cm grains then outnumber the 5 cm ones by about (5/2)^3.
    sizes = np.array([g.max_dimension_m for g in library])
    ratio = shares[np.isclose(sizes, 0.02)].sum() / shares[np.isclose(sizes, 0.05)].sum()
    assert 10.0 < ratio < 20.0


def test_equal_count_grading_leaves_most_of_the_mass_in_the_largest_class():
    library = shape_library(_spec("block"), seed=3)
    for grading in (None, "equal_count"):
        shares = size_grading_shares(library, grading)
        assert shares == pytest.approx(np.full(len(library), 1.0 / len(library)))
        assert _mass_per_size_class(library, shares)[-1] > 0.5


def test_an_unset_size_grading_keeps_the_hash_and_so_the_beds_of_older_presets():
    gravel = load_terrain("gravel", {"particle": {"size_grading": None}})
    assert "size_grading" not in gravel.model_dump(mode="json", exclude_none=True)["particle"]
    graded = load_terrain("gravel", {"particle": {"size_grading": "equal_mass"}})
    assert preset_hash(graded) != preset_hash(gravel)


def test_the_grain_draw_follows_the_grading_and_keeps_the_old_draw_when_unset():
    library = shape_library(_spec("block"), seed=3)
    drawn = draw_grain_shapes(library, "equal_mass", 60_000, np.random.default_rng(4))
    counts = np.bincount(drawn, minlength=len(library)) / len(drawn)
    assert counts == pytest.approx(size_grading_shares(library, "equal_mass"), abs=0.01)
    # Unset: exactly the draw every bed was poured with before size grading existed.
    old = np.random.default_rng(5).integers(0, len(library), size=500)
    assert np.array_equal(draw_grain_shapes(library, None, 500, np.random.default_rng(5)), old)
