"""Shared fixtures of the trajectory tests."""

from __future__ import annotations

import pytest

from excavate.config.experiment import PrimitivesConfig, ScoopConfig


@pytest.fixture
def paper_scoop() -> ScoopConfig:
    """The paper's scoop (depth 0.07 m, drag 0.25 m, attack 5 pi/6) with a non-trivial heading."""
    return ScoopConfig(heading_rad=0.3, surface_z_m=0.05)


@pytest.fixture
def no_primitives() -> PrimitivesConfig:
    """All primitives off: plain PDS."""
    return PrimitivesConfig()
