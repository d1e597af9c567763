"""Before a hardware run: plan every scoop and check it against the limits and the kinematics.

For each scoop (:func:`excavate.runner.scoop_tasks`, :func:`excavate.runner.plan_for`) the
planned tip path is checked on every sample against the workspace box and the step, speed and
rotation limits (:func:`~excavate.backends.ur5e.safety.trajectory_violations`), and its
reachability is checked with the simulator's UR5e kinematics
(:mod:`excavate.backends.sim.kinematics`: DH table, damped least squares, joint limits; no
PyBullet) every ``stride`` samples, warm-started along the path, together with the approach
pose, the joint speeds and the flange height above the terrain surface.

The preview checks the *plan*. The admittance controller's commands deviate from it under load;
those are checked again, one by one, before they are sent.
"""

from __future__ import annotations

import itertools
import math
import sys
from dataclasses import dataclass, field

import numpy as np
from rich.console import Console
from rich.prompt import Confirm
from rich.table import Table

from excavate.backends.base import Backend, UnreachablePoseError
from excavate.backends.sim.kinematics import JOINT_SPEED_LIMIT_RAD_S, forward, solve_ik
from excavate.backends.ur5e.safety import SafetyLimits, trajectory_violations
from excavate.config.experiment import Experiment
from excavate.config.ur5e import UR5eBackendConfig
from excavate.geometry import pose_from_xyz_rotvec

#: Default IK stride: every 25th sample (50 ms), enough for paths at a few cm/s.
IK_STRIDE = 25
_SEED_ITERATIONS = 200
#: Flange below this height above the surface counts as the wrist hitting the bed.
_FLANGE_CLEARANCE_M = 0.02


@dataclass
class ScoopPreview:
    """What the preview found for one scoop.

    Attributes:
        condition: condition name.
        trial: trial index.
        start_xy_m: planned penetration point.
        duration_s: planned duration.
        max_speed_m_s: largest planned tip speed.
        max_rotation_step_rad: largest planned rotation per period.
        z_range_m: lowest and highest planned tip height.
        max_joint_speed_rad_s: largest joint speed along the IK solutions (NaN if unreachable).
        min_flange_height_m: lowest flange height above the surface (NaN if unreachable).
        problems: every violation found (empty: the scoop may run).
    """

    condition: str
    trial: int
    start_xy_m: tuple[float, float]
    duration_s: float
    max_speed_m_s: float
    max_rotation_step_rad: float
    z_range_m: tuple[float, float]
    max_joint_speed_rad_s: float = float("nan")
    min_flange_height_m: float = float("nan")
    problems: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        """True when nothing was found."""
        return not self.problems


def preview_experiment(
    experiment: Experiment, config: UR5eBackendConfig, stride: int = IK_STRIDE
) -> list[ScoopPreview]:
    """Plan and check every scoop of ``experiment`` for the arm described by ``config``.

    Args:
        experiment: the resolved experiment.
        config: its ``backend`` section (limits, TCP offset, approach height).
        stride: IK every this many samples (the safety limits are checked on every sample).

    Returns:
        One preview per scoop, in run order.
    """
    from excavate.runner import plan_for, scoop_tasks  # the runner imports the backends

    dt = Backend.control_period_s
    limits = SafetyLimits.from_config(config, dt)
    T_flange_tip = pose_from_xyz_rotvec(np.array(config.tcp_offset_m_rad))
    previews = []
    for task in scoop_tasks(experiment):
        condition = experiment.conditions[task.condition_index]
        trajectory = plan_for(condition, task, dt)
        poses = trajectory.poses
        steps = np.linalg.norm(np.diff(poses[:, :3, 3], axis=0), axis=1)
        preview = ScoopPreview(
            condition=task.condition,
            trial=task.trial,
            start_xy_m=task.start_xy_m,
            duration_s=trajectory.duration_s,
            max_speed_m_s=float(steps.max() / dt) if len(steps) else 0.0,
            max_rotation_step_rad=_max_rotation_step(poses),
            z_range_m=(float(poses[:, 2, 3].min()), float(poses[:, 2, 3].max())),
            problems=trajectory_violations(poses, limits),
        )
        approach = poses[0].copy()
        approach[2, 3] += config.approach_height_m
        preview.problems += [
            f"approach: {m}" for m in trajectory_violations(approach[None], limits)
        ]
        _check_reachable(
            preview, approach, poses, T_flange_tip, condition.scoop.surface_z_m, stride, dt
        )
        previews.append(preview)
    return previews


def _check_reachable(
    preview: ScoopPreview,
    approach: np.ndarray,
    poses: np.ndarray,
    T_flange_tip: np.ndarray,
    surface_z_m: float,
    stride: int,
    dt: float,
) -> None:
    """IK along approach + path; fills the joint speed, flange height and any problem."""
    indices = list(range(0, len(poses), stride))
    if indices[-1] != len(poses) - 1:
        indices.append(len(poses) - 1)
    try:
        q = first_solution(approach, T_flange_tip)
        q = solve_ik(poses[0], q, T_flange_tip, max_iterations=_SEED_ITERATIONS)
        joint_speed, flange_z = 0.0, math.inf
        previous_index = 0
        for i in indices[1:]:
            q_next = solve_ik(poses[i], q, T_flange_tip)
            gap = (i - previous_index) * dt
            joint_speed = max(joint_speed, float(np.max(np.abs(q_next - q))) / gap)
            flange_z = min(flange_z, float(forward(q_next, np.eye(4))[2, 3]))
            q, previous_index = q_next, i
    except UnreachablePoseError as exc:
        preview.problems.append(f"unreachable: {exc}")
        return
    preview.max_joint_speed_rad_s = joint_speed
    preview.min_flange_height_m = flange_z - surface_z_m
    if joint_speed > JOINT_SPEED_LIMIT_RAD_S:
        preview.problems.append(
            f"joint speed {joint_speed:.2f} rad/s exceeds the UR5e's {JOINT_SPEED_LIMIT_RAD_S:.2f} "
            "(a wrist flip near a singularity?)"
        )
    if preview.min_flange_height_m < _FLANGE_CLEARANCE_M:
        preview.problems.append(
            f"the flange comes {preview.min_flange_height_m * 1e3:.0f} mm from the surface: check "
            "tcp_offset_m_rad (the tip frame's z axis points out of the bowl, see docs/method.md)"
        )


def first_solution(target: np.ndarray, T_flange_tip: np.ndarray) -> np.ndarray:
    """Joint angles for ``target`` from a few standard UR postures (elbow up first).

    Args:
        target: 4x4 tip pose.
        T_flange_tip: the tool transform.

    Returns:
        The first IK solution found.

    Raises:
        UnreachablePoseError: no seed converges.
    """
    # The UR's DH base has the arm along -x at q = 0: a target ahead is reached with the
    # shoulder pan turned by pi.
    pan = math.atan2(target[1, 3], target[0, 3])
    pans = (math.remainder(pan + math.pi, 2 * math.pi), pan)
    last: UnreachablePoseError | None = None
    for q1, q2, q3 in itertools.product(
        pans, (-math.pi / 3, -math.pi / 2, -2 * math.pi / 3), (math.pi / 2, math.pi / 3)
    ):
        seed = np.array([q1, q2, q3, -math.pi / 2, -math.pi / 2, 0.0])
        try:
            return solve_ik(target, seed, T_flange_tip, max_iterations=_SEED_ITERATIONS)
        except UnreachablePoseError as exc:
            last = exc
    assert last is not None
    raise last


def _max_rotation_step(poses: np.ndarray) -> float:
    if len(poses) < 2:
        return 0.0
    R = poses[:, :3, :3]
    trace = np.einsum("nij,nij->n", R[1:], R[:-1])
    return float(np.arccos(np.clip((trace - 1.0) / 2.0, -1.0, 1.0)).max())


def print_preview(
    previews: list[ScoopPreview], config: UR5eBackendConfig, console: Console
) -> None:
    """A table of every scoop's preview, then the limits and the verdict.

    Args:
        previews: from :func:`preview_experiment`.
        config: the backend section (for the limits shown).
        console: where to print.
    """
    table = Table(title=f"UR5e preview: {len(previews)} scoop(s) on {config.host}")
    for name in (
        "condition",
        "trial",
        "start x,y m",
        "T s",
        "tip z m",
        "v max m/s",
        "rot max rad/2ms",
        "joint max rad/s",
        "flange above bed m",
        "check",
    ):
        table.add_column(name, justify="left" if name in ("condition", "check") else "right")
    for p in previews:
        table.add_row(
            p.condition,
            str(p.trial),
            f"{p.start_xy_m[0]:.3f},{p.start_xy_m[1]:.3f}",
            f"{p.duration_s:.2f}",
            f"{p.z_range_m[0]:.3f}..{p.z_range_m[1]:.3f}",
            f"{p.max_speed_m_s:.3f}",
            f"{p.max_rotation_step_rad:.4f}",
            f"{p.max_joint_speed_rad_s:.2f}",
            f"{p.min_flange_height_m:.3f}",
            "[green]ok[/]" if p.ok else "[red]FAIL[/]",
        )
    console.print(table)
    lo, hi = config.workspace_min_m, config.workspace_max_m
    console.print(
        f"limits: workspace x {lo[0]}..{hi[0]}, y {lo[1]}..{hi[1]}, z {lo[2]}..{hi[2]} m; "
        f"tip speed {config.max_tip_speed_m_s} m/s; step {config.max_step_m * 1e3:.2f} mm and "
        f"rotation {config.max_rotation_step_rad} rad per period; approach "
        f"{config.approach_height_m} m above the start",
        highlight=False,
    )
    for p in previews:
        for problem in p.problems:
            console.print(f"[red]{p.condition} trial {p.trial}:[/] {problem}", highlight=False)
    bad = sum(not p.ok for p in previews)
    if bad:
        console.print(f"[bold red]{bad} scoop(s) fail the preview[/]")
    else:
        console.print("[green]every scoop is within the limits and reachable[/]")


def confirm_run(
    experiment: Experiment,
    config: UR5eBackendConfig,
    yes: bool,
    console: Console,
    interactive: bool | None = None,
) -> str | None:
    """Preview a hardware run and get the operator's confirmation.

    Args:
        experiment: the resolved experiment.
        config: its ``backend`` section.
        yes: the operator confirmed on the command line (``--yes``).
        console: where the preview is printed and the question asked.
        interactive: whether a question can be asked (default: stdin is a terminal).

    Returns:
        None when the run may start, else why it may not.
    """
    previews = preview_experiment(experiment, config)
    print_preview(previews, config, console)
    if any(not p.ok for p in previews):
        return "the preview found scoops outside the limits or out of reach: nothing moved"
    if yes:
        return None
    if interactive is None:
        interactive = sys.stdin is not None and sys.stdin.isatty()
    if not interactive:
        return (
            "this config moves a real UR5e; nothing moves without operator confirmation: add --yes "
            "once the workspace is clear (see docs/hardware.md)"
        )
    if Confirm.ask(
        f"Move the UR5e at {config.host} now? The workspace must be clear", console=console
    ):
        return None
    return "not confirmed: nothing moved"
