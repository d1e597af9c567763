"""The stiff push: what a terrain preset's bed resists along the paper's planned tip path.

The planned scoop (``plan_scoop``) is commanded pose by pose under the simulator's stiff position
tracking (the ideal servo, ``servo_lookahead_s: null``: no servoL lag, so the phases line up with
the plan; rigid joints, ``joint_stiffness_nm_per_rad: null``, so the tip keeps to it under load),
with no controller and the P-stop off, through the penetrate and drag phases. The load
is the wrist force norm as the controller would read it. It measures the bed, not a method, so it
is the probe for choices about the bed itself (docs/fidelity.md, session 3: the patch margin and
grain freezing were chosen with it):

    python -m excavate.backends.sim.probe slate --margin-m 0.1 0.2 --trials 0 1
    python -m excavate.backends.sim.probe slate --margin-m 0.2 --activation-m none 0.2

``--speed-scale`` pushes the same path slower or faster: the penetrate and drag speeds times the
factor, and for the primitives their swivel and twist frequencies too, so that the scoop takes
the same poses at the same places along its path, only sooner or later. A bed without rate
dependence meets the same loads at every scale (docs/fidelity.md, session 12).
``--physics-step-s``, ``--solver-iterations``, ``--no-friction-anchors``, ``--friction-erp`` and
``--warm-starting-factor`` set the engine (``--bed-solver-iterations``: the beds' pour, so that
pushes at several iteration counts meet the same grains), and ``--scoop-wall-front-height-m`` the
scoop's taper (0: walls from nothing at the lip to the default 4 cm at the heel, the tapered scoop
of docs/fidelity.md's sessions 14-15). A granular bed's drag should not depend on the speed at these
rates (docs/fidelity.md, session 9)::

    python -m excavate.backends.sim.probe gravel --trials 0 --pds-only \
        --speed-scale 1 0.25

Each push also prints the penetration's load by the tip's depth below the bed's nominal surface,
in 1 cm bins: how soon the bed resists the blade going in (docs/fidelity.md, session 17).

``--creep-n`` pushes the blade along the penetration's line with a constant force instead (a
damper-only admittance with the paper's B, capped at the plan's penetration speed) and reads how
fast the tip goes in over the push's second half: a bed that holds the blade brings it to rest,
one that gives way lets it creep in (docs/fidelity.md, session 17)::

    python -m excavate.backends.sim.probe gravel --trials 0 --creep-n 20 40 --creep-s 3

``--creep-swivel`` pushes each force on the same bed straight and then swinging with the paper's
best swivel (eq. 2, 3 pi/16 at 0.5 Hz about the vertical through the tip; other frequencies if
given, ``--creep-swivel 0.25 0.5``): the paper's oscillations break the jams, so a faithful bed
lets the swinging blade in faster under the same push. Each push also says whether a run's
protective stop (60 N, 10 Nm, the backend's lag and debounce) would have tripped on its loads
(docs/fidelity.md, session 20). ``--creep-s 4`` makes the second half one whole swing at 0.5 Hz::

    python -m excavate.backends.sim.probe gravel --trials 0 1 2 3 --creep-n 20 40 --creep-s 4 \
        --creep-swivel --scoop-wall-front-height-m 0

``--creep-along drag`` first penetrates stiffly to the plan's depth and then pushes along the
drag, level at depth, the phase in which a run's RAIC holds the blade at a load under the
P-stop's (docs/fidelity.md, session 25). The stiff penetration loads the grains ahead past the
push first; ``--creep-along penetrate_then_drag`` instead pushes down the penetration with the
same force and time and then drags from where the blade rested, as deep as the push took it, as a
run's RAIC blade does; with ``--creep-press-n`` the drag also presses the blade down with a
constant force (a damper on the vertical too) instead of holding it level, so that it rides up
or sinks as a run's compliant blade can, and with ``--creep-run-in-m`` the drag's first
centimetres are driven at the drag's speed before the push takes over (a blade already moving).
``--depth-m`` sets the plan's depth for every push (the drag at 3 cm: where a run's lagging blade
drags)::

    python -m excavate.backends.sim.probe gravel --trials 0 --creep-n 40 --creep-s 4 \
        --creep-along drag --depth-m 0.03 --scoop-wall-front-height-m 0

``--arm`` keeps a run's arm instead of the ideal servo and rigid joints: the servoL model
(``--servo-lookahead-s``, ``--servo-gain``) and the joints' compliance, so that a push meets the
bed through the arm a run's controller drives; ``--approach-stop-force-n`` guards the descent
onto the start pose as a run's can (docs/fidelity.md, session 26)::

    python -m excavate.backends.sim.probe gravel --trials 0 1 --creep-n 40 --creep-s 4 \
        --creep-along penetrate_then_drag --arm --servo-lookahead-s 0.03 --servo-gain 2000

``--hold-s`` penetrates (PDS) and then holds the last pose that long: a real jam keeps its load
when the blade stops, so the load during the hold shows whether the bed creeps away from a
stalled scoop (docs/fidelity.md, session 11)::

    python -m excavate.backends.sim.probe gravel --trials 0 1 --hold-s 3
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydantic import ValidationError

from excavate.argtypes import positive_float
from excavate.backends.base import ScoopSetup
from excavate.config.experiment import (
    PAPER_BEST_PRIMITIVES,
    ImpedanceConfig,
    PrimitivesConfig,
    PStopLimits,
    ScoopConfig,
)
from excavate.config.loader import load_terrain
from excavate.config.sim import CONTROL_PERIOD_S, SimBackendConfig
from excavate.geometry import rot_z
from excavate.protective_stop import ProtectiveStop
from excavate.trajectory import PHASES, Trajectory, plan_scoop
from excavate.trajectory.primitives import oscillation_rad

from .backend import SimBackend

#: Width of the penetration's depth bins (m): a centimetre, under the smallest gravel grain.
DEPTH_BIN_M = 0.01
#: The paper's scoop (the ``ScoopConfig`` defaults: start (0.40, -+0.08), depth 0.07 m, drag
#: 0.25 m, attack 5 pi/6) and its best primitives.
PAPER_SCOOP = ScoopConfig()
#: Far above any load: the push is never stopped.
NO_PSTOP = PStopLimits(force_n=1000.0, torque_nm=200.0)


@dataclass(frozen=True)
class PushResult:
    """One push.

    Attributes:
        grains: grains in the bed.
        penetrate_median_n, drag_median_n: median wrist force norm in each phase (None if the
            phase has no samples, as the drag of a full dive).
        penetrate_peak_n: highest force norm in the penetration.
        penetrate_by_depth_n: (depth, median force norm) of the penetration's samples whose
            measured tip is between ``depth - DEPTH_BIN_M`` and ``depth`` below the bed's
            nominal surface, one entry per bin the tip reached (the load as the blade goes in).
        simulated_s: pushed time (penetrate and drag).
        wall_s: wall time of the push itself, the bed's restore excluded.
    """

    grains: int
    penetrate_median_n: float | None
    drag_median_n: float | None
    penetrate_peak_n: float | None
    penetrate_by_depth_n: tuple[tuple[float, float], ...]
    simulated_s: float
    wall_s: float


def _prepared_plan(
    backend: SimBackend, trial: int, plan: PrimitivesConfig, scoop: ScoopConfig
) -> Trajectory:
    """The planned scoop of trial ``trial`` (start point ``trial % 2``), its bed prepared."""
    start = scoop.start_points_m[trial % len(scoop.start_points_m)]
    traj = plan_scoop(scoop, plan, start)
    backend.prepare_scoop(ScoopSetup(traj.poses[0], trial, trial, "probe", traj.region_xy_m()))
    return traj


def stiff_push(
    backend: SimBackend,
    trial: int,
    plan: PrimitivesConfig,
    scoop: ScoopConfig = PAPER_SCOOP,
) -> PushResult:
    """Push the planned tip path of trial ``trial`` (start point ``trial % 2``, bed variant).

    Args:
        backend: a connected simulator backend (its limits should never trip, see NO_PSTOP; with
            ``servo_lookahead_s: null`` and ``joint_stiffness_nm_per_rad: null``, as ``main`` builds
            it, for the bed's own loads).
        trial: trial index: start point and bed variant, as in a run.
        plan: the primitives pushed (``PrimitivesConfig()``: plain PDS).
        scoop: the scoop geometry.

    Returns:
        The loads of the penetrate and drag phases.
    """
    traj = _prepared_plan(backend, trial, plan, scoop)
    forces, phases, depths = [], [], []
    started = time.perf_counter()
    for i in range(len(traj.t_s)):
        phase = traj.phase_at(i)
        if phase not in ("penetrate", "drag"):
            break
        backend.command(traj.poses[i])
        observation = backend.read()
        forces.append(float(np.linalg.norm(observation.wrench[:3])))
        depths.append(backend.surface_z_m - float(observation.pose[2, 3]))
        phases.append(phase)
    wall = time.perf_counter() - started
    f, ph = np.array(forces), np.array(phases)

    def median(name: str) -> float | None:
        part = f[ph == name]
        return float(np.median(part)) if len(part) else None

    pen = f[ph == "penetrate"]
    return PushResult(
        grains=backend.grain_count,
        penetrate_median_n=median("penetrate"),
        drag_median_n=median("drag"),
        penetrate_peak_n=float(pen.max()) if len(pen) else None,
        penetrate_by_depth_n=load_by_depth(pen, np.array(depths)[ph == "penetrate"]),
        simulated_s=len(f) * CONTROL_PERIOD_S,
        wall_s=wall,
    )


def load_by_depth(
    forces_n: np.ndarray, depths_m: np.ndarray, bin_m: float = DEPTH_BIN_M
) -> tuple[tuple[float, float], ...]:
    """The median load per depth bin: how the bed's resistance grows as the blade goes in.

    Args:
        forces_n: (N,) force norm per sample.
        depths_m: (N,) tip depth below the bed's nominal surface per sample (negative above it).
        bin_m: bin width; bin ``k`` holds the depths in ``((k - 1) bin_m, k bin_m]``.

    Returns:
        ``(k bin_m, median force)`` for every bin ``k >= 1`` holding a sample, shallowest first.
        Samples at or above the surface are left out.
    """
    # Rounded first so that a depth on a bin's edge (0.07 / 0.01 = 7.000000000000001) stays in it.
    bins = np.ceil(np.round(depths_m / bin_m, 9)).astype(int)
    return tuple(
        (float(k * bin_m), float(np.median(forces_n[bins == k])))
        for k in np.unique(bins[bins >= 1])
    )


#: The creep push's damping (N s/m): the paper's linear impedance damping B.
CREEP_DAMPING_NS_PER_M = ImpedanceConfig().damping_linear_ns_m
#: The lines a creep push can go along (``creep_push``'s ``along``).
CREEP_LINES = ("penetrate", "drag", "penetrate_then_drag")
#: How the probe's printout names each line.
CREEP_LINE_WORDS = {
    "penetrate": "along the penetration",
    "drag": "along the drag",
    "penetrate_then_drag": "down the penetration, then along the drag",
}


@dataclass(frozen=True)
class CreepResult:
    """A blade pushed along one line (``creep_push``'s ``along``) by a constant force.

    Attributes:
        force_n: the push.
        load_n: median load against the push over the push's second half.
        speed_mm_s: mean speed of the measured tip along the line over the second half: how
            fast the bed lets the blade on under the push (about 0 where a bed holds it).
        depth_m: the tip's depth below the bed's nominal surface at the end.
        reached_line_end: True if the push ended early, at the line's end (the plan's
            penetration depth, or the end of its drag).
        norm_median_n, norm_peak_n: median and highest norm of the force the wrist reads over
            the second half (a swinging blade is also loaded across the line).
        pstop_s: when a protective stop fed the push's wrenches (``creep_push``'s ``pstop``)
            would have tripped, from the push's start; None if it would not have, or none was fed.
    """

    force_n: float
    load_n: float
    speed_mm_s: float
    depth_m: float
    reached_line_end: bool
    norm_median_n: float
    norm_peak_n: float
    pstop_s: float | None = None


def creep_push(
    backend: SimBackend,
    trial: int,
    force_n: float,
    duration_s: float,
    scoop: ScoopConfig = PAPER_SCOOP,
    swivel: PrimitivesConfig | None = None,
    pstop: ProtectiveStop | None = None,
    along: str = "penetrate",
    press_n: float | None = None,
    run_in_m: float = 0.0,
) -> CreepResult:
    """Push the blade along a line of the plan with a constant force, and read its creep.

    The command advances along the line at ``(force_n - load) / CREEP_DAMPING_NS_PER_M`` (capped
    at the plan's speed on that line; never back along the penetration), the load being the wrist
    force against the line, with the line's start orientation held: a damper-only admittance,
    the impedance controller of a run with its spring replaced by a constant push. A bed that
    holds the blade brings it to rest under a load equal to the push; a bed that gives way lets
    it in at a speed that grows with the push. Ideal servo and rigid joints (as
    :func:`stiff_push`) put the tip on the command.

    The lines (``along``, CREEP_LINES; docs/fidelity.md, session 25 for the drag's):

    - ``"penetrate"``: from the plan's start down the penetration's line.
    - ``"drag"``: the plan's penetration is first commanded pose by pose (stiffly, to its full
      depth, as :func:`penetrate_and_hold` does), then the push goes along the drag, level at
      depth. The stiff penetration leaves the blade loaded along the drag too (it goes in
      towards the drag), often past the push, so along the drag the command may also go back,
      at up to the drag's speed: the blade backs off until the load equals the push. The grains
      ahead were then loaded past the push first, which a granular bed remembers.
    - ``"penetrate_then_drag"``: first the same push along the penetration's line, for the
      same time (straight, unwatched, not read); then from where that left the blade, the push
      along the drag's direction (level, for the drag's length, backing off as for ``"drag"``):
      the drag of a blade that went only as deep as the push took it, as a run's RAIC
      blade does, the bed never loaded past the push.

    With ``swivel``, the blade also swings about the vertical through its tip as the paper's
    swivel does (eq. 2: yaw ``heading + A sin(2 pi f t)``, t from the push's start), so that the
    same push can be read straight and swinging: a bed whose jams the oscillation breaks (the
    paper's claim) lets the swinging blade in faster under the same force.

    Args:
        backend: a connected simulator backend, built as for :func:`stiff_push`.
        trial: trial index: start point and bed variant, as in a run.
        force_n: the constant push along the line (N).
        duration_s: how long to push; the push ends early at the line's end.
        scoop: the scoop geometry, penetration and drag.
        swivel: its ``swivel_amplitude_rad`` and ``swivel_frequency_hz`` swing the blade (the
            other fields are not used); None (or a zero amplitude) pushes straight.
        pstop: a protective stop (a run's, but at limits of its own) that reads the tool's raw
            wrench each period of the push, as the backend's does, from an estimate settled on
            what came before it (the hold before a penetration's push, the penetration before
            a drag's); it only records when it would have tripped, and the push goes on.
        along: the line pushed along, one of CREEP_LINES.
        press_n: along the drag, also press the blade down with this constant force, through
            the same damper on the vertical (the bed's push up against it; the speed capped at
            the drag's), so that the blade finds its depth as a run's compliant one does, rather
            than being held level; None: level.
        run_in_m: along the drag, first drive the blade this far at the drag's speed whatever
            the load (stiffly, as a run's moving blade is), and only then push with ``force_n``,
            never backing off: whether a blade already moving keeps going under a push that
            holds one started from rest. 0: no run-in.

    Returns:
        The load, the tip's speed along the line over the push's second half, and the depth.

    Raises:
        ValueError: ``duration_s`` is too short for a second half of two periods, ``along`` is
            not one of CREEP_LINES, the plan has no drag to push along, or ``press_n`` or
            ``run_in_m`` is given for a push along the penetration.
    """
    periods = int(round(duration_s / CONTROL_PERIOD_S))
    if periods < 4:
        raise ValueError(f"a creep push of {duration_s} s is under 4 control periods")
    if along not in CREEP_LINES:
        raise ValueError(f"a creep push goes along one of {CREEP_LINES}, not {along!r}")
    if along == "penetrate" and (press_n is not None or run_in_m > 0.0):
        raise ValueError("a creep push presses the blade down or runs it in only along the drag")
    if along != "penetrate" and scoop.drag_length_m <= 0.0:
        raise ValueError("a creep push along the drag needs a plan with a drag (drag_length_m > 0)")
    traj = _prepared_plan(backend, trial, PrimitivesConfig(), scoop)
    start, penetration_m = _plan_line(traj, "penetrate")
    down_only = (0.0, scoop.penetrate_speed_m_s)
    if along == "penetrate":
        return _push_along(
            backend, start, penetration_m, force_n, periods, down_only, swivel, pstop
        )[0]
    # After a run-in the blade is moving: it may slow down to rest, not back off.
    back_or_on = (0.0 if run_in_m > 0.0 else -scoop.drag_speed_m_s, scoop.drag_speed_m_s)
    drag_start, drag_m = _plan_line(traj, "drag")
    if along == "drag":
        first_drag = int(np.flatnonzero(traj.phase_index == PHASES.index("drag"))[0])
        for pose in traj.poses[:first_drag]:
            backend.command(pose)
    else:  # penetrate_then_drag: the drag starts where the push along the penetration rested
        _, drag_start = _push_along(backend, start, penetration_m, force_n, periods, down_only)
    return _push_along(
        backend, drag_start, drag_m, force_n, periods, back_or_on, swivel, pstop, press_n, run_in_m
    )[0]


def _plan_line(traj: Trajectory, phase: str) -> tuple[np.ndarray, np.ndarray]:
    """The plan's straight line through phase ``phase``: the pose it starts from (the one before
    the phase's first, or the plan's first) and the vector to the phase's last pose (m)."""
    index = np.flatnonzero(traj.phase_index == PHASES.index(phase))
    start = traj.poses[max(int(index[0]) - 1, 0)]
    return start, traj.poses[int(index[-1])][:3, 3] - start[:3, 3]


def _push_along(
    backend: SimBackend,
    start: np.ndarray,
    line_m: np.ndarray,
    force_n: float,
    periods: int,
    speed_range_m_s: tuple[float, float],
    swivel: PrimitivesConfig | None = None,
    pstop: ProtectiveStop | None = None,
    press_n: float | None = None,
    run_in_m: float = 0.0,
) -> tuple[CreepResult, np.ndarray]:
    """The damper-only admittance of :func:`creep_push` along one line.

    Args:
        backend: the backend, its blade at (or near) ``start``.
        start: the pose (4x4) the line starts from; its orientation is held (turned by the swing).
        line_m: the line, from ``start``'s position to its end (m).
        force_n, swivel, pstop, press_n, run_in_m: as for :func:`creep_push`.
        periods: control periods to push for at most.
        speed_range_m_s: the slowest (negative: back along the line) and fastest commanded speed.

    Returns:
        The push's result, and the last pose commanded (``start`` if none was).
    """
    length_m = float(np.linalg.norm(line_m))
    line = line_m / length_m
    yaw_rad = swivel_yaw_rad(swivel, periods)
    advance_m, sink_m, loads, norms, tip_along_m = 0.0, 0.0, [], [], []
    sink_cap_m_s = max(abs(v) for v in speed_range_m_s)
    stopped, pstop_s, pose = False, None, start
    if pstop is not None:
        pstop.reset()
        # What came before the push has settled the estimate on its load (prepare_hold_s is
        # many of its time constants); the push's own periods are checked from the first on.
        pstop.estimate = np.array(backend.raw_wrench, dtype=float)

    def watch(k: int) -> None:
        nonlocal pstop_s
        if pstop is not None and pstop.update(backend.raw_wrench, True) and pstop_s is None:
            pstop_s = k * CONTROL_PERIOD_S

    for k in range(periods):
        observation = backend.read()
        if k > 0:  # the wrench read at k = 0 is what came before, already in the estimate
            watch(k)
        load = -float(observation.wrench[:3] @ line)
        loads.append(load)
        norms.append(float(np.linalg.norm(observation.wrench[:3])))
        tip_along_m.append(float((observation.pose[:3, 3] - start[:3, 3]) @ line))
        if 0.0 <= advance_m < run_in_m:  # the run-in: at the fastest speed, whatever the load
            speed = speed_range_m_s[1]
        else:
            speed = np.clip((force_n - load) / CREEP_DAMPING_NS_PER_M, *speed_range_m_s)
        advance_m += float(speed) * CONTROL_PERIOD_S
        if press_n is not None:  # the same damper down the vertical: the bed's push up against it
            sink = (press_n - float(observation.wrench[2])) / CREEP_DAMPING_NS_PER_M
            sink_m += float(np.clip(sink, -sink_cap_m_s, sink_cap_m_s)) * CONTROL_PERIOD_S
        if advance_m >= length_m:
            stopped = True
            break
        pose = start.copy()
        pose[:3, :3] = rot_z(float(yaw_rad[k + 1])) @ start[:3, :3]  # the plan's Rz(swivel) R
        pose[:3, 3] += advance_m * line
        pose[2, 3] -= sink_m
        backend.command(pose)
    else:
        watch(periods)  # the last command's period
    half = len(tip_along_m) // 2
    tip = np.array(tip_along_m[half:])
    elapsed_s = (len(tip) - 1) * CONTROL_PERIOD_S
    result = CreepResult(
        force_n=force_n,
        load_n=float(np.median(loads[half:])),
        speed_mm_s=float((tip[-1] - tip[0]) / elapsed_s * 1e3),
        depth_m=backend.surface_z_m - float(backend.read().pose[2, 3]),
        reached_line_end=stopped,
        norm_median_n=float(np.median(norms[half:])),
        norm_peak_n=float(np.max(norms[half:])),
        pstop_s=pstop_s,
    )
    return result, pose


def swivel_yaw_rad(swivel: PrimitivesConfig | None, periods: int) -> np.ndarray:
    """The swivel's yaw offset (eq. 2, ``A sin(2 pi f t)``) at the push's periods 0..periods.

    Args:
        swivel: amplitude and frequency of the swing; None: no swing.
        periods: control periods of the push.

    Returns:
        (periods + 1,) yaw offsets (rad), zero at the start; all zero without a swivel.
    """
    t = np.arange(periods + 1) * CONTROL_PERIOD_S
    if swivel is None:
        return np.zeros_like(t)
    never_returns = t[-1] + 1.0  # the swing goes on to the push's end: no scoop phase here
    return oscillation_rad(
        t, swivel.swivel_amplitude_rad, swivel.swivel_frequency_hz, never_returns, 1.0
    )


#: The hold's load is reported as medians over these windows after the stop (s).
HOLD_WINDOWS_S = ((0.0, 0.1), (0.1, 0.5), (0.5, 1.0), (1.0, 2.0), (2.0, 3.0), (3.0, 5.0))


@dataclass(frozen=True)
class HoldResult:
    """A penetration, then the pose held.

    Attributes:
        stop_n: median wrist force norm over the last 0.2 s of the penetration.
        held_n: (start, end, median force norm) per window of ``HOLD_WINDOWS_S`` that the hold
            covers.
        tip_drift_mm: the farthest the measured tip moved from where it stopped.
    """

    stop_n: float
    held_n: tuple[tuple[float, float, float], ...]
    tip_drift_mm: float


def penetrate_and_hold(
    backend: SimBackend, trial: int, hold_s: float, scoop: ScoopConfig = PAPER_SCOOP
) -> HoldResult:
    """Command the PDS penetration of trial ``trial``, then repeat its last pose for ``hold_s``.

    Args:
        backend: a connected simulator backend, built as for :func:`stiff_push`.
        trial: trial index: start point and bed variant, as in a run.
        hold_s: how long the pose is held after the penetration.
        scoop: the scoop geometry.

    Returns:
        The load at the stop and during the hold, and the tip's drift while held.
    """
    traj = _prepared_plan(backend, trial, PrimitivesConfig(), scoop)
    pushed, last = [], traj.poses[0]
    for i in range(len(traj.t_s)):
        if traj.phase_at(i) != "penetrate":
            break
        last = traj.poses[i]
        backend.command(last)
        pushed.append(float(np.linalg.norm(backend.read().wrench[:3])))
    stopped_at = backend.read().pose[:3, 3].copy()
    held, drift = [], 0.0
    for _ in range(int(round(hold_s / CONTROL_PERIOD_S))):
        backend.command(last)
        held.append(float(np.linalg.norm(backend.read().wrench[:3])))
        drift = max(drift, float(np.linalg.norm(backend.read().pose[:3, 3] - stopped_at)))
    f = np.array(held)

    def periods(t_s: float) -> int:
        return int(round(t_s / CONTROL_PERIOD_S))

    windows = tuple(
        (a, b, float(np.median(f[periods(a) : periods(b)])))
        for a, b in HOLD_WINDOWS_S
        if b <= hold_s + 1e-9
    )
    return HoldResult(float(np.median(pushed[-periods(0.2) :])), windows, drift * 1e3)


def _parser() -> argparse.ArgumentParser:
    """The probe's command line."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("terrain", help="terrain preset name")
    parser.add_argument("--margin-m", type=float, nargs="+", default=[0.20])
    parser.add_argument("--activation-m", nargs="+", default=["0.2"], help="radii, or none")
    parser.add_argument("--trials", type=int, nargs="+", default=[0, 1])
    parser.add_argument("--cache-dir", type=Path, default=None, help="bed cache (default: a run's)")
    parser.add_argument("--pds-only", action="store_true", help="skip the primitives' push")
    parser.add_argument(
        "--speed-scale",
        type=positive_float,
        nargs="+",
        default=[1.0],
        help="push at these multiples of the paper's speeds (and of the primitives' frequencies)",
    )
    parser.add_argument(
        "--physics-step-s", type=float, default=None, help="engine time step (default 0.002)"
    )
    parser.add_argument(
        "--solver-iterations", type=int, default=None, help="solver iterations (default 20)"
    )
    parser.add_argument(
        "--bed-solver-iterations",
        type=int,
        default=None,
        help="pour (or restore) the beds at these iterations, so that pushes at other "
        "--solver-iterations meet the same grains (default: --solver-iterations)",
    )
    parser.add_argument(
        "--no-friction-anchors",
        action="store_true",
        help="turn the grains' friction anchors off (the engine before session 11)",
    )
    parser.add_argument(
        "--friction-erp",
        type=float,
        default=None,
        help="the anchors' frictionERP: the share of a sticking contact's drift corrected per "
        "step (default 0.8)",
    )
    parser.add_argument(
        "--warm-starting-factor",
        type=float,
        default=None,
        help="share of each contact's last impulse the solver starts from (default PyBullet's 0.1)",
    )
    parser.add_argument(
        "--pstop-load-time-constant-s",
        type=float,
        default=None,
        help="the creep pushes' watched stop reads the load through this lag (default 0.02)",
    )
    parser.add_argument(
        "--scoop-wall-front-height-m",
        type=float,
        default=None,
        help="the side walls' height at the cutting edge (default: the backend's, rectangular)",
    )
    parser.add_argument(
        "--arm",
        action="store_true",
        help="keep a run's arm: the servoL model and the joints' compliance (default: the ideal "
        "servo and rigid joints, so that the tip keeps to the command)",
    )
    parser.add_argument(
        "--servo-lookahead-s",
        type=positive_float,
        default=None,
        help="with --arm: servoL's lookahead time (default: the backend's)",
    )
    parser.add_argument(
        "--servo-gain",
        type=positive_float,
        default=None,
        help="with --arm: servoL's gain (default: the backend's)",
    )
    parser.add_argument(
        "--approach-stop-force-n",
        type=positive_float,
        default=None,
        help="the guarded descent onto the start pose: stop at this load (default: unguarded)",
    )
    parser.add_argument(
        "--depth-m",
        type=positive_float,
        default=None,
        help="the plan's penetration depth for every push (default the paper's 0.07)",
    )
    instead = parser.add_mutually_exclusive_group()
    instead.add_argument(
        "--creep-n",
        type=positive_float,
        nargs="+",
        default=None,
        help="instead of the pushes: push the blade along the penetration (or --creep-along) "
        "with these forces",
    )
    parser.add_argument(
        "--creep-s", type=positive_float, default=3.0, help="how long each creep push lasts (s)"
    )
    parser.add_argument(
        "--creep-along",
        choices=CREEP_LINES,
        default="penetrate",
        help="the line the creep pushes go along: down the penetration from the start "
        "(default), along the drag at depth after a stiff penetration, or along the drag from "
        "where the same push down the penetration rested the blade",
    )
    parser.add_argument(
        "--creep-press-n",
        type=positive_float,
        default=None,
        help="along the drag, also press the blade down with this force instead of holding it "
        "level (needs --creep-along drag or penetrate_then_drag)",
    )
    parser.add_argument(
        "--creep-run-in-m",
        type=positive_float,
        default=None,
        help="along the drag, first drive the blade this far at the drag's speed, then push "
        "(needs --creep-along drag or penetrate_then_drag)",
    )
    parser.add_argument(
        "--creep-swivel",
        type=positive_float,
        nargs="*",
        default=None,
        metavar="HZ",
        help="push each creep force straight and then swinging with the paper's best swivel "
        "(3 pi/16) at these frequencies (none given: the paper's 0.5 Hz), on the same bed",
    )
    instead.add_argument(
        "--hold-s",
        type=positive_float,
        default=None,
        help="instead of the pushes: penetrate (PDS), then hold the pose this long",
    )
    return parser


def probe_scoop(args: argparse.Namespace) -> ScoopConfig:
    """The paper's scoop, at the ``--depth-m`` given (validated as a config's ``depth_m``).

    Raises:
        ValidationError: the depth is out of the config's range.
    """
    if args.depth_m is None:
        return PAPER_SCOOP
    return ScoopConfig.model_validate({**PAPER_SCOOP.model_dump(), "depth_m": args.depth_m})


def backend_settings(args: argparse.Namespace) -> dict[str, object]:
    """The ``SimBackendConfig`` fields that the probe's engine and scoop options set.

    Args:
        args: the parsed command line.

    Returns:
        Field name to value, for the options given (the others keep the backend's defaults).
    """
    settings: dict[str, object] = {
        key: value
        for key, value in (
            ("physics_step_s", args.physics_step_s),
            ("solver_iterations", args.solver_iterations),
            ("bed_solver_iterations", args.bed_solver_iterations),
            ("friction_erp", args.friction_erp),
            ("warm_starting_factor", args.warm_starting_factor),
            ("pstop_load_time_constant_s", args.pstop_load_time_constant_s),
            ("servo_lookahead_s", args.servo_lookahead_s),
            ("servo_gain", args.servo_gain),
            ("approach_stop_force_n", args.approach_stop_force_n),
        )
        if value is not None
    }
    if args.no_friction_anchors:
        settings["friction_anchors"] = False
    if args.scoop_wall_front_height_m is not None:
        settings["scoop_wall_front_height_m"] = args.scoop_wall_front_height_m
    if not args.arm:  # the ideal servo and rigid joints: the tip keeps to the command
        settings.update(servo_lookahead_s=None, joint_stiffness_nm_per_rad=None)
    return settings


def main(argv: list[str] | None = None) -> None:
    """Print the loads of PDS and primitive pushes per margin, freezing radius and trial."""
    parser = _parser()
    args = parser.parse_args(argv)
    if args.creep_swivel is not None and args.creep_n is None:
        parser.error("--creep-swivel swings the creep pushes: give --creep-n too")
    if args.creep_along != "penetrate" and args.creep_n is None:
        parser.error("--creep-along sets the creep pushes' line: give --creep-n too")
    if args.creep_along == "penetrate" and (
        args.creep_press_n is not None or args.creep_run_in_m is not None
    ):
        parser.error(
            "--creep-press-n and --creep-run-in-m act along the drag: give --creep-along too"
        )
    if not args.arm and (args.servo_lookahead_s is not None or args.servo_gain is not None):
        parser.error("--servo-lookahead-s and --servo-gain set a run's arm: give --arm too")
    try:
        scoop = probe_scoop(args)
    except ValidationError as exc:
        parser.error(f"--depth-m: {exc.errors()[0]['msg']}")
    settings = backend_settings(args)
    from excavate.runner import default_cache_dir

    cache = args.cache_dir or default_cache_dir()
    for margin in args.margin_m:
        for radius in args.activation_m:
            r = None if radius == "none" else float(radius)
            config = SimBackendConfig(bed_margin_m=margin, activation_radius_m=r, **settings)
            backend = SimBackend(config, load_terrain(args.terrain), NO_PSTOP, 0.0, cache)
            backend.connect()
            try:
                bed = f"{args.terrain} margin {margin:.2f} freeze {radius:>4s}"
                for trial in args.trials:
                    if args.creep_n is not None:
                        swings = _creep_swings(args.creep_swivel)
                        _print_creeps(
                            backend,
                            bed,
                            trial,
                            args.creep_n,
                            args.creep_s,
                            swings,
                            args.creep_along,
                            scoop,
                            args.creep_press_n,
                            args.creep_run_in_m or 0.0,
                        )
                        continue
                    if args.hold_s is not None:
                        _print_holds(backend, bed, trial, args.hold_s, args.speed_scale, scoop)
                        continue
                    for primitives, scale in _pushes(args.pds_only, args.speed_scale):
                        plan = PAPER_BEST_PRIMITIVES if primitives else PrimitivesConfig()
                        res = stiff_push(
                            backend,
                            trial,
                            _scaled_primitives(plan, scale),
                            _scaled(scoop, scale),
                        )
                        print(
                            f"{bed} trial {trial} "
                            f"{'primitives' if primitives else 'PDS':10s} speed x{scale:g} "
                            f"grains {res.grains:5d}  "
                            f"penetrate median {_n(res.penetrate_median_n)} peak "
                            f"{_n(res.penetrate_peak_n)}  drag median {_n(res.drag_median_n)}  "
                            f"{res.simulated_s:.1f} s in {res.wall_s:.1f} s wall",
                            flush=True,
                        )
                        profile = ", ".join(
                            f"{depth * 100:g} cm {load:5.1f} N"
                            for depth, load in res.penetrate_by_depth_n
                        )
                        if profile:
                            print(f"    penetration load by tip depth: {profile}", flush=True)
            finally:
                backend.disconnect()


def _print_holds(
    backend: SimBackend,
    bed: str,
    trial: int,
    hold_s: float,
    scales: list[float],
    scoop: ScoopConfig = PAPER_SCOOP,
) -> None:
    """Penetrate and hold trial ``trial`` at each speed scale, printing the load per window.

    ``bed`` names the terrain, patch margin and freezing radius, as every line of the probe does.
    """
    for scale in scales:
        hold = penetrate_and_hold(backend, trial, hold_s, _scaled(scoop, scale))
        windows = ", ".join(f"{a:g}-{b:g} s {n:5.1f} N" for a, b, n in hold.held_n)
        print(
            f"{bed} trial {trial} penetration x{scale:g}: stopped at {hold.stop_n:5.1f} N; "
            f"held {windows}; tip drift {hold.tip_drift_mm:.2f} mm",
            flush=True,
        )


def _print_creeps(
    backend: SimBackend,
    bed: str,
    trial: int,
    forces_n: list[float],
    duration_s: float,
    swings: tuple[PrimitivesConfig | None, ...],
    along: str = "penetrate",
    scoop: ScoopConfig = PAPER_SCOOP,
    press_n: float | None = None,
    run_in_m: float = 0.0,
) -> None:
    """Creep-push trial ``trial`` along the line ``along`` with each force and swing (pressed
    down along the drag with ``press_n`` and run in for ``run_in_m``, if given), printing load,
    speed and depth, and whether a run's protective stop at the paper's limits (60 N, 10 Nm)
    would have tripped.

    ``bed`` names the terrain, patch margin and freezing radius, as every line of the probe does.
    """
    config = backend.config
    paper_stop = ProtectiveStop(
        PStopLimits(), config.pstop_load_time_constant_s, config.pstop_debounce_s, CONTROL_PERIOD_S
    )
    for force in forces_n:
        for swivel in swings:
            creep = creep_push(
                backend,
                trial,
                force,
                duration_s,
                scoop,
                swivel=swivel,
                pstop=paper_stop,
                along=along,
                press_n=press_n,
                run_in_m=run_in_m,
            )
            how = f"swinging at {swivel.swivel_frequency_hz:g} Hz" if swivel else "straight"
            if press_n is not None:
                how += f", pressed down with {press_n:g} N"
            if run_in_m > 0.0:
                how += f", after a {run_in_m * 100:g} cm run-in"
            stop = (
                f"a run's P-stop would trip at {creep.pstop_s:.2f} s"
                if creep.pstop_s is not None
                else "no P-stop"
            )
            print(
                f"{bed} trial {trial} creep push {CREEP_LINE_WORDS[along]} {force:g} N {how} for "
                f"{duration_s:g} s: load {creep.load_n:5.1f} N, tip {creep.speed_mm_s:5.2f} mm/s "
                f"along the line over the second half, {creep.depth_m * 100:4.1f} cm deep; force "
                f"norm median {creep.norm_median_n:5.1f} N, peak {creep.norm_peak_n:5.1f} N; {stop}"
                + (" (reached the line's end)" if creep.reached_line_end else ""),
                flush=True,
            )


def _creep_swings(frequencies_hz: list[float] | None) -> tuple[PrimitivesConfig | None, ...]:
    """The creep pushes' swings: straight (None), then the paper's best swivel at each frequency
    (``[]``: at the paper's own; None: no swinging push)."""
    if frequencies_hz is None:
        return (None,)
    hz = frequencies_hz or [PAPER_BEST_PRIMITIVES.swivel_frequency_hz]
    return (None,) + tuple(
        PAPER_BEST_PRIMITIVES.model_copy(update={"swivel_frequency_hz": f}) for f in hz
    )


def _pushes(pds_only: bool, scales: list[float]) -> list[tuple[bool, float]]:
    """(primitives, speed scale) of each push: PDS, then the primitives, at every scale."""
    kinds = (False,) if pds_only else (False, True)
    return [(primitives, scale) for primitives in kinds for scale in scales]


def _scaled(scoop: ScoopConfig, scale: float) -> ScoopConfig:
    """The scoop with its penetrate and drag speeds (the phases a push covers) times ``scale``,
    validated as a config is (so a speed out of the config's range is refused)."""
    return ScoopConfig.model_validate(
        {
            **scoop.model_dump(),
            "penetrate_speed_m_s": scoop.penetrate_speed_m_s * scale,
            "drag_speed_m_s": scoop.drag_speed_m_s * scale,
        }
    )


def _scaled_primitives(plan: PrimitivesConfig, scale: float) -> PrimitivesConfig:
    """The primitives with their swivel and twist frequencies times ``scale``: with
    :func:`_scaled`'s speeds, the same poses at the same places along the path, ``1 / scale``
    times later (the dive's shape does not depend on the speeds, docs/trajectory.md)."""
    return PrimitivesConfig.model_validate(
        {
            **plan.model_dump(),
            "swivel_frequency_hz": plan.swivel_frequency_hz * scale,
            "twist_frequency_hz": plan.twist_frequency_hz * scale,
        }
    )


def _n(value: float | None) -> str:
    return "   -  " if value is None else f"{value:5.1f} N"


if __name__ == "__main__":
    main()
