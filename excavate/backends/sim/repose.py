"""The angle of repose of a terrain preset: a bulk property to check a material model against.

A DEM material is calibrated on bulk behaviour, not on its contact coefficients alone: the same
grain friction gives different piles for blocks, plates and spheres. This module pours a
fixed-base pile (the funnel method of ISO 4324 and of most DEM calibration studies): grains fall
in small batches onto the centre of a round base of radius ``R`` that is as rough as the grains,
until the pile reaches the base's edges and sheds the rest. The angle is the slope of the pile's
upper envelope between 0.25 R and 0.85 R from the axis (the apex and the toe, a grain or two
each, are left out).

    python -m excavate.backends.sim.repose gravel pebbles --radius-m 0.2

It runs in its own PyBullet world, with the engine settings of the scoops (``configure_engine``
and the friction anchors) and each preset's grain library, so it measures the material the
scoops meet.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass

import numpy as np
import pybullet as p

from excavate.config.loader import load_terrain
from excavate.config.sim import SimBackendConfig
from excavate.config.terrain import TerrainPreset

from .bed import (
    draw_grain_shapes,
    grain_states,
    mean_grain_volume_m3,
    preset_hash,
    random_quaternions,
    settle,
    spawn_grains,
)
from .particles import shape_library
from .world import anchor_friction, configure_engine

#: Envelope bins: radial band used for the slope fit, as fractions of the base radius.
FIT_BAND = (0.25, 0.85)
BATCH_SETTLE_S = 0.3
FINAL_SETTLE_S = 2.0
#: Grains that fell off the base (below its top by more than this) are no longer part of the pile.
FALLEN_BELOW_M = 0.02


@dataclass(frozen=True)
class ReposeResult:
    """A poured pile.

    Attributes:
        terrain: preset name.
        angle_deg: slope of the pile's upper envelope (degrees).
        fit_r2: coefficient of determination of the envelope's line fit.
        height_m: highest grain top above the base (the glued layer's mean top).
        apex_angle_deg: atan(height / R), the fixed-base method's own definition (one grain, the
            apex, sets it: coarser than the envelope fit).
        grains_on_base: grains resting on the base at the end.
        grains_poured: grains dropped in all.
        simulated_s: physics time of the pour.
    """

    terrain: str
    angle_deg: float
    fit_r2: float
    height_m: float
    apex_angle_deg: float
    grains_on_base: int
    grains_poured: int
    simulated_s: float


def envelope_angle_deg(
    xy_m: np.ndarray, tops_m: np.ndarray, base_radius_m: float, bins: int = 6, sectors: int = 8
) -> tuple[float, float]:
    """Slope of a pile's upper envelope, fitted as a cone.

    Args:
        xy_m: (N, 2) horizontal position of each grain relative to the pile's axis.
        tops_m: (N,) height of each grain's top above the base.
        base_radius_m: the base's radius R.
        bins: radial bins across the fit band.
        sectors: angular sectors; the envelope is the highest top in each (sector, bin) cell.

    Returns:
        (angle in degrees, r² of the line fit of height against radius over the envelope
        cells). Empty cells are skipped.
    """
    lo, hi = FIT_BAND[0] * base_radius_m, FIT_BAND[1] * base_radius_m
    radii = np.linalg.norm(xy_m, axis=1)
    sector = (np.arctan2(xy_m[:, 1], xy_m[:, 0]) + math.pi) / (2 * math.pi) * sectors
    sector = np.minimum(sector.astype(int), sectors - 1)
    edges = np.linspace(lo, hi, bins + 1)
    xs, ys = [], []
    for k in range(sectors):
        for a, b in zip(edges[:-1], edges[1:], strict=True):
            inside = (sector == k) & (radii >= a) & (radii < b)
            if inside.any():
                xs.append((a + b) / 2)
                ys.append(float(tops_m[inside].max()))
    if len(set(xs)) < 3:
        raise ValueError("too few grains in the fit band to measure a slope")
    x, y = np.array(xs), np.array(ys)
    slope, intercept = np.polyfit(x, y, 1)
    residual = y - (slope * x + intercept)
    total = float(((y - y.mean()) ** 2).sum())
    r2 = 1.0 - float((residual**2).sum()) / total if total > 0 else 0.0
    return math.degrees(math.atan(max(-slope, 0.0))), r2


def pour_pile(
    terrain: TerrainPreset,
    config: SimBackendConfig | None = None,
    base_radius_m: float = 0.2,
    seed: int = 0,
) -> ReposeResult:
    """Pour a fixed-base pile of ``terrain`` and measure its angle of repose.

    Args:
        terrain: the material (grain library, friction, density).
        config: engine settings; the scoops' defaults if None.
        base_radius_m: radius R of the round base (at least ~4 of the largest grains).
        seed: placement and orientation seed of the falling grains.

    Returns:
        The pile's angle and how it was reached.
    """
    config = config or SimBackendConfig()
    rng = np.random.default_rng(seed)
    shapes = shape_library(terrain.particle, int(preset_hash(terrain)[:8], 16))
    grading = terrain.particle.size_grading
    size = max(s.max_dimension_m for s in shapes)
    # Enough grains for a 55 degree cone on the base at a packing of 0.6, with a third to spare.
    cone_m3 = math.pi * base_radius_m**3 * math.tan(math.radians(55.0)) / 3
    n_total = int(1.33 * cone_m3 * 0.6 / mean_grain_volume_m3(shapes, grading))
    batch = max(4, int(round((base_radius_m / size) ** 2 / 2)))
    client = p.connect(p.DIRECT)
    try:
        configure_engine(config, client)
        disc = p.createCollisionShape(
            p.GEOM_CYLINDER, radius=base_radius_m, height=0.04, physicsClientId=client
        )
        base = p.createMultiBody(
            0.0,
            disc,
            basePosition=[0.0, 0.0, -0.02],
            physicsClientId=client,
        )
        # Bullet multiplies the two frictions: the grain carries sqrt(mu), so the base does too.
        p.changeDynamics(
            base, -1, lateralFriction=math.sqrt(terrain.particle.friction), physicsClientId=client
        )
        steps, layer_top = _glue_base_layer(
            shapes, size, base_radius_m, terrain, config, rng, client
        )
        bodies: list[int] = []
        steps_per_batch = int(round(BATCH_SETTLE_S / config.physics_step_s))
        while len(bodies) < n_total:
            n = min(batch, n_total - len(bodies))
            top = _pile_top(bodies, client)
            spread = min(base_radius_m / 4, 1.5 * size)
            xy = rng.uniform(-spread, spread, size=(n, 2))
            z = top + size + rng.uniform(0.0, size, size=n)
            positions = np.column_stack([xy, z])
            index = draw_grain_shapes(shapes, grading, n, rng)
            q = random_quaternions(n, rng)
            batch_bodies = spawn_grains(shapes, index, positions, q, terrain, client)
            anchor_friction(batch_bodies, config, client)
            bodies += batch_bodies
            for _ in range(steps_per_batch):
                p.stepSimulation(physicsClientId=client)
            steps += steps_per_batch
        steps += settle(bodies, config, 0.0, FINAL_SETTLE_S, client)
        positions, _ = grain_states(bodies, client)
    finally:
        p.disconnect(client)
    on_base = positions[:, 2] > -FALLEN_BELOW_M
    on_base &= np.linalg.norm(positions[:, :2], axis=1) < base_radius_m
    # A grain's top: its centre plus half its smallest extent is too low for a standing plate and
    # half its largest too high for a flat one; the centre plus a quarter of the largest size is
    # within a few millimetres for the presets and keeps every shape on one rule.
    tops = positions[on_base, 2] + size / 4 - layer_top
    angle, r2 = envelope_angle_deg(positions[on_base, :2], tops, base_radius_m)
    return ReposeResult(
        terrain=terrain.name,
        angle_deg=angle,
        fit_r2=r2,
        height_m=float(tops.max()),
        apex_angle_deg=math.degrees(math.atan(float(tops.max()) / base_radius_m)),
        grains_on_base=int(on_base.sum()),
        grains_poured=len(bodies),
        simulated_s=steps * config.physics_step_s,
    )


def _glue_base_layer(
    shapes: list,
    size: float,
    base_radius_m: float,
    terrain: TerrainPreset,
    config: SimBackendConfig,
    rng: np.random.Generator,
    client: int,
) -> tuple[int, float]:
    """Cover the base with one layer of the material's grains, settled and then fixed (mass 0).

    A flat base lets rounded grains roll away however high their friction: the test's base must
    be as rough as the pile, as a base with a glued layer of the material is in the laboratory.

    Returns:
        (physics steps taken, mean height of the layer's grain tops: the pile's base).
    """
    n_side = int(2 * base_radius_m / size)
    grid = (np.arange(n_side) + 0.5) * size - n_side * size / 2
    gx, gy = np.meshgrid(grid, grid, indexing="ij")
    xy = np.column_stack([gx.ravel(), gy.ravel()])
    xy = xy[np.linalg.norm(xy, axis=1) < base_radius_m - size / 2]
    positions = np.column_stack([xy, np.full(len(xy), size)])
    index = draw_grain_shapes(shapes, terrain.particle.size_grading, len(xy), rng)
    q = random_quaternions(len(xy), rng)
    layer = spawn_grains(shapes, index, positions, q, terrain, client)
    steps = int(round(BATCH_SETTLE_S / config.physics_step_s))
    for _ in range(steps):
        p.stepSimulation(physicsClientId=client)
    for body in layer:
        p.changeDynamics(body, -1, mass=0.0, physicsClientId=client)
        p.resetBaseVelocity(body, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], physicsClientId=client)
    layer_z, _ = grain_states(layer, client)
    kept = layer_z[:, 2] > 0.0
    return steps, float(layer_z[kept, 2].mean()) + size / 4 if kept.any() else 0.0


def _pile_top(bodies: list[int], client: int) -> float:
    if not bodies:
        return 0.0
    positions, _ = grain_states(bodies, client)
    near_axis = np.linalg.norm(positions[:, :2], axis=1) < 0.1
    return float(positions[near_axis, 2].max()) if near_axis.any() else 0.0


def main(argv: list[str] | None = None) -> None:
    """Print the angle of repose of each named preset."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("terrains", nargs="+", help="terrain preset names")
    parser.add_argument("--radius-m", type=float, default=0.2, help="radius of the base")
    parser.add_argument("--seeds", type=int, default=1, help="piles per preset")
    args = parser.parse_args(argv)
    for name in args.terrains:
        for seed in range(args.seeds):
            r = pour_pile(load_terrain(name), base_radius_m=args.radius_m, seed=seed)
            print(
                f"{r.terrain:10s} seed {seed}  angle {r.angle_deg:5.1f} deg  (r2 {r.fit_r2:.2f})  "
                f"apex {r.apex_angle_deg:5.1f} deg  height {r.height_m * 100:5.1f} cm  grains {r.grains_on_base}/{r.grains_poured}  "
                f"{r.simulated_s:.1f} s simulated",
                flush=True,
            )


if __name__ == "__main__":
    main()
