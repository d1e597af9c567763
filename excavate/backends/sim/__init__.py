"""The PyBullet particle-bed simulator backend (``docs/simulator.md``)."""

from excavate.backends.sim.backend import SimBackend

__all__ = ["SimBackend"]
