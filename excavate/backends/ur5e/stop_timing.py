"""How fast a real UR5e's protective stop reads a load: record pushes, fit the load time constant.

The simulator's emulated stop reads the tool's wrench through a first-order lag,
``pstop_load_time_constant_s``, and trips once that estimate has been past a limit for longer than
the debounce (:mod:`excavate.protective_stop`). No public source gives the UR5e's detection time
or filter (``docs/simulator.md``, "Protective stop"), and whether a brief load spike stops a scoop
decides much of the gravel ablation (``docs/fidelity.md``, sessions 20-21). This tool measures it
on the arm (``docs/hardware.md``, "Measuring the protective stop's timing")::

    python -m excavate.backends.ur5e.stop_timing record --host 192.168.1.10 --out pushes.csv
    python -m excavate.backends.ur5e.stop_timing fit pushes.csv

``record`` only reads the arm: it opens ur_rtde's receive interface (never the control
interface, so it cannot move the arm) and writes every RTDE sample of ``timestamp``,
``actual_TCP_force`` and ``safety_mode`` to a CSV (ur_rtde's own file recording) while an
operator pushes on the scoop's tip, briefly and steadily, past the limit, unlocking each stop on
the pendant. ``fit`` replays the recorded load through the emulated stop for each candidate time
constant and keeps those that trip where the arm did, and let pass what it let pass. What is
fitted is the lag from the wrist sensor's reading to the stop, which is what the simulator's stop
reads; the real safety system judges the joints' torques, so pushes in the scoop's working
directions are the ones that carry over.
"""

from __future__ import annotations

import argparse
import csv
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from excavate.config.experiment import PStopLimits
from excavate.protective_stop import debounce_periods, first_trip, load_estimates, over_limit

__all__ = [
    "RECORDED_VARIABLES",
    "Recording",
    "Window",
    "TauOutcome",
    "load_recording",
    "Push",
    "armed_windows",
    "pushes",
    "fit_time_constant",
    "consistent_range",
    "record",
    "main",
]

RECORDED_VARIABLES = ["timestamp", "actual_TCP_force", "safety_mode"]
"""The RTDE outputs recorded (ur_rtde writes one column per element: actual_TCP_force_0 .. _5)."""
SAFETY_MODE_NORMAL = 1
SAFETY_MODE_PROTECTIVE_STOP = 3
FORCE_COLUMNS = [f"actual_TCP_force_{k}" for k in range(6)]


@dataclass(frozen=True)
class Recording:
    """A recorded stream on a regular grid (the last sample held over any gap).

    Attributes:
        period_s: the grid's period, s (the stream's: 0.002 at 500 Hz).
        time_s: controller time of each grid point, s.
        wrench: the TCP wrench at each point, less its mean at rest, shape (n, 6).
        safety_mode: RTDE safety_mode at each point (1 normal, 3 protective stop).
        largest_gap_s: the longest interval between two recorded samples, s.
    """

    period_s: float
    time_s: np.ndarray
    wrench: np.ndarray
    safety_mode: np.ndarray
    largest_gap_s: float


@dataclass(frozen=True)
class Window:
    """A stretch of the recording with the arm in normal mode: the stop is armed.

    Attributes:
        start: index of its first grid point.
        end: index one past its last grid point.
        stopped: whether it ended in a protective stop (else: another mode, or the end).
    """

    start: int
    end: int
    stopped: bool


@dataclass(frozen=True)
class Push:
    """One stretch of the recorded force past the force limit, with the arm in normal mode.

    Attributes:
        start_s: controller time at which the force passed the limit, s.
        past_limit_s: how long it stayed past the limit (until it fell back or the arm stopped), s.
        peak_force_n: the largest force norm in that time, N.
        stop_after_s: how long after ``start_s`` the stream showed a protective stop, s, if it did
            while the force was past the limit; None if the push passed.
    """

    start_s: float
    past_limit_s: float
    peak_force_n: float
    stop_after_s: float | None


@dataclass(frozen=True)
class TauOutcome:
    """How the emulated stop at one time constant compares with the arm's stops.

    Attributes:
        tau_s: the time constant, s.
        matched: windows whose stop the emulation predicts in time.
        early: windows where the emulation trips earlier than the latency allows, or trips where
            the arm did not stop.
        missed: windows where the arm stopped and the emulation trips later or not at all.
        lead_s: for each matched stop, how long before the arm's reported stop the emulation
            trips, s.
    """

    tau_s: float
    matched: int
    early: int
    missed: int
    lead_s: tuple[float, ...]

    @property
    def consistent(self) -> bool:
        """Whether this time constant explains every window."""
        return self.early == 0 and self.missed == 0


def load_recording(path: Path, rest_s: float = 0.5, period_s: float = 0.002) -> Recording:
    """Read a recording made by :func:`record` (ur_rtde's file recording) onto a regular grid.

    Args:
        path: the CSV (columns timestamp, actual_TCP_force_0 .. _5, safety_mode).
        rest_s: the first this many seconds are the tool at rest: their mean wrench is the zero.
        period_s: the grid's period, s.

    Returns:
        The recording, sampled every ``period_s`` with the last sample held.

    Raises:
        ValueError: a column is missing, the file is too short, or the time runs backwards.
    """
    with path.open(newline="", encoding="utf-8") as handle:
        reader = csv.DictReader(handle)
        columns = ["timestamp", *FORCE_COLUMNS, "safety_mode"]
        missing = [c for c in columns if c not in (reader.fieldnames or [])]
        if missing:
            raise ValueError(f"{path}: no column {missing[0]!r} (record it with `record`)")
        rows = [[float(row[c]) for c in columns] for row in reader]
    data = np.array(rows, dtype=float).reshape(-1, len(columns))
    stamps = data[:, 0]
    if np.any(np.diff(stamps) < 0):
        raise ValueError(f"{path}: the timestamps run backwards")
    keep = np.concatenate([np.diff(stamps) > 0, [True]])  # the last row of each timestamp
    stamps, wrench, mode = stamps[keep], data[keep, 1:7], data[keep, 7].astype(int)
    if len(stamps) < 2 or stamps[-1] - stamps[0] < rest_s + 10 * period_s:
        raise ValueError(f"{path}: shorter than the {rest_s:g} s at rest plus a push")
    grid = stamps[0] + period_s * np.arange(
        int(math.floor((stamps[-1] - stamps[0]) / period_s)) + 1
    )
    held = np.searchsorted(stamps, grid + 1e-9, side="right") - 1  # the last sample at or before
    wrench, mode = wrench[held], mode[held]
    at_rest = grid < stamps[0] + rest_s
    if np.any(mode[at_rest] != SAFETY_MODE_NORMAL):
        raise ValueError(f"{path}: the arm is not in normal mode during the first {rest_s:g} s")
    return Recording(
        period_s=period_s,
        time_s=grid,
        wrench=wrench - wrench[at_rest].mean(axis=0),
        safety_mode=mode,
        largest_gap_s=float(np.max(np.diff(stamps))),
    )


def armed_windows(recording: Recording) -> list[Window]:
    """The stretches of normal mode, each with how it ended.

    Args:
        recording: the recording.

    Returns:
        The windows in time order.
    """
    normal = recording.safety_mode == SAFETY_MODE_NORMAL
    edges = np.flatnonzero(np.diff(np.concatenate([[0], normal.astype(int), [0]])))
    windows = []
    for start, end in zip(edges[::2], edges[1::2], strict=True):
        stopped = end < len(normal) and recording.safety_mode[end] == SAFETY_MODE_PROTECTIVE_STOP
        windows.append(Window(start=int(start), end=int(end), stopped=bool(stopped)))
    return windows


def pushes(recording: Recording, limits: PStopLimits) -> list[Push]:
    """The stretches of the recorded force past the force limit, and whether each stopped the arm.

    Args:
        recording: the recording.
        limits: the stop's limits.

    Returns:
        The pushes in time order.
    """
    force = np.linalg.norm(recording.wrench[:, :3], axis=1)
    normal = recording.safety_mode == SAFETY_MODE_NORMAL
    past = np.concatenate([[False], (force > float(limits.force_n)) & normal, [False]])
    edges = np.flatnonzero(np.diff(past.astype(int)))
    found = []
    for start, end in zip(edges[::2], edges[1::2], strict=True):
        stopped = end < len(force) and recording.safety_mode[end] == SAFETY_MODE_PROTECTIVE_STOP
        found.append(
            Push(
                start_s=float(recording.time_s[start]),
                past_limit_s=(end - start) * recording.period_s,
                peak_force_n=float(force[start:end].max()),
                stop_after_s=(end - start) * recording.period_s if stopped else None,
            )
        )
    return found


def fit_time_constant(
    recording: Recording,
    limits: PStopLimits,
    taus_s: np.ndarray,
    debounce_s: float,
    latency_s: float,
) -> list[TauOutcome]:
    """Replay the recorded load through the emulated stop at each time constant.

    A window's stop is matched when the emulation trips no more than ``latency_s`` before the
    stream first shows the stop, and no later than that sample (the report cannot come before
    the detection). The estimate runs on through stops and unlocks, as the emulated stop's does; the
    debounce starts again at each unlock.

    Args:
        recording: the recording.
        limits: the stop's limits (the arm's configured force limit, and its torque limit).
        taus_s: candidate time constants, s.
        debounce_s: the emulated stop's debounce, s (the simulator's ``pstop_debounce_s``).
        latency_s: the longest delay allowed from the detection to the stop in the stream, s.

    Returns:
        One outcome per time constant, in the order given.
    """
    windows = armed_windows(recording)
    debounce = debounce_periods(debounce_s, recording.period_s)
    outcomes = []
    for tau in np.asarray(taus_s, dtype=float).tolist():
        over = over_limit(load_estimates(recording.wrench, tau, recording.period_s), limits)
        matched = early = missed = 0
        leads = []
        for window in windows:
            if not window.stopped:
                early += first_trip(over[window.start : window.end], debounce) is not None
                continue
            # the first stopped sample is included: detection and report in the same period
            trip = first_trip(over[window.start : window.end + 1], debounce)
            if trip is None:
                missed += 1
                continue
            lead_s = (window.end - window.start - trip) * recording.period_s
            if lead_s > latency_s + 1e-9:
                early += 1
            else:
                matched += 1
                leads.append(lead_s)
        outcomes.append(TauOutcome(tau, matched, early, missed, tuple(leads)))
    return outcomes


def consistent_range(outcomes: list[TauOutcome]) -> tuple[float, float] | None:
    """The smallest and largest time constant that explain every window, if any do.

    Args:
        outcomes: from :func:`fit_time_constant`, in increasing time constant.

    Returns:
        (lowest, highest) consistent time constant, s, or None. Time constants between them that
        are not consistent are reported by :func:`main`'s table.
    """
    good = [o.tau_s for o in outcomes if o.consistent]
    return (min(good), max(good)) if good else None


def record(host: str, out: Path, seconds: float | None, frequency_hz: float = 500.0) -> int:
    """Record the stream while the operator pushes; read-only (the arm is never commanded).

    Args:
        host: the arm's address.
        out: the CSV to write (must not exist: nothing recorded is overwritten).
        seconds: stop after this long; None records until Ctrl-C.
        frequency_hz: the RTDE output frequency (500 on an e-Series).

    Returns:
        How many protective stops were seen (by polling; the file has every sample).

    Raises:
        FileExistsError: ``out`` exists.
    """
    if out.exists():
        raise FileExistsError(f"{out} exists; choose another --out (nothing is overwritten)")
    import rtde_receive  # only the recorder needs ur_rtde

    out.parent.mkdir(parents=True, exist_ok=True)
    receive = rtde_receive.RTDEReceiveInterface(host, frequency_hz, RECORDED_VARIABLES)
    stops, was_stopped = 0, False
    try:
        receive.startFileRecording(str(out), RECORDED_VARIABLES)
        start = time.monotonic()
        print(f"recording to {out}: leave the scoop untouched for the first second, then push")
        print("(Ctrl-C ends the recording)")
        while seconds is None or time.monotonic() - start < seconds:
            stopped = receive.getSafetyMode() == SAFETY_MODE_PROTECTIVE_STOP
            if stopped and not was_stopped:
                stops += 1
                print(f"protective stop {stops}: unlock it on the pendant, then push again")
            was_stopped = stopped
            time.sleep(0.05)
    except KeyboardInterrupt:
        pass
    finally:
        receive.stopFileRecording()
        receive.disconnect()
    return stops


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    verbs = parser.add_subparsers(dest="verb", required=True)
    rec = verbs.add_parser("record", help="record pushes on the arm (read-only)")
    rec.add_argument("--host", required=True, help="the arm's IP address")
    rec.add_argument("--out", type=Path, required=True, help="CSV to write (must not exist)")
    rec.add_argument("--seconds", type=float, default=None, help="stop after this long")
    fit = verbs.add_parser("fit", help="fit the load time constant to a recording")
    fit.add_argument("recording", type=Path)
    fit.add_argument("--force-limit-n", type=float, default=60.0, help="the arm's force limit")
    fit.add_argument("--torque-limit-nm", type=float, default=10.0)
    fit.add_argument("--debounce-s", type=float, default=0.01, help="the simulator's debounce")
    fit.add_argument(
        "--latency-s",
        type=float,
        default=0.03,
        help="longest delay from detection to the stop showing in the stream",
    )
    fit.add_argument("--rest-s", type=float, default=0.5, help="the first seconds at rest")
    fit.add_argument("--tau-max-s", type=float, default=0.5)
    fit.add_argument("--tau-step-s", type=float, default=0.005)
    return parser


def _fit_report(args: argparse.Namespace) -> int:
    """Print the windows, the table of time constants and the consistent range."""
    limits = PStopLimits(force_n=args.force_limit_n, torque_nm=args.torque_limit_nm)
    recording = load_recording(args.recording, rest_s=args.rest_s)
    windows = armed_windows(recording)
    found = pushes(recording, limits)
    print(
        f"{args.recording}: {recording.time_s[-1] - recording.time_s[0]:.1f} s, "
        f"{len(windows)} armed stretches, {sum(w.stopped for w in windows)} protective stops, "
        f"{len(found)} pushes past {limits.force_n:g} N; "
        f"longest gap between samples {1000 * recording.largest_gap_s:.0f} ms"
    )
    for k, push in enumerate(found):
        end = "passed" if push.stop_after_s is None else "protective stop"
        print(
            f"  push {k}: at {push.start_s:.2f} s, {1000 * push.past_limit_s:.0f} ms past the "
            f"limit, peak {push.peak_force_n:.0f} N, {end}"
        )
    taus = np.arange(0.0, args.tau_max_s + 1e-9, args.tau_step_s)
    outcomes = fit_time_constant(recording, limits, taus, args.debounce_s, args.latency_s)
    print("tau_s  matched  early  missed")
    for o in outcomes:
        print(f"{o.tau_s:5.3f}  {o.matched:7d}  {o.early:5d}  {o.missed:6d}")
    span = consistent_range(outcomes)
    if span is None:
        print("no time constant explains every stretch (see docs/hardware.md for what to check)")
        return 1
    gaps = [o.tau_s for o in outcomes if span[0] <= o.tau_s <= span[1] and not o.consistent]
    note = f" (not at {', '.join(f'{t:.3f}' for t in gaps)})" if gaps else ""
    print(f"consistent: pstop_load_time_constant_s from {span[0]:.3f} to {span[1]:.3f} s{note}")
    return 0


def main(argv: list[str] | None = None) -> None:
    """Record pushes on a real arm, or fit the stop's load time constant to a recording."""
    args = _parser().parse_args(argv)
    try:
        if args.verb == "record":
            stops = record(args.host, args.out, args.seconds)
            print(f"{stops} protective stops recorded in {args.out}")
            return
        raise SystemExit(_fit_report(args))
    except (FileExistsError, ValueError) as err:
        print(f"error: {err}")
        raise SystemExit(2) from None


if __name__ == "__main__":
    main()
