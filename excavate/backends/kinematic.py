"""The kinematic rehearsal backend: the tip follows every command exactly, with no load.

It exercises everything but the physics (planning, the control loop, records, resume, reports)
in a fraction of a second per scoop. No terrain: the wrench is zero, no protective stop happens
and no volume is measured (``measure_volume`` returns ``{}``).
"""

from __future__ import annotations

import numpy as np

from excavate.backends.base import Backend, Observation, ScoopSetup


class KinematicBackend(Backend):
    """A perfect position-controlled tip in empty space."""

    def __init__(self) -> None:
        self._pose = np.eye(4)
        self._t_s = 0.0
        self._zero = np.zeros(6)

    def connect(self) -> None:
        """Nothing to open."""

    def disconnect(self) -> None:
        """Nothing to close."""

    def prepare_scoop(self, setup: ScoopSetup) -> Observation:
        """Put the tip at the start pose, at time 0."""
        self._pose = np.array(setup.start_pose, dtype=float)
        self._t_s = 0.0
        return self.read()

    def read(self) -> Observation:
        """The commanded pose, a zero wrench, never a P-stop."""
        return Observation(self._t_s, self._pose, self._zero, False)

    def command(self, pose: np.ndarray) -> None:
        """Go exactly to ``pose`` in one period."""
        self._pose = np.array(pose, dtype=float)
        self._t_s += self.control_period_s

    def halt(self) -> None:
        """Nothing moves between commands."""

    def withdraw(self, lift_m: float) -> None:
        """Raise the tip by ``lift_m``."""
        self._pose = self._pose.copy()
        self._pose[2, 3] += lift_m

    def measure_volume(self) -> dict[str, float | None]:
        """No terrain, no volume."""
        return {}
