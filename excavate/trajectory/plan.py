"""The planned scoop: PDS (eq. 1) with swivel, twist and dive, sampled at the control rate.

``plan_scoop`` composes the four phases in the heading plane, maps them to the world frame and
builds the orientation ``R_prim = Rz(theta_base + theta_swivel) Ry(pitch) Rx(phi_twist)``.
``docs/trajectory.md`` records every reading of the paper and of method.md made here.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from excavate.trajectory.pds import attack_pitch_rad, heading_plane_to_world
from excavate.trajectory.primitives import DiveSegment, oscillation_rad
from excavate.trajectory.sampling import phase_indices, sample_times

if TYPE_CHECKING:
    from excavate.config.experiment import PrimitivesConfig, ScoopConfig

__all__ = ["PHASES", "Trajectory", "plan_scoop", "rpy_to_matrices"]

PHASES: tuple[str, ...] = ("penetrate", "drag", "scoop", "lift")


@dataclass(frozen=True)
class Trajectory:
    """A planned scoop, sampled by time. The arrays are read-only.

    Attributes:
        t_s: (N,) sample times 0, dt, 2 dt, ..., the last one exactly at the end time.
        poses: (N, 4, 4) planned tip poses in the world frame.
        phase_index: (N,) int8 index into :data:`PHASES`.
        rpy_rad: (N, 3) roll, pitch, yaw with ``R = Rz(yaw) Ry(pitch) Rx(roll)``; yaw is not
            wrapped (it is ``theta_base + theta_swivel``, continuous).
        phase_start_s: start time of each phase and ``"end"``.
    """

    t_s: np.ndarray
    poses: np.ndarray
    phase_index: np.ndarray
    rpy_rad: np.ndarray
    phase_start_s: dict[str, float]

    def __post_init__(self) -> None:
        n = self.t_s.shape[0]
        shapes = (self.poses.shape, self.phase_index.shape, self.rpy_rad.shape)
        if shapes != ((n, 4, 4), (n,), (n, 3)):
            raise ValueError("Trajectory arrays disagree in length or shape")
        for array in (self.t_s, self.poses, self.phase_index, self.rpy_rad):
            array.setflags(write=False)

    def phase_at(self, i: int) -> str:
        """Name of the phase of sample ``i``.

        Args:
            i: sample index (negative indices count from the end).

        Returns:
            One of :data:`PHASES`.
        """
        return PHASES[int(self.phase_index[i])]

    @property
    def duration_s(self) -> float:
        """Time of the last sample (the end of the lift)."""
        return float(self.t_s[-1])

    def region_xy_m(self, margin_m: float = 0.0) -> tuple[float, float, float, float]:
        """Bounding box of the tip path on the ground plane.

        Args:
            margin_m: distance added on every side.

        Returns:
            (x_min, x_max, y_min, y_max) in metres, world frame.
        """
        xy = self.poses[:, :2, 3]
        lo, hi = xy.min(axis=0), xy.max(axis=0)
        return (
            float(lo[0] - margin_m),
            float(hi[0] + margin_m),
            float(lo[1] - margin_m),
            float(hi[1] + margin_m),
        )


def _elementary(axis: int, angle_rad: np.ndarray) -> np.ndarray:
    """(N, 3, 3) rotations about world axis 0 (x), 1 (y) or 2 (z)."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R = np.zeros((angle_rad.shape[0], 3, 3))
    R[:, axis, axis] = 1.0
    R[:, i, i] = c
    R[:, j, j] = c
    R[:, i, j] = -s
    R[:, j, i] = s
    return R


def rpy_to_matrices(rpy_rad: np.ndarray) -> np.ndarray:
    """Vectorised :func:`excavate.geometry.rpy_to_matrix`: the paper's R_prim for many samples.

    Args:
        rpy_rad: (N, 3) roll, pitch, yaw.

    Returns:
        ndarray(N, 3, 3) of ``Rz(yaw) Ry(pitch) Rx(roll)``.
    """
    roll, pitch, yaw = rpy_rad[:, 0], rpy_rad[:, 1], rpy_rad[:, 2]
    return _elementary(2, yaw) @ _elementary(1, pitch) @ _elementary(0, roll)


def plan_scoop(
    scoop: ScoopConfig,
    primitives: PrimitivesConfig,
    start_xy_m: tuple[float, float],
    dt_s: float = 0.002,
) -> Trajectory:
    """Plan one scoop: PDS (eq. 1) with the swivel (eq. 2), twist (eq. 3) and dive (eqs. 4, 5).

    Phases, in the vertical plane of the heading through ``p = (x, y, surface_z_m)``:

    * penetrate ``[0, t1)``: the dive segment (for s = 0 the straight PDS penetration along the
      scoop axis at the attack pitch, at ``penetrate_speed_m_s``) down to depth d;
    * drag ``[t1, t2)``: horizontal, at depth d, the remaining ``(1 - s) l`` at
      ``drag_speed_m_s``, pitch held;
    * scoop ``[t2, t3)``: tip held; pitch linear from pitch(t2) to beta, swivel and twist linear
      back to 0, over ``scoop_duration_s``;
    * lift ``[t3, t4]``: vertical to ``surface + lift_height_m`` at ``lift_speed_m_s``,
      orientation held.

    Args:
        scoop: the PDS parameters (depth, drag, attack and closing angles, lift, speeds).
        primitives: swivel, twist and dive parameters; all zero gives plain PDS.
        start_xy_m: (x, y) of the penetration point p on the surface, world frame.
        dt_s: sample period (the control period; 0.002 s = 500 Hz).

    Returns:
        The sampled :class:`Trajectory`.
    """
    pitch_a = attack_pitch_rad(scoop.attack_angle_rad)
    depth = scoop.depth_m
    dive = DiveSegment(
        pitch_a,
        depth,
        scoop.drag_length_m,
        primitives.dive_curve,
        scoop.penetrate_speed_m_s,
        scoop.drag_speed_m_s,
    )
    t1 = dive.duration_s
    t2 = t1 + dive.straight_drag_m / scoop.drag_speed_m_s
    t3 = t2 + scoop.scoop_duration_s
    rise_total = depth + scoop.lift_height_m
    t4 = t3 + rise_total / scoop.lift_speed_m_s

    t = sample_times(t4, dt_s)
    phase = phase_indices(t, (t1, t2, t3))
    run, rise, pitch = np.empty_like(t), np.empty_like(t), np.empty_like(t)

    pen, drag, sc, lift = (phase == k for k in range(len(PHASES)))
    run[pen], rise[pen], pitch[pen] = dive.evaluate(t[pen])
    run[drag] = dive.end_run_m + scoop.drag_speed_m_s * (t[drag] - t1)
    rise[drag] = -depth
    pitch[drag] = dive.end_pitch_rad
    closing = np.clip((t[sc] - t2) / scoop.scoop_duration_s, 0.0, 1.0)
    run[sc] = dive.end_run_m + dive.straight_drag_m
    rise[sc] = -depth
    pitch[sc] = dive.end_pitch_rad + (scoop.closing_angle_rad - dive.end_pitch_rad) * closing
    run[lift] = dive.end_run_m + dive.straight_drag_m
    rise[lift] = -depth + rise_total * np.clip((t[lift] - t3) / (t4 - t3), 0.0, 1.0)
    pitch[lift] = scoop.closing_angle_rad

    back = scoop.scoop_duration_s
    rpy = np.empty((t.shape[0], 3))
    rpy[:, 0] = oscillation_rad(
        t, primitives.twist_amplitude_rad, primitives.twist_frequency_hz, t2, back
    )
    rpy[:, 1] = pitch
    rpy[:, 2] = scoop.heading_rad + oscillation_rad(
        t, primitives.swivel_amplitude_rad, primitives.swivel_frequency_hz, t2, back
    )

    start = (float(start_xy_m[0]), float(start_xy_m[1]), scoop.surface_z_m)
    poses = np.zeros((t.shape[0], 4, 4))
    poses[:, :3, :3] = rpy_to_matrices(rpy)
    poses[:, :3, 3] = heading_plane_to_world(start, scoop.heading_rad, run, rise)
    poses[:, 3, 3] = 1.0
    return Trajectory(
        t_s=t,
        poses=poses,
        phase_index=phase,
        rpy_rad=rpy,
        phase_start_s={"penetrate": 0.0, "drag": t1, "scoop": t2, "lift": t3, "end": t4},
    )
