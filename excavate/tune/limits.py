"""``excavate tune limits``: RAIC's cut-offs and scales from the protective-stop loads.

The paper (Controller Parameter Tuning) pushes the scoop's tip by hand until the arm
protective-stops, logs the peak force and torque as F_max and T_max, and sets c = 25% of max,
s = 1/(50% of max), c_fb = 0, s_fb = 1/(25% of max) (:meth:`RAICParams.from_limits`).
:func:`record_push` is that measurement over ur_rtde's RTDEReceiveInterface: it reads the TCP
wrench at 500 Hz until the safety status reports a protective stop (or a timeout) and keeps the
peak force and torque norms up to and including the first stopped sample. It only reads: nothing
is commanded, the operator moves the arm.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from pydantic import ValidationError
from rich.table import Table

from excavate.config.experiment import RAICConfig
from excavate.control.raic import RAICParams
from excavate.tune.common import EXIT_FAILED, TuneError, round_sig

#: safety_status_bits bit 2: IS_PROTECTIVE_STOPPED (UR RTDE guide).
PROTECTIVE_STOP_BIT = 1 << 2


@dataclass(frozen=True)
class Push:
    """One recorded push.

    Attributes:
        peak_force_n: largest |f| up to the protective stop.
        peak_torque_nm: largest |tau| up to the protective stop.
        samples: readings taken.
        duration_s: time from the first reading to the stop.
    """

    peak_force_n: float
    peak_torque_nm: float
    samples: int
    duration_s: float


def record_push(
    host: str,
    timeout_s: float = 60.0,
    frequency_hz: float = 500.0,
    connect: Callable[[str, float], Any] | None = None,
) -> Push:
    """Read the TCP wrench until a protective stop and return its peaks.

    Args:
        host: the controller's address.
        timeout_s: give up after this long without a protective stop.
        frequency_hz: reading rate (the UR5e's RTDE rate is 500 Hz).
        connect: builds the receive interface ``(host, frequency)`` (default
            ``rtde_receive.RTDEReceiveInterface``).

    Returns:
        The peaks of the push.

    Raises:
        TuneError: no ur_rtde, no connection, already stopped, connection lost or timeout.
    """
    if connect is None:
        try:
            import rtde_receive
        except ImportError:
            raise TuneError("ur_rtde is not installed (pip install ur-rtde)", EXIT_FAILED) from None
        connect = rtde_receive.RTDEReceiveInterface
    try:
        rtde = connect(host, frequency_hz)
    except RuntimeError as exc:
        raise TuneError(f"cannot connect to the controller at {host}: {exc}", EXIT_FAILED) from None
    try:
        if rtde.getSafetyStatusBits() & PROTECTIVE_STOP_BIT:
            raise TuneError(
                f"the arm at {host} is in a protective stop already: unlock it, then push again",
                EXIT_FAILED,
            )
        return _read_until_stop(rtde, host, timeout_s, 1.0 / frequency_hz)
    finally:
        rtde.disconnect()


def _read_until_stop(rtde: Any, host: str, timeout_s: float, period_s: float) -> Push:  # noqa: ANN401
    peak_f = peak_t = 0.0
    n = 0
    start = next_t = time.perf_counter()
    while True:
        wrench = rtde.getActualTCPForce()
        stopped = bool(rtde.getSafetyStatusBits() & PROTECTIVE_STOP_BIT)
        n += 1
        peak_f = max(peak_f, math.hypot(*wrench[:3]))
        peak_t = max(peak_t, math.hypot(*wrench[3:6]))
        now = time.perf_counter()
        if stopped:
            return Push(peak_f, peak_t, n, now - start)
        if not rtde.isConnected():
            raise TuneError(f"lost the connection to {host} before a protective stop", EXIT_FAILED)
        if now - start > timeout_s:
            raise TuneError(
                f"no protective stop within {timeout_s:g} s (peak so far {peak_f:.1f} N, "
                f"{peak_t:.2f} Nm); nothing was written",
                EXIT_FAILED,
            )
        next_t += period_s
        time.sleep(max(0.0, next_t - time.perf_counter()))


def raic_section(f_max_n: float, t_max_nm: float) -> dict[str, Any]:
    """The ``controller:`` section of RAIC with every cut-off and scale written out.

    Args:
        f_max_n: P-stop force (N), used on the force axes.
        t_max_nm: P-stop torque (Nm), used on the torque axes.

    Returns:
        ``{type: raic, f_max_n, t_max_nm, cutoff_force_n, ...}``.

    Raises:
        TuneError: a limit that is not a positive finite number.
    """
    if not (math.isfinite(f_max_n) and math.isfinite(t_max_nm)) or f_max_n <= 0 or t_max_nm <= 0:
        raise TuneError(f"F_max and T_max must be positive, got {f_max_n} N and {t_max_nm} Nm")
    p = RAICParams.from_limits(f_max_n, t_max_nm)
    section = {
        "type": "raic",
        "f_max_n": round_sig(f_max_n, 6),
        "t_max_nm": round_sig(t_max_nm, 6),
        "cutoff_force_n": round_sig(p.cutoff[0], 10),
        "cutoff_torque_nm": round_sig(p.cutoff[3], 10),
        "scale_force_per_n": round_sig(p.scale[0], 10),
        "scale_torque_per_nm": round_sig(p.scale[3], 10),
        "feedback_cutoff_force_n": round_sig(p.feedback_cutoff[0], 10),
        "feedback_cutoff_torque_nm": round_sig(p.feedback_cutoff[3], 10),
        "feedback_scale_force_per_n": round_sig(p.feedback_scale[0], 10),
        "feedback_scale_torque_per_nm": round_sig(p.feedback_scale[3], 10),
    }
    try:
        RAICConfig.model_validate(section)
    except ValidationError as exc:
        bad = "; ".join(f"{e['loc'][0]}: {e['msg']}" for e in exc.errors(include_url=False))
        raise TuneError(
            f"F_max = {f_max_n} N, T_max = {t_max_nm} Nm give an invalid RAIC: {bad}"
        ) from None
    return section


def limits_fragment(f_max_n: float, t_max_nm: float) -> dict[str, Any]:
    """The fragment: RAIC's section plus the P-stop ``limits:`` the simulator emulates.

    Args:
        f_max_n: P-stop force, N.
        t_max_nm: P-stop torque, Nm.

    Returns:
        ``{"controller": {...}, "limits": {...}}``.
    """
    return {
        "controller": raic_section(f_max_n, t_max_nm),
        "limits": {"force_n": round_sig(f_max_n, 6), "torque_nm": round_sig(t_max_nm, 6)},
    }


def limits_table(section: dict[str, Any], source: str) -> Table:
    """The derived values with the rule each one follows.

    Args:
        section: the ``controller:`` section from :func:`raic_section`.
        source: where F_max and T_max came from (for the title).

    Returns:
        The table.
    """
    table = Table(
        title=f"RAIC from F_max = {section['f_max_n']:g} N, T_max = {section['t_max_nm']:g} Nm ({source})"
    )
    for col in ("parameter", "force axes", "torque axes", "rule"):
        table.add_column(col, justify="right" if "axes" in col else "left")
    rows = (
        ("cut-off c", "cutoff_force_n", "cutoff_torque_nm", "25% of max"),
        ("scale s", "scale_force_per_n", "scale_torque_per_nm", "1 / (50% of max)"),
        ("feedback cut-off c_fb", "feedback_cutoff_force_n", "feedback_cutoff_torque_nm", "0"),
        (
            "feedback scale s_fb",
            "feedback_scale_force_per_n",
            "feedback_scale_torque_per_nm",
            "1 / (25% of max)",
        ),
    )
    for label, f_key, t_key, rule in rows:
        table.add_row(label, f"{section[f_key]:.6g}", f"{section[t_key]:.6g}", rule)
    return table
