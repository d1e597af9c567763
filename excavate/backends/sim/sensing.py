"""The wrist F/T reading: the environment's wrench on the scoop, world frame, about the tip.

The scoop hangs on the flange by a fixed joint with PyBullet's joint force/torque sensor enabled.
That sensor reports the constraint wrench the flange exerts on the scoop (force, and moment about
the scoop's centre of mass, in the scoop frame) as the solver applied it, so every contact on the
scoop (normal and friction, on any of its boxes) is in it. The environment's wrench follows from
the scoop's equilibrium, with its weight removed from the known mass and centre of mass, as a UR
does with the payload setting:

    F_env = -F_flange - m g,        M_env(tip) = -M_flange(com) + (c - tip) x F_env.

The scoop's inertial force (m a, about 0.5 N at 1 m/s^2) stays in the reading, as on a real wrist
sensor. (Summing ``getContactPoints`` forces instead is unreliable: PyBullet reports a contact's
friction in its internal manifold's orientation, whose sign the caller cannot know.)

Zeroing (``zeroFtSensor``): the real arm zeroes its sensor in free air before touching the bed,
where this gravity-compensated reading is exactly zero, so zeroing subtracts nothing. (Zeroing at
the start pose instead would bake the start contact with the surface grains into every reading.)

Bandwidth (``SENSOR_BANDWIDTH_HZ``, always on): the reading the controller gets passes a
first-order low-pass at 20 Hz, as a real wrist F/T reading is band-limited (the sensor, its
anti-aliasing and the controller's own filtering; the UR does not expose the raw strain-gauge
signal). Without it, the admittance controller (virtual mass M = I, 500 Hz) and the simulated arm
on near-rigid grains form a loop that rings at the 250 Hz Nyquist rate: the force flipped sign
every period with an amplitude as large as the load itself (RMS 30-48 N of period-2 content on
mean loads of 20-40 N, docs/fidelity.md), which tripped P-stops on loads whose 20 ms mean was 30-45
N and opened RAIC's load gates every other period. With the band limit the ringing is gone (RMS
< 2 N) and the loads are unchanged below a few Hz; the 0.5-2 Hz primitive loads and a jam's ~0.1 s
rise pass. The P-stop emulation (``backend.py``) checks the simulator's own wrench, which is now
smooth because the loop no longer rings.

On top: optional Gaussian white noise from the scoop's seed and an optional further first-order
low-pass (``wrench_filter_cutoff_hz``).
"""

from __future__ import annotations

import math

import numpy as np
import pybullet as p

from excavate.backends.sim.world import GRAVITY_M_S2

GRAVITY = np.array([0.0, 0.0, -GRAVITY_M_S2])
#: Band limit of the simulated wrist F/T reading (first-order low-pass), always applied.
SENSOR_BANDWIDTH_HZ = 20.0


def tool_wrench(
    client: int,
    arm: int,
    joint: int,
    mass_kg: float,
    R: np.ndarray,
    tip: np.ndarray,
    com: np.ndarray,
) -> np.ndarray:
    """The environment's wrench on the tool from the tool joint's force/torque sensor.

    Args:
        client: PyBullet physics client id.
        arm: body id of the arm.
        joint: index of the fixed joint carrying the scoop (its sensor must be enabled).
        mass_kg: the scoop's mass.
        R: 3x3 world orientation of the scoop link frame.
        tip: (3,) world position of the tip.
        com: (3,) world position of the scoop's centre of mass.

    Returns:
        ndarray(6) [fx, fy, fz, tx, ty, tz], world frame, about the tip (N, Nm).
    """
    reaction = p.getJointState(arm, joint, physicsClientId=client)[2]
    force_flange = R @ np.asarray(reaction[:3])
    moment_flange = R @ np.asarray(reaction[3:])
    wrench = np.empty(6)
    wrench[:3] = -force_flange - mass_kg * GRAVITY
    wrench[3:] = -moment_flange + np.cross(com - tip, wrench[:3])
    return wrench


def _alpha(cutoff_hz: float | None, period_s: float) -> float:
    return 1.0 if cutoff_hz is None else 1.0 - math.exp(-2.0 * math.pi * cutoff_hz * period_s)


class WrenchSensor:
    """The sensor's band limit, then noise and the optional low-pass, on top of the tool wrench.

    Args:
        noise_force_n: std of the white noise on each force axis.
        noise_torque_nm: std of the white noise on each torque axis.
        cutoff_hz: first-order low-pass cut-off, or ``None`` for none.
        period_s: sample period (the control period).
        seed: seed of the noise generator (the scoop's seed).
    """

    def __init__(
        self,
        noise_force_n: float,
        noise_torque_nm: float,
        cutoff_hz: float | None,
        period_s: float,
        seed: int,
    ) -> None:
        self._std = np.array([noise_force_n] * 3 + [noise_torque_nm] * 3)
        self._alpha = _alpha(cutoff_hz, period_s)
        self._band_alpha = _alpha(SENSOR_BANDWIDTH_HZ, period_s)
        self._rng = np.random.default_rng(seed)
        self._band: np.ndarray | None = None
        self._filtered: np.ndarray | None = None

    def read(self, raw: np.ndarray) -> np.ndarray:
        """One reading from one raw tool wrench.

        Args:
            raw: ndarray(6) wrench from :func:`tool_wrench`.

        Returns:
            ndarray(6) noisy, filtered reading.
        """
        if self._band is None:
            self._band = np.array(raw, dtype=float)
        else:
            self._band = self._band + self._band_alpha * (raw - self._band)
        sample = self._band
        if self._std.any():
            sample = sample + self._rng.normal(size=6) * self._std
        if self._filtered is None:
            self._filtered = sample
        else:
            self._filtered = self._filtered + self._alpha * (sample - self._filtered)
        return self._filtered.copy()
