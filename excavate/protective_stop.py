"""The UR5e's protective stop as excavate emulates it (``docs/simulator.md``, "Protective stop").

The real safety system's force limit keeps each joint's torque within a window computed for the
limit (whether it also reads the wrist's force/torque sensor is not published). The e-Series
manuals give that limit a tolerance of 25 N and no detection time; the CB3 UR5's manual gives a
worst-case detection time of 250 ms (its table of limiting safety functions). The joints carry
the tool's load through their strain-wave gears, whose deflection the simulator lets follow the
load through a first-order lag (``backends/sim/compliance.py``). So the emulated stop can read the
tool's wrench through such a lag (``pstop_load_time_constant_s``; 0 reads the wrench of the
instant), and it trips once that estimate has been beyond a limit for longer than the debounce.

:class:`ProtectiveStop` follows the load one period at a time (the simulator's control loop; the
ur5e backend's software stop uses its :func:`lag_step`); :func:`load_estimates`,
:func:`over_limit` and :func:`first_trip` compute the same estimate (to rounding: about 1e-13 N)
and trip for a whole recorded series at once (``backends/ur5e/stop_timing.py`` fits the time
constant to a real arm's stops with them). Both use :func:`lag_blend` and
:func:`debounce_periods`, so the two cannot drift apart.
"""

from __future__ import annotations

import math

import numpy as np

from excavate.config.experiment import PStopLimits


def lag_blend(load_time_constant_s: float, period_s: float) -> float:
    """The share of the gap to the wrench that the estimate closes in one period.

    The exact discretisation of ``tau d(estimate)/dt = wrench - estimate`` for a wrench held over
    a period.

    Args:
        load_time_constant_s: the lag's time constant tau, s (0: the wrench itself).
        period_s: the update period, s.

    Returns:
        ``1 - exp(-period / tau)``, or 1 for tau = 0.
    """
    if load_time_constant_s == 0:
        return 1.0
    return 1.0 - math.exp(-period_s / load_time_constant_s)


def debounce_periods(debounce_s: float, period_s: float) -> int:
    """How many periods beyond a limit the stop lets pass; the next one trips it.

    Args:
        debounce_s: the debounce, s.
        period_s: the update period, s.

    Returns:
        ``ceil(debounce / period)`` (a debounce of 10 ms at 2 ms: 5 periods pass, the sixth trips).
    """
    return int(math.ceil(debounce_s / period_s - 1e-9))


def lag_step(estimate: np.ndarray, wrench: np.ndarray, blend: float) -> np.ndarray:
    """One update of the load estimate.

    Args:
        estimate: the estimate before the update.
        wrench: the new wrench.
        blend: :func:`lag_blend` for the time since the last update.

    Returns:
        The new estimate; with a blend of 1 exactly (a copy of) the wrench.
    """
    if blend == 1.0:
        return np.array(wrench, dtype=float)  # exactly the wrench (no lag)
    return estimate + blend * (wrench - estimate)


def load_estimates(
    wrenches: np.ndarray, load_time_constant_s: float, period_s: float
) -> np.ndarray:
    """The load estimate after each period of a series, from rest (as :class:`ProtectiveStop`).

    Args:
        wrenches: one wrench [fx, fy, fz, tx, ty, tz] a period, shape (n, 6).
        load_time_constant_s: the lag's time constant, s.
        period_s: the period of the series, s.

    Returns:
        The estimates, shape (n, 6): what :attr:`ProtectiveStop.estimate` reads after each update.
    """
    from scipy.signal import lfilter  # only the recorded-series tools need it

    wrenches = np.asarray(wrenches, dtype=float)
    blend = lag_blend(load_time_constant_s, period_s)
    if blend == 1.0:
        return wrenches.copy()
    return lfilter([blend], [1.0, blend - 1.0], wrenches, axis=0)


def over_limit(
    estimates: np.ndarray, force_limit_n: float, torque_limit_nm: float | None = None
) -> np.ndarray:
    """Whether each estimate's force (or torque) norm is beyond its limit.

    Args:
        estimates: load estimates, shape (n, 6).
        force_limit_n: the force norm that trips the stop, N.
        torque_limit_nm: the torque norm that trips it, Nm; None judges the force alone (the
            UR's own safety system has no tool-torque limit).

    Returns:
        A boolean array of shape (n,).
    """
    estimates = np.asarray(estimates, dtype=float)
    over = np.linalg.norm(estimates[:, :3], axis=1) > float(force_limit_n)
    if torque_limit_nm is not None:
        over |= np.linalg.norm(estimates[:, 3:], axis=1) > float(torque_limit_nm)
    return over


def first_trip(over: np.ndarray, debounce: int) -> int | None:
    """The first period at which an armed stop trips, given when its estimate is over a limit.

    Args:
        over: whether the estimate is beyond a limit in each period since the stop was armed
            (or last cleared), shape (n,).
        debounce: periods beyond a limit that pass (:func:`debounce_periods`).

    Returns:
        The index of the period that trips the stop (the first that ends a run of
        ``debounce + 1`` periods over the limit), or None if none does.
    """
    over = np.asarray(over, dtype=bool)
    run = debounce + 1
    if len(over) < run:
        return None
    # counts[i] = periods over the limit among i - run + 1 .. i
    counts = np.convolve(over.astype(np.int32), np.ones(run, dtype=np.int32), mode="valid")
    hits = np.flatnonzero(counts == run)
    return int(hits[0]) + run - 1 if len(hits) else None


class ProtectiveStop:
    """The safety system's load estimate and its trip.

    Args:
        limits: the force and torque norms that trip the stop.
        load_time_constant_s: time constant of the first-order lag through which the estimate
            follows the tool's wrench; 0 follows it at once.
        debounce_s: the estimate must exceed a limit for longer than this before the stop trips.
        period_s: the update period (the control loop's 0.002 s).

    Raises:
        ValueError: a negative time constant or debounce, or a period that is not positive.

    Attributes:
        estimate: the load estimate [fx, fy, fz, tx, ty, tz] after the last update.
        tripped: whether the stop has tripped since the last :meth:`reset` or :meth:`clear`.
    """

    def __init__(
        self,
        limits: PStopLimits,
        load_time_constant_s: float,
        debounce_s: float,
        period_s: float,
    ) -> None:
        if load_time_constant_s < 0 or debounce_s < 0 or period_s <= 0:
            raise ValueError("the time constant and debounce must be >= 0 and the period > 0")
        self._force_n = float(limits.force_n)
        self._torque_nm = float(limits.torque_nm)
        self._blend = lag_blend(load_time_constant_s, period_s)
        self._debounce_periods = debounce_periods(debounce_s, period_s)
        self._over_limit_periods = 0
        self.estimate = np.zeros(6)
        self.tripped = False

    def reset(self) -> None:
        """No load estimate and no stop: a new scoop's arm at rest."""
        self.estimate = np.zeros(6)
        self.clear()

    def clear(self) -> None:
        """Unlock a stop (as the operator does); the load estimate carries on."""
        self._over_limit_periods = 0
        self.tripped = False

    def update(self, wrench: np.ndarray, check: bool) -> bool:
        """Follow one period's wrench and, if ``check``, test the limits.

        Args:
            wrench: the environment's wrench on the tool this period (world frame, about the tip).
            check: whether the stop is armed (it is not while the arm is placed or withdrawn).

        Returns:
            Whether the stop has tripped (it stays tripped until :meth:`clear`).
        """
        self.estimate = lag_step(self.estimate, np.asarray(wrench, dtype=float), self._blend)
        if check and not self.tripped:
            est = self.estimate
            over = (
                math.sqrt(est[0] * est[0] + est[1] * est[1] + est[2] * est[2]) > self._force_n
                or math.sqrt(est[3] * est[3] + est[4] * est[4] + est[5] * est[5]) > self._torque_nm
            )
            self._over_limit_periods = self._over_limit_periods + 1 if over else 0
            self.tripped = self._over_limit_periods > self._debounce_periods
        return self.tripped
