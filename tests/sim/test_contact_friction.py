"""Sliding friction in the configured engine is Coulomb's: it opposes the sliding velocity with
magnitude mu N, whatever the direction of sliding.

The primitives rest on this: a swivel or twist adds a sideways slip to the drag, and with
isotropic friction the share of mu N that resists the drag falls as v_drag / |v|. A pyramid
(box) friction law, one clamp per fixed tangent axis, would keep resisting the drag with the
full mu N and add up to sqrt(2) mu N on a diagonal; Bullet uses it for multibody contacts when
cone friction is off (docs/fidelity.md, session 6).

Static friction holds: with the friction anchors (``world.anchor_friction``) a restored bed at rest
stays put, where without them the solver's residue integrates into a creep of about 1 mm/s
(docs/simulator.md).
"""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest

from excavate.backends.base import ScoopSetup
from excavate.backends.sim.bed import set_grain_dynamics
from excavate.backends.sim.world import GRAVITY_M_S2, anchor_friction, configure_engine
from excavate.config.experiment import PrimitivesConfig, ScoopConfig
from excavate.config.loader import load_terrain
from excavate.config.sim import SimBackendConfig
from excavate.trajectory import plan_scoop

SLIDE_STEPS = 25


def _slide_deceleration(
    velocity_xy: tuple[float, float], maximal: bool, anchors: bool
) -> np.ndarray:
    """Deceleration (x, y) of a gravel block sliding on a gravel slab after SLIDE_STEPS steps."""
    config = SimBackendConfig(friction_anchors=anchors)
    gravel = load_terrain("gravel")
    client = p.connect(p.DIRECT)
    try:
        configure_engine(config, client)
        slab = p.createMultiBody(
            0.0,
            p.createCollisionShape(p.GEOM_BOX, halfExtents=[2, 2, 0.05], physicsClientId=client),
            basePosition=[0, 0, -0.05],
            useMaximalCoordinates=True,
            physicsClientId=client,
        )
        block = p.createMultiBody(
            0.1,
            p.createCollisionShape(
                p.GEOM_BOX, halfExtents=[0.02, 0.015, 0.01], physicsClientId=client
            ),
            basePosition=[0, 0, 0.01],
            useMaximalCoordinates=maximal,
            physicsClientId=client,
        )
        for body in (slab, block):
            set_grain_dynamics(body, gravel, client)
        anchor_friction([slab, block], config, client)
        for _ in range(50):
            p.stepSimulation(physicsClientId=client)
        v0 = np.array([*velocity_xy, 0.0])
        p.resetBaseVelocity(block, v0.tolist(), [0, 0, 0], physicsClientId=client)
        for _ in range(SLIDE_STEPS):
            p.stepSimulation(physicsClientId=client)
        v = np.array(p.getBaseVelocity(block, physicsClientId=client)[0])
        return (v - v0)[:2] / (SLIDE_STEPS * config.physics_step_s)
    finally:
        p.disconnect(client)


@pytest.mark.parametrize("anchors", [True, False], ids=["anchored", "unanchored"])
@pytest.mark.parametrize("maximal", [True, False], ids=["rigid_body", "multibody"])
@pytest.mark.parametrize("velocity_xy", [(1.0, 0.0), (0.7, 0.7), (1.0, 0.3), (0.3, 1.0)])
def test_sliding_friction_opposes_the_slip_with_mu_times_the_weight(velocity_xy, maximal, anchors):
    mu = load_terrain("gravel").particle.friction
    decel = _slide_deceleration(velocity_xy, maximal, anchors)
    slip = np.array(velocity_xy) / np.hypot(*velocity_xy)
    assert np.linalg.norm(decel) == pytest.approx(mu * GRAVITY_M_S2, rel=0.05)
    # Bullet's multibody cone is approximate: up to 8 degrees off the slip (a pyramid would be
    # 28 degrees off at (1, 0.3) and give sqrt(2) mu g at (0.7, 0.7)).
    angle = np.degrees(np.arccos(-decel @ slip / np.linalg.norm(decel)))
    assert angle < (2.0 if maximal else 10.0)


def test_friction_anchors_keep_a_restored_bed_at_rest(make_backend):
    scoop = ScoopConfig(start_points_m=[(0.42, 0.0)], depth_m=0.03, drag_length_m=0.03)
    plan = plan_scoop(scoop, PrimitivesConfig(), scoop.start_points_m[0])
    setup = ScoopSetup(plan.poses[0], 0, 0, "rest", plan.region_xy_m())
    creep_mm = {}
    for anchors in (False, True):
        backend = make_backend("gravel", friction_anchors=anchors)
        creep_mm[anchors] = backend.rest_drift(setup, 1.0)["median_mm"]
    # Measured on this bed: 1.3 mm in 1 s without the anchors, 0.12 mm with them.
    assert creep_mm[True] < 0.4
    assert creep_mm[True] < creep_mm[False] / 3
