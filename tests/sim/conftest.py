"""Shared fixtures of the simulator tests: small beds in a session-wide bed cache."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from excavate.backends.sim.backend import SimBackend
from excavate.config.experiment import PStopLimits
from excavate.config.loader import load_terrain
from excavate.config.sim import SimBackendConfig

#: Small, quick beds: a narrow margin around the tip path and a shallow fill.
TEST_CONFIG = SimBackendConfig(
    bed_margin_m=0.05, bed_variants=2, settle_max_s=2.5, prepare_hold_s=0.02
)
TEST_FILL_M = 0.10


@pytest.fixture(scope="session")
def bed_cache(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One bed cache for the whole session, so each small bed is poured once."""
    return tmp_path_factory.mktemp("sim-cache")


@pytest.fixture
def make_backend(bed_cache: Path) -> Iterator[Callable[..., SimBackend]]:
    """Factory of connected backends on a preset with a shallow bed; disconnects them afterwards."""
    made: list[SimBackend] = []

    def make(preset: str, limits: PStopLimits | None = None, **config: object) -> SimBackend:
        terrain = load_terrain(preset, {"bed": {"fill_height_m": TEST_FILL_M}})
        backend = SimBackend(
            TEST_CONFIG.model_copy(update=config), terrain, limits or PStopLimits(), 0.0, bed_cache
        )
        backend.connect()
        made.append(backend)
        return backend

    yield make
    for backend in made:
        backend.disconnect()
