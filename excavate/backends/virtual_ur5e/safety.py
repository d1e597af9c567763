"""Protective-stop logic of the virtual UR5e: force/torque limits and the unlock delay.

Bit and mode numbers follow the RTDE guide: safety_status_bits bit 0 NORMAL, bit 2
PROTECTIVE_STOPPED; safety_mode 1 NORMAL, 3 PROTECTIVE_STOP.
"""

from __future__ import annotations

import numpy as np

from excavate.config.experiment import PStopLimits
from excavate.protective_stop import ProtectiveStop

__all__ = [
    "SafetySystem",
    "SAFETY_MODE_NORMAL",
    "SAFETY_MODE_PROTECTIVE_STOP",
    "UNLOCK_OK",
    "UNLOCK_TOO_EARLY",
]

SAFETY_MODE_NORMAL = 1
SAFETY_MODE_PROTECTIVE_STOP = 3
_BIT_NORMAL = 1 << 0
_BIT_PROTECTIVE_STOPPED = 1 << 2

# Exact dashboard answers of a real e-Series controller (ur_rtde compares the first one).
UNLOCK_OK = "Protective stop releasing"
UNLOCK_TOO_EARLY = (
    "Cannot unlock protective stop until 5s after occurrence. "
    "Always inspect cause of protective stop before unlocking"
)


class SafetySystem:
    """Watches the TCP wrench and latches a protective stop until it is unlocked.

    By default the stop judges the wrench of the instant, as the simulator's did before session
    13. With a load time constant and a debounce it judges the wrench as the simulator's emulated
    stop does (:class:`~excavate.protective_stop.ProtectiveStop`), so a test can give the virtual
    arm a stop of known timing (``backends/ur5e/stop_timing.py`` fits it).

    Args:
        force_limit_n: protective stop when the force magnitude exceeds this, N.
        torque_limit_nm: protective stop when the torque magnitude exceeds this, Nm.
        unlock_delay_s: how long after the stop an unlock is refused, s (5 on a real arm).
        load_time_constant_s: the lag through which the stop reads the wrench, s (0: none).
        debounce_s: how long the read load must stay beyond a limit before the stop, s.
        period_s: the controller's period, s (the lag's and the debounce's step).
    """

    def __init__(
        self,
        force_limit_n: float = 60.0,
        torque_limit_nm: float = 10.0,
        unlock_delay_s: float = 5.0,
        load_time_constant_s: float = 0.0,
        debounce_s: float = 0.0,
        period_s: float = 0.002,
    ) -> None:
        self.force_limit_n = force_limit_n
        self.torque_limit_nm = torque_limit_nm
        self.unlock_delay_s = unlock_delay_s
        self._reading = ProtectiveStop(
            # unvalidated: any limit, an infinite one too, is the test's to choose
            PStopLimits.model_construct(force_n=force_limit_n, torque_nm=torque_limit_nm),
            load_time_constant_s,
            debounce_s,
            period_s,
        )
        self._stopped_at: float | None = None
        self.reason = ""

    @property
    def protective_stopped(self) -> bool:
        """True while a protective stop is latched."""
        return self._stopped_at is not None

    @property
    def safety_mode(self) -> int:
        """RTDE safety_mode: 1 NORMAL or 3 PROTECTIVE_STOP."""
        return SAFETY_MODE_PROTECTIVE_STOP if self.protective_stopped else SAFETY_MODE_NORMAL

    @property
    def status_bits(self) -> int:
        """RTDE safety_status_bits (UINT32)."""
        return _BIT_PROTECTIVE_STOPPED if self.protective_stopped else _BIT_NORMAL

    def check(self, wrench: np.ndarray, now: float) -> bool:
        """Follow one period's wrench; latch a protective stop if the read load trips a limit.

        Args:
            wrench: environment wrench [fx, fy, fz, tx, ty, tz] (before any sensor zeroing: the
                safety system must not be blinded by zeroFtSensor).
            now: controller time, s.

        Returns:
            True if this call latched a new protective stop.
        """
        tripped = self._reading.update(wrench, check=not self.protective_stopped)
        if not tripped or self.protective_stopped:
            return False
        force = float(np.linalg.norm(self._reading.estimate[:3]))
        torque = float(np.linalg.norm(self._reading.estimate[3:]))
        if force > self.force_limit_n:
            self.trigger(now, f"force {force:.1f} N > {self.force_limit_n:g} N")
        else:
            self.trigger(now, f"torque {torque:.2f} Nm > {self.torque_limit_nm:g} Nm")
        return True

    def trigger(self, now: float, reason: str) -> None:
        """Latch a protective stop (no-op if one is already latched).

        Args:
            now: controller time, s.
            reason: why, kept in :attr:`reason` for logs and tests.
        """
        if not self.protective_stopped:
            self._stopped_at = now
            self.reason = reason

    def clear(self) -> None:
        """Release a latched stop at once (a safety restart does this; no delay applies)."""
        self._stopped_at = None
        self.reason = ""
        self._reading.clear()

    def unlock(self, now: float) -> str:
        """Answer the dashboard's ``unlock protective stop``.

        Args:
            now: controller time, s.

        Returns:
            The controller's reply; the stop is cleared only with :data:`UNLOCK_OK`.
        """
        if self._stopped_at is not None and now - self._stopped_at < self.unlock_delay_s:
            return UNLOCK_TOO_EARLY
        self.clear()
        return UNLOCK_OK
