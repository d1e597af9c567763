"""How fast a real UR5e's protective stop reads a load: record pushes, fit the load time constant.

The simulator's emulated stop reads the tool's wrench through a first-order lag,
``pstop_load_time_constant_s``, and trips once that estimate has been past a limit for longer than
the debounce (:mod:`excavate.protective_stop`). No public source gives the UR5e's detection time
or filter (``docs/simulator.md``, "Protective stop"), and whether a brief load spike stops a scoop
decides much of the gravel ablation (``docs/fidelity.md``, sessions 20-21). This tool measures it
on the arm (``docs/hardware.md``, "Measuring the protective stop's timing")::

    python -m excavate.backends.ur5e.stop_timing record --host 192.168.1.10 --out pushes.csv
    python -m excavate.backends.ur5e.stop_timing fit pushes.csv

``record`` only reads the arm: it opens ur_rtde's receive interface (never the control interface,
so it cannot move the arm) and writes ``timestamp``, ``actual_TCP_force`` and ``safety_mode`` to a
CSV with ur_rtde's own file recording while an operator pushes on the scoop's tip, briefly and
steadily, past the limit, unlocking each stop on the pendant. That recorder polls the latest sample
on the PC's clock, so a row can repeat a sample or skip one: ``fit`` keeps one row per timestamp,
holds the last over a gap, and warns of gaps next to a stop or a push's onset. ``fit`` replays the
recorded load through the emulated stop for each candidate time constant and keeps those that trip
where the arm did (within the recording's jitter) and let pass what it let pass. What is fitted is
the lag from ``actual_TCP_force`` (the controller's reading of the tool's load) to the stop, which
the simulator's stop applies to the tool's load; the real safety system judges the joints' torques,
so pushes in the scoop's working directions are the ones that carry over, and it has no tool-torque
limit, so the fit judges the force alone unless ``--torque-limit-nm`` is given.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from excavate.argtypes import non_negative_float, positive_float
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
        gaps_s: (time of the last sample before it, length) of every interval between two
            recorded samples longer than a period, s.
    """

    period_s: float
    time_s: np.ndarray
    wrench: np.ndarray
    safety_mode: np.ndarray
    gaps_s: tuple[tuple[float, float], ...]

    @property
    def largest_gap_s(self) -> float:
        """The longest interval between two recorded samples, s (one period if none is longer)."""
        return max([self.period_s, *(length for _, length in self.gaps_s)])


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
            while the force was past the limit or within the latency after it fell back
            (:func:`pushes`); None if the push passed.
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
        lead_s: for each matched stop, how long before the stream first showed the stop the
            emulation trips, s (negative: after it, within the jitter allowed).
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


def _read_rows(path: Path) -> np.ndarray:
    """The recording's rows as floats (columns timestamp, force 0..5, safety_mode).

    Raises:
        ValueError: a column is missing, a row is short or not a number (with its line), or there
            are no rows.
    """
    columns = ["timestamp", *FORCE_COLUMNS, "safety_mode"]
    with path.open(newline="", encoding="utf-8") as handle:
        reader = csv.reader(handle)
        header = next(reader, [])
        missing = [c for c in columns if c not in header]
        if missing:
            raise ValueError(f"{path}: no column {missing[0]!r} (record it with `record`)")
        where = [header.index(c) for c in columns]
        rows = []
        for line, row in enumerate(reader, start=2):
            if not row:
                continue
            if len(row) < len(header):
                raise ValueError(f"{path}:{line}: {len(row)} fields, {len(header)} expected")
            try:
                values = [float(row[k]) for k in where]
            except ValueError:
                raise ValueError(f"{path}:{line}: a field is not a number") from None
            if not all(math.isfinite(v) for v in values):
                raise ValueError(f"{path}:{line}: a field is not finite")
            rows.append(values)
    if not rows:
        raise ValueError(f"{path}: no samples")
    return np.array(rows, dtype=float)


def load_recording(path: Path, rest_s: float = 0.5, period_s: float = 0.002) -> Recording:
    """Read a recording made by :func:`record` (ur_rtde's file recording) onto a regular grid.

    Args:
        path: the CSV (columns timestamp, actual_TCP_force_0 .. _5, safety_mode).
        rest_s: the first this many seconds are the tool at rest: their mean wrench is the zero.
        period_s: the grid's period, s.

    Returns:
        The recording, sampled every ``period_s`` with the last sample held.

    Raises:
        ValueError: a column is missing, a row is bad, the file is too short, the time runs
            backwards, or the arm is not in normal mode at rest.
    """
    data = _read_rows(path)
    stamps = data[:, 0]
    if np.any(np.diff(stamps) < 0):
        raise ValueError(f"{path}: the timestamps run backwards")
    # One row per timestamp, the first: ur_rtde's recorder writes the timestamp first, so a later
    # row of the same timestamp is the likelier to carry the next sample's force or mode.
    keep = np.concatenate([[True], np.diff(stamps) > 0])
    stamps, wrench, mode = stamps[keep], data[keep, 1:7], data[keep, 7].astype(int)
    if stamps[-1] - stamps[0] < rest_s + 10 * period_s:
        raise ValueError(f"{path}: shorter than the {rest_s:g} s at rest plus a push")
    grid = stamps[0] + period_s * np.arange(
        int(math.floor((stamps[-1] - stamps[0]) / period_s + 1e-9)) + 1
    )
    held = np.searchsorted(stamps, grid + 1e-9, side="right") - 1  # the last sample at or before
    wrench, mode = wrench[held], mode[held]
    at_rest = grid < stamps[0] + rest_s
    if np.any(mode[at_rest] != SAFETY_MODE_NORMAL):
        raise ValueError(f"{path}: the arm is not in normal mode during the first {rest_s:g} s")
    steps = np.diff(stamps)
    gaps = [(float(stamps[k]), float(steps[k])) for k in np.flatnonzero(steps > 1.5 * period_s)]
    return Recording(
        period_s=period_s,
        time_s=grid,
        wrench=wrench - wrench[at_rest].mean(axis=0),
        safety_mode=mode,
        gaps_s=tuple(gaps),
    )


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(start, end) of each run of True in ``mask``, end one past its last index."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(int), [0]])))
    return [(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2], strict=True)]


def armed_windows(recording: Recording) -> list[Window]:
    """The stretches of normal mode, each with how it ended.

    Args:
        recording: the recording.

    Returns:
        The windows in time order.
    """
    mode = recording.safety_mode
    return [
        Window(
            start, end, stopped=bool(end < len(mode) and mode[end] == SAFETY_MODE_PROTECTIVE_STOP)
        )
        for start, end in _runs(mode == SAFETY_MODE_NORMAL)
    ]


def pushes(recording: Recording, force_limit_n: float, latency_s: float) -> list[Push]:
    """The stretches of the recorded force past the force limit, and whether each stopped the arm.

    Args:
        recording: the recording.
        force_limit_n: the arm's force limit, N.
        latency_s: a stop that the stream shows within this long after a push fell back below
            the limit (and before the next push) is that push's.

    Returns:
        The pushes in time order.
    """
    force = np.linalg.norm(recording.wrench[:, :3], axis=1)
    normal = recording.safety_mode == SAFETY_MODE_NORMAL
    runs = _runs((force > float(force_limit_n)) & normal)
    reach = int(round(latency_s / recording.period_s))
    found = []
    for k, (start, end) in enumerate(runs):
        horizon = min(len(force), end + reach + 1)
        if k + 1 < len(runs):
            horizon = min(horizon, runs[k + 1][0])
        stops = np.flatnonzero(recording.safety_mode[end:horizon] == SAFETY_MODE_PROTECTIVE_STOP)
        stop_at = (
            int(end + stops[0]) if len(stops) and np.all(normal[end : end + stops[0]]) else None
        )
        found.append(
            Push(
                start_s=float(recording.time_s[start]),
                past_limit_s=(end - start) * recording.period_s,
                peak_force_n=float(force[start:end].max()),
                stop_after_s=None if stop_at is None else (stop_at - start) * recording.period_s,
            )
        )
    return found


def fit_time_constant(
    recording: Recording,
    taus_s: np.ndarray,
    *,
    force_limit_n: float,
    torque_limit_nm: float | None = None,
    debounce_s: float,
    latency_s: float,
    jitter_s: float,
) -> list[TauOutcome]:
    """Replay the recorded load through the emulated stop at each time constant.

    A window's stop is matched when the emulation trips no more than ``latency_s`` before the
    stream first shows the stop and no more than ``jitter_s`` after it (the report cannot come
    before the detection, but a recorded row can lag its sample or a push's onset be held over a
    skipped row). The estimate runs on through stops and unlocks, as the emulated stop's does;
    the debounce starts again at each unlock.

    Args:
        recording: the recording.
        taus_s: candidate time constants, s.
        force_limit_n: the arm's configured force limit, N.
        torque_limit_nm: a torque limit to judge as well, Nm; None (the UR's safety system has no
            tool-torque limit) judges the force alone.
        debounce_s: the emulated stop's debounce, s (the simulator's ``pstop_debounce_s``).
        latency_s: the longest delay allowed from the detection to the stop in the stream, s.
        jitter_s: how far after the stream first shows the stop a trip still counts, s.

    Returns:
        One outcome per time constant, in the order given.
    """
    windows = armed_windows(recording)
    debounce = debounce_periods(debounce_s, recording.period_s)
    slack = int(math.ceil(jitter_s / recording.period_s - 1e-9))
    outcomes = []
    for tau in np.asarray(taus_s, dtype=float).tolist():
        estimates = load_estimates(recording.wrench, tau, recording.period_s)
        over = over_limit(estimates, force_limit_n, torque_limit_nm)
        matched = early = missed = 0
        leads = []
        for window in windows:
            if not window.stopped:
                early += first_trip(over[window.start : window.end], debounce) is not None
                continue
            # from the window's start to ``slack`` samples past the first stopped one
            trip = first_trip(over[window.start : window.end + 1 + slack], debounce)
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
        frequency_hz: the RTDE output frequency (500 on an e-Series, 125 on a CB3).

    Returns:
        How many protective stops were seen (by polling every 50 ms; the file has the samples).

    Raises:
        FileExistsError: ``out`` exists.
        RuntimeError: the arm cannot be reached, or the recording is not being written.
    """
    if out.exists():
        raise FileExistsError(f"{out} exists; choose another --out (nothing is overwritten)")
    import rtde_receive  # only the recorder needs ur_rtde

    out.parent.mkdir(parents=True, exist_ok=True)
    try:
        receive = rtde_receive.RTDEReceiveInterface(host, frequency_hz, RECORDED_VARIABLES)
    except RuntimeError as exc:
        raise RuntimeError(f"cannot read the arm at {host}: {exc}") from None
    stops, was_stopped = 0, False
    try:
        receive.startFileRecording(str(out), RECORDED_VARIABLES)
        start = time.monotonic()
        size, size_checked_at = _file_size(out), start
        print(f"recording to {out}: leave the scoop untouched for the first second, then push")
        print("(Ctrl-C ends the recording)")
        while seconds is None or time.monotonic() - start < seconds:
            if not receive.isConnected():
                raise RuntimeError(f"lost the link to the arm at {host}; {out} has what came")
            stopped = receive.getSafetyMode() == SAFETY_MODE_PROTECTIVE_STOP
            if stopped and not was_stopped:
                stops += 1
                print(f"protective stop {stops}: unlock it on the pendant, then push again")
            was_stopped = stopped
            now = time.monotonic()
            if now - size_checked_at > 2.0:  # ur_rtde writes the samples as they come
                grown = _file_size(out)
                if grown <= size:
                    raise RuntimeError(f"ur_rtde wrote nothing to {out} for 2 s")
                size, size_checked_at = grown, now
            time.sleep(0.05)
    except KeyboardInterrupt:
        pass
    finally:
        receive.stopFileRecording()
        receive.disconnect()
    return stops


def _file_size(path: Path) -> int:
    """The file's size in bytes, 0 if it does not exist (yet)."""
    return path.stat().st_size if path.exists() else 0


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    verbs = parser.add_subparsers(dest="verb", required=True)
    rec = verbs.add_parser("record", help="record pushes on the arm (read-only)")
    rec.add_argument("--host", required=True, help="the arm's IP address")
    rec.add_argument("--out", type=Path, required=True, help="CSV to write (must not exist)")
    rec.add_argument("--seconds", type=positive_float, default=None, help="stop after this long")
    rec.add_argument("--frequency-hz", type=positive_float, default=500.0, help="125 on a CB3")
    fit = verbs.add_parser("fit", help="fit the load time constant to a recording")
    fit.add_argument("recording", type=Path)
    fit.add_argument("--force-limit-n", type=positive_float, default=60.0, help="the arm's limit")
    fit.add_argument(
        "--torque-limit-nm",
        type=positive_float,
        default=None,
        help="judge a torque limit too (the UR has none for the tool; default: force alone)",
    )
    fit.add_argument(
        "--debounce-s", type=non_negative_float, default=0.01, help="the simulator's debounce"
    )
    fit.add_argument(
        "--latency-s",
        type=non_negative_float,
        default=0.03,
        help="longest delay from detection to the stop showing in the stream",
    )
    fit.add_argument(
        "--jitter-s",
        type=non_negative_float,
        default=0.004,
        help="how far after the stream shows the stop a trip still counts (recording jitter)",
    )
    fit.add_argument("--rest-s", type=positive_float, default=0.5, help="the first seconds at rest")
    fit.add_argument(
        "--period-s",
        type=positive_float,
        default=0.002,
        help="the stream's period (0.008 on a CB3)",
    )
    fit.add_argument("--tau-max-s", type=positive_float, default=0.5)
    fit.add_argument("--tau-step-s", type=positive_float, default=0.005)
    return parser


def _gap_warnings(
    recording: Recording,
    windows: list[Window],
    found: list[Push],
    latency_s: float,
    jitter_s: float,
) -> list[str]:
    """Gaps longer than the fit's jitter allows, just before a stop or at a push's onset, where
    they can bias the fit (a single skipped sample is within the jitter)."""
    times = [(p.start_s, "the onset of the push") for p in found]
    times += [(float(recording.time_s[w.end]), "the stop") for w in windows if w.stopped]
    warnings = []
    for at, what in sorted(times):
        for gap_start, length in recording.gaps_s:
            if length <= recording.period_s + jitter_s + 1e-9:
                continue
            if gap_start - latency_s <= at <= gap_start + length + latency_s:
                warnings.append(
                    f"warning: {1000 * length:.0f} ms without a sample at {gap_start:.3f} s, "
                    f"next to {what} at {at:.3f} s"
                )
                break
    return warnings


def _fit_report(args: argparse.Namespace) -> int:
    """Print the pushes, the table of time constants and the consistent range."""
    recording = load_recording(args.recording, rest_s=args.rest_s, period_s=args.period_s)
    windows = armed_windows(recording)
    found = pushes(recording, args.force_limit_n, args.latency_s)
    print(
        f"{args.recording}: {recording.time_s[-1] - recording.time_s[0]:.1f} s, "
        f"{len(windows)} armed stretches, {sum(w.stopped for w in windows)} protective stops, "
        f"{len(found)} pushes past {args.force_limit_n:g} N; {len(recording.gaps_s)} gaps "
        f"between samples, the longest {1000 * recording.largest_gap_s:.0f} ms"
    )
    for k, push in enumerate(found):
        end = "passed" if push.stop_after_s is None else "protective stop"
        print(
            f"  push {k}: at {push.start_s:.2f} s, {1000 * push.past_limit_s:.0f} ms past the "
            f"limit, peak {push.peak_force_n:.0f} N, {end}"
        )
    for warning in _gap_warnings(recording, windows, found, args.latency_s, args.jitter_s):
        print(warning)
    taus = np.arange(0.0, args.tau_max_s + 1e-9, args.tau_step_s)
    outcomes = fit_time_constant(
        recording,
        taus,
        force_limit_n=args.force_limit_n,
        torque_limit_nm=args.torque_limit_nm,
        debounce_s=args.debounce_s,
        latency_s=args.latency_s,
        jitter_s=args.jitter_s,
    )
    print("tau_s  matched  early  missed")
    for o in outcomes:
        print(f"{o.tau_s:5.3f}  {o.matched:7d}  {o.early:5d}  {o.missed:6d}")
    span = consistent_range(outcomes)
    if span is None:
        print("no time constant explains every stretch (see docs/hardware.md for what to check)")
        return 1
    gaps = [o.tau_s for o in outcomes if span[0] <= o.tau_s <= span[1] and not o.consistent]
    note = f" (not at {', '.join(f'{t:.3f}' for t in gaps)})" if gaps else ""
    print(
        f"consistent: pstop_load_time_constant_s from {span[0]:.3f} to {span[1]:.3f} s{note}, "
        f"with pstop_debounce_s {args.debounce_s:g}"
    )
    return 0


def main(argv: list[str] | None = None) -> None:
    """Record pushes on a real arm, or fit the stop's load time constant to a recording."""
    args = _parser().parse_args(argv)
    try:
        if args.verb == "record":
            stops = record(args.host, args.out, args.seconds, args.frequency_hz)
            print(f"{stops} protective stops recorded in {args.out}")
            return
        raise SystemExit(_fit_report(args))
    except (OSError, RuntimeError, ValueError) as err:
        print(f"error: {err}", file=sys.stderr)
        raise SystemExit(2) from None


if __name__ == "__main__":
    main()
