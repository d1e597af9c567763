"""Where on the scoop the bed pushes: the contact normal forces summed per part of the scoop.

The wrist reading (``sensing.py``) is the sum over every contact; this splits it by where the
contacts sit in the scoop's frame (``scoop.py``: x heel to tip, y across the edge, z out of the
bowl): the cutting edge, the bottom plate's underside and inside, the side walls, the back wall
(the heel) and the handle. Only normal forces are summed: PyBullet reports a contact's friction
directions in its internal manifold's orientation, whose sign the caller cannot know.

A diagnostic, not part of a run: it replays one scoop of a config and prints the parts' loads at
the scoop's peak load (or at its P-stop) and on average, and how the wrist's reading of the
instant (what the protective stop's estimate follows, ``protective_stop.py``) varies from one
period to the next beside the sensor's band-limited reading::

    python -m excavate.backends.sim.contacts configs/gravel_ablation.yaml --condition 3 --trial 0
    python -m excavate.backends.sim.contacts configs/paper_ablation.yaml --condition 7 --trial 9 \
        --set seed=100 --set backend.pstop_load_time_constant_s=0

``--series loads.csv`` also writes the loads period by period (``write_series``), to follow a part's
load through the primitives' cycles (docs/fidelity.md, session 18). ``--grains grains.csv`` writes
every contact on the scoop in the 0.1 s before the P-stop (or the peak load, or ``--at-s T``),
each with what its grain rests on and how fast it moves (``write_grains``), and prints the grains
that carry the cutting edge then (docs/fidelity.md, session 19). ``--freeze-attractor-at-s T``
holds the controller's attractor still from scoop time T on and ends the replay ``--hold-s``
after it, printing how the tip comes to rest against the spring, or does not: does the bed hold
a blade that was moving at the run's load (docs/fidelity.md, session 27)?
"""

from __future__ import annotations

import argparse
import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet as p
from scipy.spatial.transform import Rotation

from excavate.backends.sim.scoop import ScoopGeometry
from excavate.config.sim import CONTROL_PERIOD_S
from excavate.control.loop import SETTLE_S
from excavate.records import TIMESERIES_COLUMNS
from excavate.trajectory import Trajectory

PARTS = ("edge", "bottom_under", "bottom_inside", "side", "back", "handle")
#: Contacts this close behind the tip (and within a centimetre of the bottom plate) are the edge's.
EDGE_DEPTH_M = 0.008
#: ``--grains`` logs the 0.1 s before the P-stop (or the peak): 50 control periods.
GRAIN_WINDOW_PERIODS = 50
#: ``--grains`` prints this many of the grains that carry the edge.
EDGE_GRAINS_SHOWN = 5
#: ... and each one's load this many periods (50 ms) before the window's end.
EARLIER_PERIODS = 25
#: ``--freeze-attractor-at-s`` prints the tip in windows of this many periods (0.1 s), from
#: this many windows before the freeze.
HOLD_WINDOW_PERIODS = 50
HOLD_WINDOWS_BEFORE = 2
#: Where each field of the time series sits in ``ScoopResult.rows`` (the CSV's columns less
#: ``phase``), and the slices this module reads.
_ROW_COLUMN = {name: i for i, name in enumerate(c for c in TIMESERIES_COLUMNS if c != "phase")}
_ATTRACTOR_XYZ = slice(_ROW_COLUMN["att_x_m"], _ROW_COLUMN["att_z_m"] + 1)
_COMMAND_XYZ = slice(_ROW_COLUMN["cmd_x_m"], _ROW_COLUMN["cmd_z_m"] + 1)
_MEASURED_XYZ = slice(_ROW_COLUMN["meas_x_m"], _ROW_COLUMN["meas_z_m"] + 1)
_MEASURED_ROTVEC = slice(_ROW_COLUMN["meas_rx_rad"], _ROW_COLUMN["meas_rz_rad"] + 1)
_FORCE_X, _FORCE_Z = _ROW_COLUMN["fx_n"], _ROW_COLUMN["fz_n"]


def scoop_part(local: np.ndarray, geometry: ScoopGeometry) -> str:
    """The part of the scoop a contact point belongs to.

    Args:
        local: the point in the scoop (tip) frame (m).
        geometry: the scoop's dimensions.

    Returns:
        One of :data:`PARTS`.
    """
    x, y, z = (float(v) for v in local)
    slack = 2 * geometry.thickness_m
    if x > -EDGE_DEPTH_M and abs(z) < 0.01:
        return "edge"
    if z > geometry.wall_height_m + slack:
        return "handle"
    if x < -geometry.length_m + slack:
        return "back"
    if abs(y) > geometry.width_m / 2 - slack:
        return "side"
    # The bottom plate spans z in [-thickness, 0]: grains resting inside touch it at z ~ 0.
    return "bottom_under" if z < -geometry.thickness_m / 2 else "bottom_inside"


def loads_by_part(
    client: int, arm: int, link: int, tip_pose: np.ndarray, geometry: ScoopGeometry
) -> dict[str, np.ndarray]:
    """The normal forces of every contact on the scoop (grains, box, obstacles), summed per part
    (world frame, N).

    Args:
        client: PyBullet physics client id.
        arm: body id of the arm.
        link: the scoop's link index.
        tip_pose: 4x4 world pose of the scoop (tip) frame.
        geometry: the scoop's dimensions.

    Returns:
        Part name -> force (3,), every part of :data:`PARTS` present.
    """
    loads = {part: np.zeros(3) for part in PARTS}
    R, tip = tip_pose[:3, :3], tip_pose[:3, 3]
    for contact in p.getContactPoints(bodyA=arm, linkIndexA=link, physicsClientId=client):
        local = R.T @ (np.asarray(contact[5]) - tip)
        # contactNormalOnB points from B towards A (the scoop): the push on the scoop.
        loads[scoop_part(local, geometry)] += contact[9] * np.asarray(contact[7])
    return loads


@dataclass(frozen=True)
class GrainContact:
    """One grain's push on the scoop in one period, and what the grain itself rests on.

    Attributes:
        grain: the grain's body id.
        part: the part of the scoop it touches (:data:`PARTS`).
        local_m: the contact point in the scoop (tip) frame (m).
        normal_n: the contact's normal force (N).
        support_n: the summed normal force of the grain's other contacts (other grains, the box,
            obstacles; N): what the grain is held by when it pushes on the scoop.
        support_count: how many other contacts the grain has.
        on_box: whether one of them is the box or an obstacle (a body that is not a grain).
        speed_m_s: the grain's speed (m/s): a stone wedged against the edge stands still.
        spin_rad_s: how fast it turns (rad/s): a stone the edge rolls aside turns.
    """

    grain: int
    part: str
    local_m: tuple[float, float, float]
    normal_n: float
    support_n: float
    support_count: int
    on_box: bool
    speed_m_s: float
    spin_rad_s: float


def grain_contacts(
    client: int,
    arm: int,
    link: int,
    tip_pose: np.ndarray,
    geometry: ScoopGeometry,
    grains: set[int],
) -> list[GrainContact]:
    """Every contact on the scoop, each with what its grain rests on (contacts between the
    grain and anything but the arm).

    Args:
        client, arm, link, tip_pose, geometry: as for :func:`loads_by_part`.
        grains: body ids of the bed's grains (any other body is the box or an obstacle).

    Returns:
        One :class:`GrainContact` per contact point on the scoop.
    """
    R, tip = tip_pose[:3, :3], tip_pose[:3, 3]
    contacts = []
    support: dict[int, tuple[float, int, bool, float, float]] = {}
    for contact in p.getContactPoints(bodyA=arm, linkIndexA=link, physicsClientId=client):
        grain = contact[2]
        if grain not in support:
            others = [
                c for c in p.getContactPoints(bodyA=grain, physicsClientId=client) if c[2] != arm
            ]
            on_box = any(c[2] not in grains for c in others)
            linear, angular = p.getBaseVelocity(grain, physicsClientId=client)
            support[grain] = (
                sum(c[9] for c in others),
                len(others),
                on_box,
                float(np.linalg.norm(linear)),
                float(np.linalg.norm(angular)),
            )
        local = R.T @ (np.asarray(contact[5]) - tip)
        support_n, count, on_box, speed, spin = support[grain]
        contacts.append(
            GrainContact(
                grain,
                scoop_part(local, geometry),
                (float(local[0]), float(local[1]), float(local[2])),
                float(contact[9]),
                float(support_n),
                count,
                on_box,
                speed,
                spin,
            )
        )
    return contacts


def replay_parser(description: str) -> argparse.ArgumentParser:
    """The command line of a tool that replays scoops of a config: the config, ``--condition``
    and ``--set`` (the tool adds which trials and what to record).

    Args:
        description: the tool's one-line description.

    Returns:
        The parser, to add the tool's own options to.
    """
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("config", help="experiment YAML (its backend must be the simulator)")
    parser.add_argument("--condition", type=int, default=0, help="condition index")
    parser.add_argument(
        "--set",
        dest="sets",
        action="append",
        default=[],
        help="override a config value, as excavate run's --set (repeatable)",
    )
    return parser


def main(argv: list[str] | None = None) -> None:
    """Replay one scoop of a config and print where its load sat."""
    parser = replay_parser(__doc__.splitlines()[0])
    parser.add_argument("--trial", type=int, default=0)
    parser.add_argument(
        "--series",
        type=Path,
        default=None,
        help="also write the scoop's loads per part, period by period, to this CSV",
    )
    parser.add_argument(
        "--grains",
        type=Path,
        default=None,
        help="also write every grain contact on the scoop in the 0.1 s before its P-stop (or "
        "peak load, or --at-s) to this CSV, and print the grains that carry the edge then",
    )
    parser.add_argument(
        "--at-s",
        type=float,
        default=None,
        help="with --grains: the 0.1 s before this scoop time instead (to compare a scoop that "
        "stopped with the same scoop under another setting at the same moment)",
    )
    parser.add_argument(
        "--freeze-attractor-at-s",
        type=float,
        default=None,
        help="hold the controller's attractor still from this scoop time on (RAIC's or, for "
        "impedance control, the plan's), end the replay --hold-s after it and print how the tip "
        "comes to rest against the spring",
    )
    parser.add_argument(
        "--hold-s",
        type=float,
        default=1.5,
        help="with --freeze-attractor-at-s: how long the attractor is held (s; default 1.5)",
    )
    args = parser.parse_args(argv)
    if args.at_s is not None and args.grains is None:
        parser.error("--at-s needs --grains")
    if args.freeze_attractor_at_s is not None and (
        args.freeze_attractor_at_s <= 0 or args.hold_s <= 0
    ):
        parser.error("--freeze-attractor-at-s and --hold-s must be positive")

    from excavate.backends import make_backend
    from excavate.backends.base import Backend
    from excavate.backends.sim.backend import SimBackend
    from excavate.config.loader import load_experiment
    from excavate.control.loop import HeldAttractorPolicy, run_scoop
    from excavate.runner import default_cache_dir, plan_for, scoop_setup, scoop_tasks

    loaded = load_experiment(args.config, args.sets)
    experiment = loaded.experiment
    condition = experiment.conditions[args.condition]
    task = next(
        t
        for t in scoop_tasks(experiment)
        if t.condition_index == args.condition and t.trial == args.trial
    )
    trajectory = plan_for(condition, task, Backend.control_period_s)
    setup = scoop_setup(condition, task, trajectory)
    policy = None
    if args.freeze_attractor_at_s is not None:
        hold_from = int(round(args.freeze_attractor_at_s / Backend.control_period_s))
        if hold_from >= len(trajectory.t_s):
            parser.error(
                f"--freeze-attractor-at-s {args.freeze_attractor_at_s:g} is after the scoop's "
                f"end ({trajectory.t_s[-1]:.2f} s)"
            )
        policy = HeldAttractorPolicy(condition.controller, hold_from)
        trajectory = _plan_until(trajectory, hold_from, args.hold_s)
    backend = make_backend(
        experiment.backend,
        loaded.terrains[condition.name],
        condition.limits,
        condition.scoop.surface_z_m,
        default_cache_dir(),
    )
    if not isinstance(backend, SimBackend):
        raise SystemExit("the config's backend is not the simulator")
    samples: list[tuple[float, bool, np.ndarray, dict[str, np.ndarray], np.ndarray]] = []
    grain_samples: list[list[GrainContact]] = []

    def record(sim: SimBackend) -> None:
        observation = sim.read()
        wrist = sim.raw_wrench[:3]
        sensed = observation.wrench[:3]
        samples.append((observation.t_s, observation.pstop, wrist, sim.loads_by_part(), sensed))
        if args.grains is not None:
            grain_samples.append(sim.grain_contacts())

    backend.period_hook = record
    backend.connect()
    try:
        result = run_scoop(backend, condition, trajectory, setup, policy=policy)
        sizes_m = backend.grain_sizes_m()
    finally:
        backend.disconnect()
    # The scoop's own periods: after the last reset of the clock (prepare_scoop sets t = 0).
    clock = [s[0] for s in samples]
    first = max(i for i in range(len(clock)) if i == 0 or clock[i] < clock[i - 1])
    scoop = samples[first:]
    stops = [i for i, s in enumerate(scoop) if s[1]]
    if stops:  # what follows a P-stop is the hold and the withdrawal, not the scoop
        scoop = scoop[: stops[0] + 1]
    if args.series is not None:
        write_series(args.series, scoop)
    total = np.array([np.linalg.norm(sum(s[3].values())) for s in scoop])
    at = stops[0] if stops else int(np.argmax(total))
    window = scoop[max(at - 9, 0) : at + 1]
    label = "P-stop" if stops else "peak load"
    print(f"{condition.name}, trial {task.trial}: P-stop {result.pstop}")
    print(f"at the {label}, t = {scoop[at][0]:.2f} s (20 ms means, world frame, N):")
    wrist = np.mean([s[2] for s in window], axis=0)
    print(f"  {'wrist force':14s} {np.round(wrist, 1).tolist()} (normal and friction)")
    for part in PARTS:
        mean = np.mean([s[3][part] for s in window], axis=0)
        print(f"  {part:14s} {np.round(mean, 1).tolist()}")
    print("mean magnitude per part from the scoop's first second to its end or P-stop (N):")
    late = [s for s in scoop if s[0] >= 1.0]
    for part in PARTS:
        magnitude = np.mean([np.linalg.norm(s[3][part]) for s in late]) if late else 0.0
        print(f"  {part:14s} {magnitude:.1f}")
    if len(late) > 20:
        _print_period_to_period(late)
    if args.grains is not None:
        periods = grain_samples[first:][: len(scoop)]
        if args.at_s is not None:  # the nearest period (the clock is a sum of 2 ms steps)
            at = int(np.argmin(np.abs(np.array([s[0] for s in scoop]) - args.at_s)))
        start = max(at - GRAIN_WINDOW_PERIODS + 1, 0)
        window_t = [s[0] for s in scoop[start : at + 1]]
        write_grains(args.grains, window_t, periods[start : at + 1], sizes_m)
        _print_edge_grains(window_t, periods[start : at + 1], sizes_m, result.rows)
    if args.freeze_attractor_at_s is not None:
        _print_hold(result.rows, hold_from, condition.scoop.surface_z_m)


def _plan_until(trajectory: Trajectory, hold_from: int, hold_s: float) -> Trajectory:
    """The plan's first samples: up to ``hold_s`` after sample ``hold_from``, less the hold on
    the plan's last sample that ``run_scoop`` adds (``SETTLE_S``), so that the replay ends
    ``hold_s`` (or, for a short hold, ``SETTLE_S``) after the freeze."""
    extra = int(round(max(hold_s - SETTLE_S, 0.0) / CONTROL_PERIOD_S))
    m = min(hold_from + extra + 1, len(trajectory.t_s))
    return Trajectory(
        t_s=trajectory.t_s[:m],
        poses=trajectory.poses[:m],
        phase_index=trajectory.phase_index[:m],
        rpy_rad=trajectory.rpy_rad[:m],
        phase_start_s=dict(trajectory.phase_start_s),
    )


def hold_windows(rows: np.ndarray, hold_from: int, surface_z_m: float) -> list[dict[str, float]]:
    """The tip around and after the freeze, in 0.1 s windows (``HOLD_WINDOW_PERIODS``).

    Args:
        rows: a scoop's (n, 31) time series (``ScoopResult.rows``: t, then plan, attractor,
            command and measured pose as [xyz, rotvec], then the wrench).
        hold_from: the period from which the attractor was held.
        surface_z_m: the bed's surface height.

    Returns:
        Per window: its start ``t_s``, the tip's speed along x (``tip_speed_x_mm_s``, from the
        window's first to its last period) and its depth below the surface at the window's end
        (``depth_cm``), the attractor ahead of the command along x and above it along z at the
        end (the spring's stretch, ``spring_x_cm``, ``spring_z_cm``), and the window's mean
        wrench (``force_x_n``, ``force_z_n``).
    """
    windows = []
    first = max(hold_from - HOLD_WINDOWS_BEFORE * HOLD_WINDOW_PERIODS, 0)
    for start in range(first, len(rows) - 1, HOLD_WINDOW_PERIODS):
        end = min(start + HOLD_WINDOW_PERIODS, len(rows) - 1)
        tip, attractor = rows[end, _MEASURED_XYZ], rows[end, _ATTRACTOR_XYZ]
        command = rows[end, _COMMAND_XYZ]
        duration_s = rows[end, 0] - rows[start, 0]
        windows.append(
            {
                "t_s": float(rows[start, 0]),
                "tip_speed_x_mm_s": float(
                    (tip[0] - rows[start, _MEASURED_XYZ][0]) / duration_s * 1e3
                ),
                "depth_cm": float((surface_z_m - tip[2]) * 1e2),
                "spring_x_cm": float((attractor[0] - command[0]) * 1e2),
                "spring_z_cm": float((attractor[2] - command[2]) * 1e2),
                "force_x_n": float(np.mean(rows[start:end, _FORCE_X])),
                "force_z_n": float(np.mean(rows[start:end, _FORCE_Z])),
            }
        )
    return windows


def scoop_point_speed_m_s(
    rows: np.ndarray, start_s: float, end_s: float, local_m: tuple[float, float, float]
) -> float:
    """How fast a point of the scoop moved from ``start_s`` to ``end_s``: beside a grain's own
    speed, whether the grain goes with the part of the scoop that touches it.

    Args:
        rows: the scoop's (n, 31) time series (``ScoopResult.rows``; it reads the measured
            pose, ``meas_*``).
        start_s, end_s: the interval (scoop time, s); ``end_s`` after ``start_s``.
        local_m: the point in the scoop (tip) frame at both times (m).

    Returns:
        The distance it moved over the interval's length (m/s): the tip's own speed for
        ``(0, 0, 0)``; the swivel adds to it towards the edge's ends.
    """
    first, last = np.searchsorted(rows[:, 0], [start_s, end_s]).clip(max=len(rows) - 1)
    point = np.asarray(local_m, dtype=float)
    at = [
        Rotation.from_rotvec(rows[k, _MEASURED_ROTVEC]).apply(point) + rows[k, _MEASURED_XYZ]
        for k in (first, last)
    ]
    return float(np.linalg.norm(at[1] - at[0]) / (rows[last, 0] - rows[first, 0]))


def _print_hold(rows: np.ndarray, hold_from: int, surface_z_m: float) -> None:
    """How the tip went on after the attractor was held (``hold_windows``)."""
    print(f"the attractor held from t = {hold_from * CONTROL_PERIOD_S:.2f} s:")
    print("  t (s)  tip x (mm/s)  depth (cm)  spring x, z (cm)  force x, z (N)")
    for w in hold_windows(rows, hold_from, surface_z_m):
        print(
            f"  {w['t_s']:5.2f}  {w['tip_speed_x_mm_s']:12.2f}  {w['depth_cm']:10.2f}  "
            f"{w['spring_x_cm']:7.2f} {w['spring_z_cm']:7.2f}  "
            f"{w['force_x_n']:7.1f} {w['force_z_n']:6.1f}"
        )


def write_series(path: Path, samples: list) -> None:
    """Write a scoop's loads period by period: the wrist's force and each part's normal force.

    Args:
        path: the CSV to write (columns ``t_s``, ``wrist_{x,y,z}_n`` and ``<part>_{x,y,z}_n``,
            world frame).
        samples: ``(t_s, pstop, wrist force, {part: normal force}, sensed force)`` per period.
    """
    header = ["t_s", "pstop"] + [f"{name}_{axis}_n" for name in ("wrist", *PARTS) for axis in "xyz"]
    with path.open("w", newline="") as out:
        writer = csv.writer(out)
        writer.writerow(header)
        for t_s, pstop, wrist, parts, _ in samples:
            values = np.concatenate([wrist, *(parts[part] for part in PARTS)])
            writer.writerow([f"{t_s:.3f}", int(pstop), *(f"{v:.3f}" for v in values)])


def write_grains(
    path: Path, times_s: list[float], periods: list[list[GrainContact]], sizes_m: dict[int, float]
) -> None:
    """Write every grain contact on the scoop, period by period.

    Args:
        path: the CSV to write (one row per contact: time, grain, its size, the part, the point in
            the scoop frame, the normal force and what the grain rests on).
        times_s: each period's time.
        periods: each period's contacts (:func:`grain_contacts`).
        sizes_m: grain body id -> its largest extent (m).
    """
    with path.open("w", newline="") as out:
        writer = csv.writer(out)
        writer.writerow(
            ["t_s", "grain", "size_mm", "part", "x_mm", "y_mm", "z_mm", "normal_n"]
            + ["support_n", "support_count", "on_box", "speed_mm_s", "spin_rad_s"]
        )
        for t_s, contacts in zip(times_s, periods, strict=True):
            for c in contacts:
                writer.writerow(
                    [f"{t_s:.3f}", c.grain, f"{sizes_m.get(c.grain, 0.0) * 1e3:.1f}", c.part]
                    + [f"{v * 1e3:.1f}" for v in c.local_m]
                    + [f"{c.normal_n:.3f}", f"{c.support_n:.3f}", c.support_count, int(c.on_box)]
                    + [f"{c.speed_m_s * 1e3:.1f}", f"{c.spin_rad_s:.3f}"]
                )


def edge_load_per_grain(contacts: list[GrainContact]) -> dict[int, float]:
    """The normal force each grain puts on the cutting edge (N), summed over its contact points."""
    loads: dict[int, float] = {}
    for c in contacts:
        if c.part == "edge":
            loads[c.grain] = loads.get(c.grain, 0.0) + c.normal_n
    return loads


def _print_edge_grains(
    times_s: list[float],
    periods: list[list[GrainContact]],
    sizes_m: dict[int, float],
    rows: np.ndarray,
) -> None:
    """The grains that carry the edge at the window's end, how their load came, and how fast
    they and the edge where they touch it moved."""
    if not periods:
        return
    moved = len(times_s) > 1
    if moved:
        tip_mm_s = scoop_point_speed_m_s(rows, times_s[0], times_s[-1], (0.0, 0.0, 0.0)) * 1e3
        print(f"the tip moved at {tip_mm_s:.1f} mm/s over the window")
    last = periods[-1]
    edge = edge_load_per_grain(last)
    total = sum(edge.values())
    print(f"grains on the cutting edge at t = {times_s[-1]:.3f} s ({total:.1f} N on the edge):")
    history = [edge_load_per_grain(contacts) for contacts in periods]
    for grain, load in sorted(edge.items(), key=lambda item: -item[1])[:EDGE_GRAINS_SHOWN]:
        points = [c for c in last if c.grain == grain and c.part == "edge"]
        y_mm = np.mean([c.local_m[1] for c in points]) * 1e3
        z_mm = np.mean([c.local_m[2] for c in points]) * 1e3
        # How long it has pressed on the edge: periods back to the first without it.
        touching = 0
        for loads in reversed(history):
            if grain not in loads:
                break
            touching += 1
        back = min(len(history), EARLIER_PERIODS + 1)
        earlier_n = history[-back].get(grain, 0.0)
        c = points[0]
        period_ms = CONTROL_PERIOD_S * 1e3
        edge_there = ""
        if moved:
            edge_m_s = scoop_point_speed_m_s(rows, times_s[0], times_s[-1], c.local_m)
            edge_there = f"; the edge there {edge_m_s * 1e3:.1f} mm/s"
        print(
            f"  grain {grain} ({sizes_m.get(grain, 0.0) * 1e3:.0f} mm): {load:.1f} N at y "
            f"{y_mm:+.0f} mm, z {z_mm:+.0f} mm; {(back - 1) * period_ms:.0f} ms before "
            f"{earlier_n:.1f} N; on the edge {touching * period_ms:.0f} ms"
            f"{' or more' if touching == len(history) else ''}; held by {c.support_count} contacts, "
            f"{c.support_n:.1f} N{', one on the box' if c.on_box else ''}; moving at "
            f"{c.speed_m_s * 1e3:.1f} mm/s, turning at {c.spin_rad_s:.2f} rad/s{edge_there}"
        )


def _print_period_to_period(samples: list) -> None:
    """How |F| of the wrist's reading of the instant and of the sensor's changes per period."""
    print("|F| from one 2 ms period to the next, from the first second on (N):")
    for label, index in (("of the instant", 2), ("sensor", 4)):
        load = np.array([np.linalg.norm(s[index]) for s in samples])
        mean_20ms = np.convolve(load, np.ones(10) / 10, mode="same")
        deviation = (load - mean_20ms)[10:-10]
        alternation = float(np.corrcoef(deviation[:-1], deviation[1:])[0, 1])
        print(
            f"  {label:14s} median {np.median(load):.1f}, change per period (std) "
            f"{np.std(np.diff(load)):.1f}, lag-1 autocorrelation about the 20 ms mean "
            f"{alternation:+.2f}"
        )


if __name__ == "__main__":
    main()
