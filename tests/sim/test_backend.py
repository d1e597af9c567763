"""SimBackend behaviour on small beds: conformance per preset, a real scoop, P-stop, determinism."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest

from excavate.backends.base import ScoopSetup, UnreachablePoseError
from excavate.backends.sim.bed import grain_speeds, grain_states
from excavate.backends.sim.ur5e_model import SCOOP_LINK
from excavate.backends.sim.world import box_interior
from excavate.config.experiment import PStopLimits
from excavate.config.terrain import preset_names
from excavate.geometry import pose_from_xyz_rpy

from .paths import ATTACK_PITCH_RAD, pds_path, pds_region

SETTLED_SPEED_M_S = 0.05
#: RMS grain speed bound after a restore: kinetic energy per kg below 0.5 * 0.02^2 J.
SETTLED_RMS_SPEED_M_S = 0.02


def _setup(
    start_xy: tuple[float, float], trial: int = 0, seed: int = 1, drag_m: float = 0.1
) -> ScoopSetup:
    start = pose_from_xyz_rpy([start_xy[0], start_xy[1], 0.0], 0.0, ATTACK_PITCH_RAD, 0.0)
    return ScoopSetup(start, seed, trial, "test", pds_region(start_xy, drag_m=drag_m))


def _assert_grains_in_box(backend) -> None:
    positions, _ = grain_states(backend._grains, backend._client)
    x0, x1, y0, y1 = box_interior(backend.config)
    assert np.all(np.isfinite(positions))
    assert np.all((positions[:, 0] > x0) & (positions[:, 0] < x1))
    assert np.all((positions[:, 1] > y0) & (positions[:, 1] < y1))
    assert np.all(positions[:, 2] > backend._patch.floor_z - 0.005)


@pytest.mark.slow
@pytest.mark.parametrize("preset", preset_names())
def test_bed_settles_and_a_short_push_stays_finite(make_backend, preset):
    backend = make_backend(preset, PStopLimits(force_n=1000.0, torque_nm=200.0))
    region = pds_region((0.45, 0.0), drag_m=0.05)
    in_air = pose_from_xyz_rpy([0.45, 0.0, 0.2], 0.0, ATTACK_PITCH_RAD, 0.0)
    backend.prepare_scoop(ScoopSetup(in_air, 1, 0, "test", region))
    assert len(backend._grains) > 20
    assert backend._bed.max_speed_m_s < SETTLED_SPEED_M_S  # the poured bed settled
    speeds = grain_speeds(backend._grains, backend._client)  # and stays so when restored
    assert float(np.sqrt(np.mean(speeds**2))) < SETTLED_RMS_SPEED_M_S
    assert 0.2 < backend._bed.packing_fraction < 0.75
    obs = backend.prepare_scoop(_setup((0.45, 0.0), drag_m=0.05))
    assert np.allclose(obs.pose[:3, 3], [0.45, 0.0, 0.0], atol=0.01)  # resting on a grain
    for k, pose in enumerate(pds_path((0.45, 0.0), depth_m=0.04, drag_m=0.05)):
        backend.command(pose)
        assert np.all(np.isfinite(backend.read().wrench))
        if k == 300:
            break
    _assert_grains_in_box(backend)


@pytest.mark.slow
def test_pebble_scoop_holds_material(make_backend):
    backend = make_backend("pebbles", PStopLimits(force_n=1000.0, torque_nm=200.0))
    backend.prepare_scoop(_setup((0.44, 0.0), drag_m=0.08))
    for pose in pds_path((0.44, 0.0), depth_m=0.05, drag_m=0.08, lift_m=0.05):
        backend.command(pose)
    backend.halt()
    volumes = backend.measure_volume()
    assert volumes["held_bulk"] > 20.0
    assert volumes["heightmap"] > 20.0
    _assert_grains_in_box(backend)


@pytest.mark.parametrize("terrain", ["gravel", "rock_in_soil"])
def test_the_descent_stops_where_the_scoop_touches_the_bed(make_backend, terrain):
    # A start pose 3 cm below the surface, approached from 5 cm above the surface: the descent
    # meets the bed before it gets there.
    buried = _setup((0.40, 0.0))
    buried.start_pose[2, 3] = -0.03
    guarded, pressed = (
        make_backend(terrain, approach_height_m=0.08, approach_stop_force_n=stop)
        for stop in (5.0, None)
    )
    touched, pushed = (backend.prepare_scoop(buried) for backend in (guarded, pressed))
    # Guarded, it comes down through the air (not stopped by its own inertia at the start) onto
    # the surface's grains, which stand up to half a grain (2.5 cm) above the nominal surface at
    # z = 0, and starts under a light load.
    assert -0.01 < touched.pose[2, 3] < 0.03
    assert np.linalg.norm(guarded.raw_wrench[:3]) < 20.0
    # Without the guard it is pushed in towards the start pose, deeper and under a larger load.
    assert pushed.pose[2, 3] < touched.pose[2, 3] - 0.005
    assert np.linalg.norm(pressed.raw_wrench[:3]) > np.linalg.norm(guarded.raw_wrench[:3])


def test_a_guarded_descent_through_the_air_reaches_the_start_pose(make_backend):
    above = _setup((0.40, 0.0))
    above.start_pose[2, 3] = 0.06  # the bed's grains stand at most 2.5 cm above z = 0
    backend = make_backend("gravel", approach_height_m=0.08, approach_stop_force_n=5.0)
    assert backend.prepare_scoop(above).pose[2, 3] == pytest.approx(0.06, abs=0.001)


@pytest.mark.slow
def test_rigid_rock_trips_the_protective_stop(make_backend):
    backend = make_backend("rock_in_soil")
    backend.prepare_scoop(_setup((0.40, 0.0), drag_m=0.1))
    stopped_at = None
    for pose in pds_path((0.40, 0.0), depth_m=0.07, drag_m=0.1):
        backend.command(pose)
        if backend.read().pstop:
            stopped_at = backend.read()
            break
    assert stopped_at is not None, "pushing into the fixed rock never tripped the P-stop"
    frozen = stopped_at.pose.copy()
    backend.command(pose_from_xyz_rpy([0.6, 0.0, -0.07], 0.0, ATTACK_PITCH_RAD, 0.0))
    assert np.allclose(backend.read().pose[:3, 3], frozen[:3, 3], atol=2e-3)
    backend.halt()
    backend.withdraw(0.12)
    after = backend.read()
    assert not after.pstop
    assert after.pose[2, 3] == pytest.approx(frozen[2, 3] + 0.12, abs=0.01)
    assert np.allclose(after.pose[:3, :3], frozen[:3, :3], atol=0.02)
    assert set(backend.measure_volume()) == {"held_bulk", "heightmap"}


def _record(backend, setup: ScoopSetup, periods: int) -> tuple[np.ndarray, np.ndarray]:
    backend.prepare_scoop(setup)
    wrenches, poses = [], []
    for k, pose in enumerate(
        pds_path((setup.start_pose[0, 3], setup.start_pose[1, 3]), drag_m=0.05)
    ):
        if k == periods:
            break
        backend.command(pose)
        wrenches.append(backend.read().wrench)
        poses.append(backend.read().pose)
    return np.array(wrenches), np.array(poses)


@pytest.mark.slow
def test_same_setup_gives_identical_results_whatever_ran_before(make_backend):
    backend = make_backend(
        "pebbles", PStopLimits(force_n=1000.0, torque_nm=200.0), wrench_noise_force_n=0.5
    )
    setup = _setup((0.45, 0.0), drag_m=0.05)
    first = _record(backend, setup, 500)
    _record(backend, _setup((0.47, 0.02), trial=1, seed=7, drag_m=0.05), 300)
    again = _record(backend, setup, 500)
    assert np.abs(first[0]).max() > 1.0  # the push met the bed
    assert np.array_equal(first[0], again[0])
    assert np.array_equal(first[1], again[1])


@pytest.mark.slow
def test_unreachable_pose_raises(make_backend):
    backend = make_backend("pebbles")
    backend.prepare_scoop(_setup((0.45, 0.0), drag_m=0.05))
    with pytest.raises(UnreachablePoseError):
        backend.command(pose_from_xyz_rpy([1.5, 0.0, 0.0], 0.0, ATTACK_PITCH_RAD, 0.0))
    with pytest.raises(UnreachablePoseError):
        backend.prepare_scoop(
            ScoopSetup(
                pose_from_xyz_rpy([1.5, 0.0, 0.0], 0.0, 1.0, 0.0), 1, 0, "t", (0.45, 0.5, 0.0, 0.0)
            )
        )


def test_wrench_reads_a_known_force_on_the_scoop(make_backend):
    """In free air the reading is zero; an external force on the scoop reads back exactly."""
    backend = make_backend("pebbles")
    start = pose_from_xyz_rpy([0.5, 0.0, 0.15], 0.0, math.radians(20.0), 0.0)
    backend.prepare_scoop(ScoopSetup(start, 1, 0, "t", (0.5, 0.5, 0.0, 0.0)))
    for _ in range(25):  # 50 ms: the band-limited reading (20 Hz) settles after the approach stops
        backend.command(start)
    assert np.abs(backend.read().wrench).max() < 0.2  # solver residual of the held arm
    force = np.array([12.0, -5.0, 20.0])
    tip = backend.read().pose
    point = tip[:3, 3] + tip[:3, :3] @ np.array([-0.03, 0.01, 0.0])
    for _ in range(50):
        p.applyExternalForce(
            backend._arm,
            SCOOP_LINK,
            force.tolist(),
            point.tolist(),
            p.WORLD_FRAME,
            physicsClientId=backend._client,
        )
        backend.command(start)
    wrench = backend.read().wrench
    assert np.allclose(wrench[:3], force, atol=0.3)
    assert np.allclose(wrench[3:], np.cross(point - backend.read().pose[:3, 3], force), atol=0.02)
