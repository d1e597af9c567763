"""The narrow interface every backend (simulator, UR5e) implements for the one control loop.

The control loop (``excavate.control.loop``) only ever talks to a :class:`Backend`. It never
imports PyBullet or ur-rtde; :func:`excavate.backends.make_backend` imports them lazily.

A backend is used as a context manager (``with make_backend(cfg) as robot:``): ``connect`` on
entry, ``disconnect`` in a ``finally`` on exit, so a real arm is always stopped.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any

import numpy as np

#: A guarded descent (``approach_stop_force_n``, both backends) stops once the tool's force has
#: read at least its threshold in this many readings in a row, one per control period: a single
#: reading, noise or the scoop's own inertia as the descent starts (about 27 N in the simulator),
#: does not stop it.
GUARD_CONTACT_READINGS = 3


class BackendError(RuntimeError):
    """A backend could not do what was asked (lost connection, simulator divergence, ...)."""


class ConnectionLostError(BackendError):
    """The link to the robot is gone. The scoop is recorded as failed and the run stops: no
    further scoop may start until an operator has looked at the arm."""


class UnreachablePoseError(BackendError):
    """A commanded tip pose has no inverse-kinematics solution within the joint limits.

    The control loop records the scoop as failed with this message; it never clamps silently.
    """


class SafetyViolationError(BackendError):
    """A commanded pose violated the workspace, speed or step limits; it was not sent."""


@dataclass
class Observation:
    """What the loop reads once per control period.

    Attributes:
        t_s: backend time of the reading (simulated time, or controller timestamp), seconds.
        pose: 4x4 measured tip (TCP) pose in the world frame.
        wrench: ndarray(6) [fx, fy, fz, tx, ty, tz]: the wrench the environment exerts on the
            tool, world frame, about the tip (N, Nm), as a wrist F/T sensor reports it after the
            backend's documented filtering.
        pstop: True once the backend (the robot's safety system, or the simulator's emulation of
            it) is in a protective stop.
    """

    t_s: float
    pose: np.ndarray
    wrench: np.ndarray
    pstop: bool = False


@dataclass
class ScoopSetup:
    """Everything a backend needs to prepare one scoop.

    Attributes:
        start_pose: 4x4 planned tip pose at t = 0 (on the terrain surface, at the attack pitch).
        seed: the scoop's own seed (bed variant, sensor noise, start jitter already applied).
        trial: trial index within its condition.
        condition: condition name (for logs only; backends must not special-case it).
        region_xy_m: (x_min, x_max, y_min, y_max) of the planned tip path, for backends that
            limit the simulated bed or the camera's height map to what the scoop can disturb.
        extra: backend-specific settings that are not physics (e.g. a GUI flag).
    """

    start_pose: np.ndarray
    seed: int
    trial: int
    condition: str
    region_xy_m: tuple[float, float, float, float]
    extra: dict[str, Any] = field(default_factory=dict)


class Backend(ABC):
    """One robot (simulated or real) that tracks commanded tip poses at the control rate."""

    #: The control period the loop runs at; the UR5e's 500 Hz.
    control_period_s: float = 0.002

    @abstractmethod
    def connect(self) -> None:
        """Open the simulator or the connection to the arm."""

    @abstractmethod
    def disconnect(self) -> None:
        """Stop the arm (hardware) and release everything. Must be safe to call twice."""

    @abstractmethod
    def prepare_scoop(self, setup: ScoopSetup) -> Observation:
        """Make the next scoop ready: restore the bed or recover, move to the approach pose
        (the hardware zeroes its F/T sensor there, in the air), lower the tip onto
        ``setup.start_pose`` (or, with a guarded descent, until it touches). Returns the first
        reading."""

    @abstractmethod
    def read(self) -> Observation:
        """The latest measured pose, wrench and protective-stop state."""

    @abstractmethod
    def command(self, pose: np.ndarray) -> None:
        """Send one tip pose target and return at the start of the next control period.

        The simulator advances a whole number of physics steps; hardware waits for the period.

        Raises:
            UnreachablePoseError: no IK solution within the joint limits.
            SafetyViolationError: the pose failed a safety check and was not sent (hardware).
            BackendError: lost connection, divergence.
        """

    @abstractmethod
    def halt(self) -> None:
        """Stop commanding motion now (after a P-stop, at the end of a scoop, on error)."""

    @abstractmethod
    def withdraw(self, lift_m: float) -> None:
        """Withdraw the tip vertically by ``lift_m`` after a P-stop, as an operator would,
        keeping its orientation, so that what the scoop holds can be measured."""

    @abstractmethod
    def measure_volume(self) -> dict[str, float | None]:
        """Volumes of this scoop in cm^3, keyed by method, e.g. ``{"held_bulk": 84.0,
        "heightmap": 91.2}`` in simulation or ``{"operator": 80.0, "camera_heightmap": None}``
        on hardware. Each key names how the figure was measured."""

    def __enter__(self) -> Backend:
        self.connect()
        return self

    def __exit__(self, *exc: object) -> None:
        self.disconnect()
