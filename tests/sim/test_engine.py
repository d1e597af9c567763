"""The engine's settings: which of them the scoops set and which the poured beds keep."""

from __future__ import annotations

from pathlib import Path

import pytest

from excavate.backends.sim import bed as bed_module
from excavate.backends.sim import world
from excavate.backends.sim.bed import _cache_path, pour_bed
from excavate.backends.sim.world import patch_for_region
from excavate.config.loader import load_terrain
from excavate.config.sim import PYBULLET_WARM_STARTING_FACTOR, SimBackendConfig


class _PourConfiguredError(Exception):
    """Raised by the stand-in ``configure_engine`` once it has seen the pour's settings."""


def test_a_bed_is_poured_at_pybullets_warm_starting_whatever_the_scoops_setting(monkeypatch):
    seen: list[float] = []

    def configure(config: SimBackendConfig, client: int) -> None:
        seen.append(config.warm_starting_factor)
        raise _PourConfiguredError

    monkeypatch.setattr(bed_module, "configure_engine", configure)
    config = SimBackendConfig(warm_starting_factor=1.0)
    patch = patch_for_region((0.40, 0.50, -0.05, 0.05), config, 0.0, 0.1)
    with pytest.raises(_PourConfiguredError):
        pour_bed(load_terrain("gravel"), 0, patch, config)
    assert seen == [PYBULLET_WARM_STARTING_FACTOR]


def test_the_bed_cache_is_shared_across_warm_starting_but_not_across_iterations(tmp_path: Path):
    gravel = load_terrain("gravel")
    config = SimBackendConfig()
    patch = patch_for_region((0.40, 0.50, -0.05, 0.05), config, 0.0, 0.1)

    def path(**update: object) -> Path:
        return _cache_path(gravel, 0, patch, config.model_copy(update=update), tmp_path)

    assert path(warm_starting_factor=1.0) == path()
    assert path(solver_iterations=50) != path()


def test_scoops_at_more_iterations_restore_the_beds_poured_at_bed_solver_iterations(
    monkeypatch, tmp_path: Path
):
    gravel = load_terrain("gravel")
    poured_at: list[int] = []

    def pour(terrain, variant, patch, config):
        poured_at.append(config.solver_iterations)
        raise _PourConfiguredError

    monkeypatch.setattr(bed_module, "pour_bed", pour)
    scoops = SimBackendConfig(solver_iterations=100, bed_solver_iterations=50)
    patch = patch_for_region((0.40, 0.50, -0.05, 0.05), scoops, 0.0, 0.1)
    with pytest.raises(_PourConfiguredError):
        bed_module.load_or_pour_bed(gravel, 0, patch, scoops, tmp_path)
    assert poured_at == [50]
    pouring = bed_module.pouring_engine(scoops)
    assert _cache_path(gravel, 0, patch, pouring, tmp_path) == _cache_path(
        gravel, 0, patch, SimBackendConfig(solver_iterations=50), tmp_path
    )
    assert bed_module.pouring_engine(SimBackendConfig(solver_iterations=50)).solver_iterations == 50


def test_warm_starting_is_a_share_of_the_last_impulse():
    for bad in (0.0, 1.2):
        with pytest.raises(ValueError, match="warm_starting_factor"):
            SimBackendConfig(warm_starting_factor=bad)


@pytest.mark.parametrize(
    ("preset", "factor", "expected"),
    [("tuned", 1.0, 1.0), ("tuned", 0.5, 0.5), ("pybullet_defaults", 1.0, 0.1)],
)
def test_the_engine_sets_the_scoops_warm_starting(monkeypatch, preset, factor, expected):
    sent: dict[str, object] = {}
    monkeypatch.setattr(world.p, "setGravity", lambda *args, **kwargs: None)
    monkeypatch.setattr(world.p, "setPhysicsEngineParameter", lambda **kwargs: sent.update(kwargs))
    config = SimBackendConfig(engine_preset=preset, warm_starting_factor=factor)
    world.configure_engine(config, client=0)
    assert sent["warmStartingFactor"] == expected
    assert sent["fixedTimeStep"] == config.physics_step_s
