"""The one control loop, identical for the simulator and the UR5e.

Per 2 ms period: read pose and wrench from the backend, guard them (non-finite input stops the
scoop at once), stop on a protective stop, update the target (the plan for impedance control,
RAIC's attractor otherwise), step the admittance controller and command the pose. After the plan
the target is held for a short settle time so the lagging admittance reaches the lift height.
Then: halt, withdraw vertically if a P-stop ended the scoop early, measure the volume.

The loop never imports PyBullet or ur-rtde: it sees only :class:`~excavate.backends.base.Backend`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from excavate.backends.base import Backend, ScoopSetup
from excavate.config.experiment import Condition, ImpedanceConfig, RAICConfig
from excavate.control.impedance import AdmittanceController, ImpedanceGains
from excavate.control.raic import RAICParams, attractor_step_flat
from excavate.trajectory import PHASES, Trajectory

SETTLE_S = 0.5  # hold the final target this long after the plan ends
MIN_WITHDRAW_M = 0.05


class NonFiniteInputError(RuntimeError):
    """The backend reported a NaN or infinite pose or wrench."""


@dataclass
class ScoopResult:
    """What the loop measured in one scoop (the runner turns it into a record).

    Attributes:
        rows: (n, 31) time series without the phase column, see records.TIMESERIES_COLUMNS.
        phases: n phase names.
        pstop: whether a protective stop ended the scoop.
        pstop_index: sample index of the P-stop (None without one).
        completion_pct: share of the planned trajectory executed before a P-stop (100 without).
        volume_cm3: volumes by measuring method.
        stop_reason: why the loop ended early, if it did (P-stop, non-finite input).
        timing: loop period statistics (ms) and deadline misses.
        periods_s: wall time of each loop period (read, control step, command), seconds.
    """

    rows: np.ndarray
    phases: list[str]
    pstop: bool
    pstop_index: int | None
    completion_pct: float
    volume_cm3: dict[str, float | None]
    stop_reason: str | None = None
    timing: dict[str, float | int | bool] = field(default_factory=dict)
    periods_s: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def peak_force_n(self) -> float:
        """Largest force norm seen."""
        return float(np.max(np.linalg.norm(self.rows[:, 25:28], axis=1))) if len(self.rows) else 0.0

    @property
    def peak_torque_nm(self) -> float:
        """Largest torque norm seen."""
        return float(np.max(np.linalg.norm(self.rows[:, 28:31], axis=1))) if len(self.rows) else 0.0


class TargetPolicy:
    """Where the admittance spring pulls: the plan (impedance) or RAIC's attractor.

    Poses are 16 row-major floats (``T.ravel().tolist()``), the control step's form.
    """

    def __init__(self, controller: ImpedanceConfig | RAICConfig) -> None:
        self._raic = (
            RAICParams.from_config(controller) if isinstance(controller, RAICConfig) else None
        )
        self.attractor = np.eye(4).ravel().tolist()

    def reset(self, measured_pose: np.ndarray) -> None:
        """T_att_0 = T_0, the measured pose at the start."""
        self.attractor = np.asarray(measured_pose, dtype=float).ravel().tolist()

    def step(self, plan: list[float], plan_next: list[float], wrench: list[float]) -> list[float]:
        """The target for the next period.

        Args:
            plan: the planned pose at t (16 floats).
            plan_next: the planned pose at t + 1 (16 floats).
            wrench: the measured wrench (6 floats).

        Returns:
            The attractor at t + 1 (16 floats): ``plan_next`` for impedance control.
        """
        if self._raic is None:
            self.attractor = plan_next
        else:
            self.attractor = attractor_step_flat(
                self.attractor, plan, plan_next, wrench, self._raic
            )
        return self.attractor


class HeldAttractorPolicy(TargetPolicy):
    """The condition's target policy until period ``hold_from``, then its attractor held still.

    A diagnostic (``contacts.py --freeze-attractor-at-s``): with RAIC's attractor frozen part
    way through the drag, does the bed bring the blade to rest against the spring, or let it on
    to the attractor?
    """

    def __init__(self, controller: ImpedanceConfig | RAICConfig, hold_from: int) -> None:
        super().__init__(controller)
        self.hold_from = hold_from
        self._period = 0

    def reset(self, measured_pose: np.ndarray) -> None:
        super().reset(measured_pose)
        self._period = 0

    def step(self, plan: list[float], plan_next: list[float], wrench: list[float]) -> list[float]:
        """As :meth:`TargetPolicy.step` before period ``hold_from``; from it on, the attractor."""
        self._period += 1
        if self._period <= self.hold_from:
            return super().step(plan, plan_next, wrench)
        return self.attractor


def run_scoop(
    backend: Backend,
    condition: Condition,
    trajectory: Trajectory,
    setup: ScoopSetup,
    on_period: Callable[[int, int], None] | None = None,
    policy: TargetPolicy | None = None,
) -> ScoopResult:
    """Carry out one scoop on ``backend`` (which must be connected).

    Args:
        backend: the robot.
        condition: the controller and limits to use.
        trajectory: the planned tip trajectory, sampled at ``backend.control_period_s``.
        setup: what the backend needs to prepare the scoop.
        on_period: optional progress callback ``(i, n)``, called every 100 periods.
        policy: where the spring pulls; by default the condition's (``TargetPolicy``). Only a
            diagnostic passes its own (``contacts.py --freeze-attractor-at-s``).

    Returns:
        The measured result. Backend exceptions (unreachable pose, divergence) propagate; the
        caller records them as a failed scoop.
    """
    dt = backend.control_period_s
    if not math.isclose(trajectory.t_s[1] - trajectory.t_s[0], dt, rel_tol=1e-9):
        raise ValueError("the trajectory must be sampled at the backend's control period")
    plan = trajectory.poses
    n_plan = len(plan)
    n_total = n_plan + int(round(SETTLE_S / dt))
    # The plan as 16 row-major floats per sample, converted once: the loop body works on floats.
    plan_flat = plan.reshape(n_plan, 16).tolist()
    # Per period the loop stores the attractor and the command (16 floats each), the measured
    # pose's rotation and position rows and the wrench. After the scoop the plan and the phase of
    # each period are looked up by sample index and every pose is turned into a rotation vector
    # in one vectorised pass: the loop body stays cheap.
    targets_buf = np.zeros((n_total, 2, 16))
    measured_buf = np.zeros((n_total, 3, 4))
    wrench_buf = np.zeros((n_total, 6))

    admittance = AdmittanceController(ImpedanceGains.from_config(condition.controller), dt)
    policy = policy or TargetPolicy(condition.controller)
    obs = backend.prepare_scoop(setup)
    admittance.reset(obs.pose)
    policy.reset(obs.pose)

    pstop_index: int | None = None
    stop_reason: str | None = None
    periods = np.zeros(n_total)
    last = time.perf_counter()
    i = 0
    for i in range(n_total):
        obs = backend.read()
        k = min(i, n_plan - 1)
        wrench = obs.wrench.tolist()
        _guard(obs.pose, wrench)
        targets_buf[i] = (policy.attractor, admittance.pose_flat)
        measured_buf[i] = obs.pose[:3]
        wrench_buf[i] = wrench
        if obs.pstop:
            pstop_index = i
            stop_reason = "protective stop"
            break
        if i == n_total - 1:
            break
        target = policy.step(plan_flat[k], plan_flat[min(i + 1, n_plan - 1)], wrench)
        backend.command(np.array(admittance.step_flat(target, wrench)).reshape(4, 4))
        now = time.perf_counter()
        periods[i] = now - last
        last = now
        if on_period is not None and i % 100 == 0:
            on_period(i, n_total)

    n = i + 1
    backend.halt()
    if pstop_index is not None:
        lift_to_z = trajectory.poses[-1][2, 3]  # the planned end height, surface + h
        backend.withdraw(max(MIN_WITHDRAW_M, lift_to_z - backend.read().pose[2, 3]))
    volume = backend.measure_volume()
    executed = min(pstop_index if pstop_index is not None else n_plan - 1, n_plan - 1)
    completion = 100.0 * executed / (n_plan - 1) if pstop_index is not None else 100.0
    k = np.minimum(np.arange(n), n_plan - 1)  # the plan sample of each period
    poses = np.empty((n, 4, 3, 4))
    poses[:, 0] = plan[k, :3]
    poses[:, 1:3] = targets_buf[:n].reshape(n, 2, 4, 4)[:, :, :3]
    poses[:, 3] = measured_buf[:n]
    return ScoopResult(
        rows=_rows(dt, poses, wrench_buf[:n]),
        phases=[PHASES[j] for j in trajectory.phase_index[k].tolist()],
        pstop=pstop_index is not None,
        pstop_index=pstop_index,
        completion_pct=completion,
        volume_cm3=volume,
        stop_reason=stop_reason,
        timing=_timing(periods[: max(n - 1, 0)], dt),
        periods_s=periods[: max(n - 1, 0)],
    )


def _guard(pose: np.ndarray, wrench: list[float]) -> None:
    # A NaN or an infinity anywhere makes the sum non-finite: one check per pose and wrench.
    if not (math.isfinite(pose.sum()) and math.isfinite(sum(wrench))):
        raise NonFiniteInputError(
            "non-finite pose or wrench from the backend: the scoop was stopped at once"
        )


def _rows(dt: float, poses: np.ndarray, wrenches: np.ndarray) -> np.ndarray:
    """The (n, 31) time series: t, then plan, attractor, command, measured as [xyz, rotvec], wrench."""
    n = len(poses)
    rows = np.empty((n, 31))
    rows[:, 0] = np.arange(n) * dt
    for j in range(4):
        blocks = poses[:, j]  # (n, 3, 4)
        rows[:, 1 + 6 * j : 4 + 6 * j] = blocks[:, :, 3]
        rows[:, 4 + 6 * j : 7 + 6 * j] = (
            Rotation.from_matrix(blocks[:, :, :3]).as_rotvec() if n else 0.0
        )
    rows[:, 25:31] = wrenches
    return rows


def _timing(periods: np.ndarray, dt: float) -> dict[str, float | int | bool]:
    if len(periods) == 0:
        return {
            "period_mean_ms": 0.0,
            "period_p99_ms": 0.0,
            "period_max_ms": 0.0,
            "deadline_misses": 0,
        }
    ms = periods * 1e3
    return {
        "period_mean_ms": float(np.mean(ms)),
        "period_p99_ms": float(np.percentile(ms, 99)),
        "period_max_ms": float(np.max(ms)),
        "deadline_misses": int(np.sum(periods > 2.0 * dt)),
    }
