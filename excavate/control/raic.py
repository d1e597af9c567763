"""RAIC, the Reactive Attractor Impedance Controller: the attractor update of the paper.

The attractor ``T_att`` moves along the plan when loads are low and stops where the felt load
opposes the planned motion; it is the target of :class:`~excavate.control.impedance.
AdmittanceController`. Equations (paper section "Reactive Attractor Impedance Controller", with
the corrections of method.md): every vector is ordered [x, y, z, rx, ry, rz] in the world frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from excavate.config.experiment import RAICConfig
from excavate.geometry import pose_diff_flat, pose_int


@dataclass(frozen=True)
class RAICParams:
    """Per-axis cut-offs c and scales s of the load damping, and those of the feedback term.

    Attributes:
        cutoff: c_i (N on force axes, Nm on torque axes).
        scale: s_i (1/N, 1/Nm).
        feedback_cutoff: c^fb_i.
        feedback_scale: s^fb_i.
    """

    cutoff: np.ndarray
    scale: np.ndarray
    feedback_cutoff: np.ndarray
    feedback_scale: np.ndarray

    def __post_init__(self) -> None:
        # The four vectors as one tuple of float lists, for the per-period update.
        lists = tuple(
            np.asarray(a, dtype=float).tolist()
            for a in (self.cutoff, self.scale, self.feedback_cutoff, self.feedback_scale)
        )
        object.__setattr__(self, "_lists", lists)

    @classmethod
    def from_limits(cls, f_max_n: float = 60.0, t_max_nm: float = 10.0) -> RAICParams:
        """The paper's rule from the protective-stop loads (Controller Parameter Tuning):
        c_i = 25% of max, s_i = 1/(50% of max), c^fb_i = 0, s^fb_i = 1/(25% of max).

        Args:
            f_max_n: force that trips the P-stop (paper: 60 N), used on the x, y, z axes.
            t_max_nm: torque that trips the P-stop (paper: 10 Nm), used on rx, ry, rz.
        """
        peak = np.array([f_max_n] * 3 + [t_max_nm] * 3, dtype=float)
        return cls(
            cutoff=0.25 * peak,
            scale=1.0 / (0.5 * peak),
            feedback_cutoff=np.zeros(6),
            feedback_scale=1.0 / (0.25 * peak),
        )

    @classmethod
    def from_config(cls, cfg: RAICConfig) -> RAICParams:
        """Parameters of a RAIC config: each value left empty follows :meth:`from_limits`."""
        rule = cls.from_limits(cfg.f_max_n, cfg.t_max_nm)

        def pick(default: np.ndarray, force: float | None, torque: float | None) -> np.ndarray:
            out = default.copy()
            if force is not None:
                out[:3] = force
            if torque is not None:
                out[3:] = torque
            return out

        return cls(
            cutoff=pick(rule.cutoff, cfg.cutoff_force_n, cfg.cutoff_torque_nm),
            scale=pick(rule.scale, cfg.scale_force_per_n, cfg.scale_torque_per_nm),
            feedback_cutoff=pick(
                rule.feedback_cutoff, cfg.feedback_cutoff_force_n, cfg.feedback_cutoff_torque_nm
            ),
            feedback_scale=pick(
                rule.feedback_scale,
                cfg.feedback_scale_force_per_n,
                cfg.feedback_scale_torque_per_nm,
            ),
        )


def gate_feedforward(d_i: float, e_i: float) -> float:
    """d'_i = d_i * min(1 + sign(d_i e_i), 1) (paper, as printed): drop the planned step on an
    axis where it would close the gap between plan and attractor (d_i e_i < 0)."""
    return d_i if d_i * e_i >= 0.0 else 0.0


def load_damping(f_i: float, cutoff: float, scale: float) -> float:
    """phi_i(f_i) = clip(1 - s_i max(|f_i| - c_i, 0), 0, 1) (paper eq. "Damping function" as
    corrected in method.md): 1 below the cut-off, falling linearly to 0 beyond it."""
    excess = abs(f_i) - cutoff
    if excess <= 0.0:
        return 1.0
    return max(0.0, 1.0 - scale * excess)


def exit_gain(f_i: float, e_i: float) -> float:
    """varphi_i(f_i, e_i) = max(0, tanh(f_i e_i)) (paper eq. "exit"): lets the attractor move
    when the plan pulls it along the felt force, which relieves the load."""
    return max(0.0, math.tanh(f_i * e_i))


def attractor_step(
    T_att: np.ndarray,
    T_plan: np.ndarray,
    T_plan_next: np.ndarray,
    wrench: np.ndarray,
    params: RAICParams,
) -> np.ndarray:
    """One RAIC attractor update: T_att(t+1) = int(T_att(t), D d' + F e).

    With d = d(T_plan(t+1), T_plan(t)) and e = d(T_plan(t), T_att(t)):
    D = diag(max(phi_i(f_i), varphi_i)), F = diag(max(phi^fb_i(f_i), varphi_i)) (paper eqs.
    "fullDamp", "fullFbDamp"). Written axis by axis on floats: it runs every 2 ms.

    Args:
        T_att: 4x4 attractor pose at t.
        T_plan: 4x4 planned pose at t.
        T_plan_next: 4x4 planned pose at t + 1.
        wrench: ndarray(6) [fx, fy, fz, tx, ty, tz], world frame, on the tool.
        params: cut-offs and scales, e.g. ``RAICParams.from_limits(f_max_n=60, t_max_nm=10)``.

    Returns:
        The attractor pose at t + 1 (4x4).
    """
    plan = T_plan.ravel().tolist()
    d = pose_diff_flat(T_plan_next.ravel().tolist(), plan)
    e = pose_diff_flat(plan, T_att.ravel().tolist())
    f = np.asarray(wrench, dtype=float).tolist()
    c, s, c_fb, s_fb = params._lists
    step = [0.0] * 6
    for i in range(6):
        exit_term = exit_gain(f[i], e[i])
        feedforward = max(load_damping(f[i], c[i], s[i]), exit_term)  # lambda_i
        feedback = max(load_damping(f[i], c_fb[i], s_fb[i]), exit_term)  # lambda^fb_i
        step[i] = feedforward * gate_feedforward(d[i], e[i]) + feedback * e[i]
    return pose_int(T_att, step)
