"""Backends behind one interface; :func:`make_backend` imports each lazily, so PyBullet is not
needed to drive the arm and ur-rtde is not needed to simulate."""

from __future__ import annotations

from pathlib import Path

from excavate.backends.base import Backend
from excavate.config.experiment import PStopLimits
from excavate.config.kinematic import KinematicBackendConfig
from excavate.config.sim import SimBackendConfig
from excavate.config.terrain import TerrainPreset
from excavate.config.ur5e import UR5eBackendConfig


def make_backend(
    config: SimBackendConfig | UR5eBackendConfig | KinematicBackendConfig,
    terrain: TerrainPreset,
    limits: PStopLimits,
    surface_z_m: float,
    cache_dir: Path,
) -> Backend:
    """The backend named by ``config.type``, not yet connected (use it as a context manager).

    Args:
        config: the experiment's ``backend`` section.
        terrain: the resolved terrain preset (simulator only).
        limits: protective-stop loads.
        surface_z_m: world height of the terrain surface.
        cache_dir: where the simulator caches settled beds.
    """
    if isinstance(config, SimBackendConfig):
        from excavate.backends.sim.backend import SimBackend

        return SimBackend(config, terrain, limits, surface_z_m, cache_dir)
    if isinstance(config, UR5eBackendConfig):
        try:
            from excavate.backends.ur5e.backend import UR5eBackend
        except ImportError as exc:  # ur_rtde missing from this install
            raise NotImplementedError(f"the ur5e backend is not available: {exc}") from None
        return UR5eBackend(config, limits)
    if isinstance(config, KinematicBackendConfig):
        from excavate.backends.kinematic import KinematicBackend

        return KinematicBackend()
    raise ValueError(f"unknown backend type {config.type!r}")
