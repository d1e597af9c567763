"""Which protective stops a slower load estimate would have let pass: one scoop, several estimates.

The emulated stop (``excavate/protective_stop.py``) reads the tool's wrench through a first-order
lag, ``pstop_load_time_constant_s`` (0.02 s, the gears' lag; not measured on a UR5e), and trips
once the estimate has been beyond a limit for longer than the debounce. The e-Series manuals give
the force limit no detection time; the CB3 UR5's gives a worst case of 250 ms, which time constants
up to about 0.19 s meet if it is read as a step from rest to the 60 N limit plus its 25 N tolerance
(docs/simulator.md, "Protective stop"). So the real stop's time constant is not known, and a brief
load spike can stop a simulated scoop where a slower estimate would let it pass.

This tool runs trials of one condition with the stop out of reach, records the raw tool wrench of
every period (the approach and the hold, unchecked, as the backend's stop sees them, then the
scoop's plan and the control loop's settle after it, checked), and reports for each time
constant when a stop at the condition's limits would have tripped. A stop changes nothing in a
scoop before it trips, so each first trip is exactly where a run with that time constant would
have stopped: its time, phase and completion are the run's record's. The held
volume of a scoop that would have stopped is not known: the volume printed is the unstopped
scoop's (docs/fidelity.md, session 20)::

    python -m excavate.backends.sim.pstop_screen configs/paper_ablation.yaml --condition 7 \\
        --trials 0 1 2 3 --tau-s 0.02 0.05 0.1 0.2 \\
        --set seed=100 --set backend.scoop_wall_front_height_m=0
"""

from __future__ import annotations

import argparse
import contextlib
import csv
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from excavate.config.experiment import PStopLimits
from excavate.config.sim import CONTROL_PERIOD_S
from excavate.protective_stop import ProtectiveStop
from excavate.trajectory import PHASES

from .contacts import replay_parser
from .probe import NO_PSTOP

if TYPE_CHECKING:
    from excavate.backends.base import ScoopSetup
    from excavate.config.experiment import Condition
    from excavate.trajectory import Trajectory

    from .backend import SimBackend

CSV_FIELDS = [
    "condition",
    "trial",
    "tau_s",
    "pstop_time_s",
    "pstop_phase",
    "completion_pct",
    "unstopped_held_cm3",
    "unstopped_raw_peak_force_n",
]
"""The columns of ``--csv``: one row per trial and time constant, written as each scoop ends."""


@dataclass(frozen=True)
class WatchedScoop:
    """The raw tool wrench of one scoop run with the stop out of reach.

    Attributes:
        before: (M, 6) the wrench of each period of the approach and the hold, before the scoop's
            clock starts (the stop's estimate follows them, unchecked).
        wrench: (N, 6) the raw wrench on the tool (world frame, about the tip) after each of the
            scoop's periods: the plan's, then the control loop's settle (``SETTLE_S``), where the
            stop is checked too. Row ``i - 1`` is the period the loop reads at index ``i``.
        plan_phases: the phase of each plan sample (``trajectory.phase_index`` by name).
        held_cm3: the volume the unstopped scoop held (``held_bulk``).
    """

    before: np.ndarray
    wrench: np.ndarray
    plan_phases: tuple[str, ...]
    held_cm3: float | None

    @property
    def plan_periods(self) -> int:
        """The plan's samples less one: the control loop's measure of a whole scoop."""
        return len(self.plan_phases) - 1


@dataclass(frozen=True)
class Trip:
    """Where a stop would have ended a watched scoop, as the run's record gives it.

    Attributes:
        index: the control loop's index of the period it trips in (``pstop_index``).
        time_s: ``index`` periods (``pstop_time_s``).
        phase: the plan's phase there (``pstop_phase``; the settle counts as the last phase).
        completion_pct: the share of the plan run before it (``completion_pct``).
    """

    index: int
    time_s: float
    phase: str
    completion_pct: float


def first_trip(
    scoop: WatchedScoop,
    limits: PStopLimits,
    time_constant_s: float,
    debounce_s: float,
    period_s: float = CONTROL_PERIOD_S,
) -> Trip | None:
    """Where a stop with this load estimate would have tripped in the scoop.

    Args:
        scoop: the watched scoop.
        limits: the stop's force and torque limits.
        time_constant_s: the estimate's first-order lag (``pstop_load_time_constant_s``).
        debounce_s: how long the estimate must stay beyond a limit (``pstop_debounce_s``).
        period_s: the control period.

    Returns:
        The trip, or None if the stop would not have tripped.
    """
    stop = ProtectiveStop(limits, time_constant_s, debounce_s, period_s)
    for wrench in scoop.before:
        stop.update(wrench, False)
    for row, wrench in enumerate(scoop.wrench):
        if stop.update(wrench, True):
            index = row + 1
            executed = min(index, scoop.plan_periods)
            return Trip(
                index=index,
                time_s=index * period_s,
                phase=scoop.plan_phases[executed],
                completion_pct=100.0 * executed / scoop.plan_periods,
            )
    return None


def _watch(
    backend: SimBackend, condition: Condition, trajectory: Trajectory, setup: ScoopSetup
) -> WatchedScoop:
    """Run one scoop on a backend whose stop is out of reach, recording each period's wrench."""
    from excavate.control.loop import SETTLE_S, run_scoop

    wrenches: list[np.ndarray] = []
    backend.period_hook = lambda sim: wrenches.append(sim.raw_wrench.copy())
    try:
        result = run_scoop(backend, condition, trajectory, setup)
    finally:
        backend.period_hook = None
    if result.pstop:
        raise RuntimeError("a screened scoop P-stopped: its stop was meant to be out of reach")
    # The loop commands every period but its last read: the plan's and the settle's. Before
    # them come the approach and the hold of prepare_scoop (halt and measure_volume add none).
    scoop_periods = len(trajectory.t_s) - 1 + int(round(SETTLE_S / CONTROL_PERIOD_S))
    if len(wrenches) < scoop_periods:
        raise RuntimeError("the scoop ran fewer periods than its plan and settle")
    start = len(wrenches) - scoop_periods
    return WatchedScoop(
        before=np.array(wrenches[:start]).reshape(-1, 6),
        wrench=np.array(wrenches[start:]).reshape(-1, 6),
        plan_phases=tuple(PHASES[k] for k in trajectory.phase_index.tolist()),
        held_cm3=result.volume_cm3.get("held_bulk"),
    )


def _parser() -> argparse.ArgumentParser:
    """The screen's command line."""
    parser = replay_parser(__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, nargs="+", default=[0])
    parser.add_argument(
        "--tau-s",
        type=float,
        nargs="+",
        default=None,
        help="load estimate time constants to screen (default: the config's, 0.05, 0.1, 0.2)",
    )
    parser.add_argument("--csv", type=Path, default=None, help="also write each trip to this CSV")
    parser.add_argument("--cache-dir", type=Path, default=None, help="bed cache (default: a run's)")
    return parser


def main(argv: list[str] | None = None) -> None:
    """Screen the trials of one condition over several load estimate time constants."""
    parser = _parser()
    args = parser.parse_args(argv)
    if args.tau_s is not None and min(args.tau_s) < 0:
        parser.error("--tau-s: time constants must be >= 0")

    from excavate.backends import make_backend
    from excavate.backends.base import Backend
    from excavate.backends.sim.backend import SimBackend
    from excavate.config.loader import load_experiment
    from excavate.runner import default_cache_dir, plan_for, scoop_setup, scoop_tasks

    loaded = load_experiment(args.config, args.sets)
    experiment = loaded.experiment
    condition = experiment.conditions[args.condition]
    config = experiment.backend
    if getattr(config, "type", None) != "sim":
        raise SystemExit("the config's backend is not the simulator")
    taus = args.tau_s or sorted({config.pstop_load_time_constant_s, 0.05, 0.1, 0.2})
    backend = make_backend(
        config,
        loaded.terrains[condition.name],
        NO_PSTOP,
        condition.scoop.surface_z_m,
        args.cache_dir or default_cache_dir(),
    )
    assert isinstance(backend, SimBackend)
    tasks = {t.trial: t for t in scoop_tasks(experiment) if t.condition_index == args.condition}
    missing = sorted(set(args.trials) - set(tasks))
    if missing:
        parser.error(f"--trials: condition {condition.name!r} has no trial {missing[0]}")
    rows: list[dict[str, object]] = []
    with contextlib.ExitStack() as cleanup:
        writer = None
        if args.csv is not None:
            csv_file = cleanup.enter_context(args.csv.open("w", newline="", encoding="utf-8"))
            writer = csv.DictWriter(csv_file, fieldnames=CSV_FIELDS)
            writer.writeheader()
        backend.connect()
        cleanup.callback(backend.disconnect)
        for trial in args.trials:
            trajectory = plan_for(condition, tasks[trial], Backend.control_period_s)
            scoop = _watch(
                backend, condition, trajectory, scoop_setup(condition, tasks[trial], trajectory)
            )
            peak = float(np.max(np.linalg.norm(scoop.wrench[:, :3], axis=1)))
            cells, trial_rows = [], []
            for tau in taus:
                trip = first_trip(scoop, condition.limits, tau, config.pstop_debounce_s)
                trial_rows.append(
                    {
                        "condition": condition.name,
                        "trial": trial,
                        "tau_s": tau,
                        "pstop_time_s": None if trip is None else trip.time_s,
                        "pstop_phase": None if trip is None else trip.phase,
                        "completion_pct": 100.0 if trip is None else trip.completion_pct,
                        "unstopped_held_cm3": scoop.held_cm3,
                        "unstopped_raw_peak_force_n": peak,
                    }
                )
                cells.append(
                    f"{tau:g} s: " + ("-" if trip is None else f"{trip.time_s:.2f} s {trip.phase}")
                )
            rows.extend(trial_rows)
            if writer is not None:  # as each scoop ends, so a cut-short screen keeps its trials
                writer.writerows(trial_rows)
                csv_file.flush()
            held = "-" if scoop.held_cm3 is None else f"{scoop.held_cm3:.1f} cm3"
            print(
                f"{condition.name} trial {trial}: unstopped, raw peak {peak:.1f} N, held {held}; "
                f"P-stop at {'; '.join(cells)}",
                flush=True,
            )
    for tau in taus:
        mine = [r for r in rows if r["tau_s"] == tau]
        stops = sum(r["pstop_time_s"] is not None for r in mine)
        mean = np.mean([r["completion_pct"] for r in mine])
        print(f"tau {tau:g} s: {stops} of {len(mine)} P-stops, mean completion {mean:.1f} %")


if __name__ == "__main__":
    main()
