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
from excavate.geometry import pose_diff_flat, pose_int_flat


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
    "fullDamp", "fullFbDamp"). The control loop calls :func:`attractor_step_flat` directly.

    Args:
        T_att: 4x4 attractor pose at t.
        T_plan: 4x4 planned pose at t.
        T_plan_next: 4x4 planned pose at t + 1.
        wrench: ndarray(6) [fx, fy, fz, tx, ty, tz], world frame, on the tool.
        params: cut-offs and scales, e.g. ``RAICParams.from_limits(f_max_n=60, t_max_nm=10)``.

    Returns:
        The attractor pose at t + 1 (4x4).
    """
    flat = attractor_step_flat(
        T_att.ravel().tolist(),
        T_plan.ravel().tolist(),
        T_plan_next.ravel().tolist(),
        np.asarray(wrench, dtype=float).tolist(),
        params,
    )
    return np.array(flat).reshape(4, 4)


def attractor_step_flat(
    att: list[float],
    plan: list[float],
    plan_next: list[float],
    wrench: list[float],
    params: RAICParams,
) -> list[float]:
    """:func:`attractor_step` on poses given as 16 row-major floats: the 500 Hz form.

    Written axis by axis on floats, with :func:`load_damping`, :func:`exit_gain` and
    :func:`gate_feedforward` inlined (same operations, same results): it runs every 2 ms.

    Args:
        att: T_att(t) as ``T_att.ravel().tolist()``.
        plan: T_plan(t), likewise.
        plan_next: T_plan(t + 1), likewise.
        wrench: [fx, fy, fz, tx, ty, tz] as floats.
        params: cut-offs and scales.

    Returns:
        T_att(t + 1) as 16 row-major floats.
    """
    d = pose_diff_flat(plan_next, plan)
    e = pose_diff_flat(plan, att)
    c, s, c_fb, s_fb = params._lists
    step = []
    for f_i, e_i, d_i, c_i, s_i, c_fb_i, s_fb_i in zip(wrench, e, d, c, s, c_fb, s_fb, strict=True):
        # Each "x if x > 0.0 else 0.0" is max(0.0, x), and "a if a > b else b" is max(b, a),
        # written out because the builtin's call costs more than the comparison.
        # varphi_i = max(0, tanh(f_i e_i)) (eq. "exit")
        exit_term = math.tanh(f_i * e_i)
        exit_term = exit_term if exit_term > 0.0 else 0.0
        # phi_i = clip(1 - s_i max(|f_i| - c_i, 0), 0, 1) (eq. "Damping function")
        excess = abs(f_i) - c_i
        phi = 1.0 if excess <= 0.0 else 1.0 - s_i * excess
        phi = phi if phi > 0.0 else 0.0
        # phi^fb_i, the same with the feedback cut-off and scale
        excess = abs(f_i) - c_fb_i
        phi_fb = 1.0 if excess <= 0.0 else 1.0 - s_fb_i * excess
        phi_fb = phi_fb if phi_fb > 0.0 else 0.0
        feedforward = exit_term if exit_term > phi else phi  # lambda_i = max(phi_i, varphi_i)
        feedback = exit_term if exit_term > phi_fb else phi_fb  # lambda^fb_i
        # d'_i = d_i * min(1 + sign(d_i e_i), 1): the planned step, gated
        gated = d_i if d_i * e_i >= 0.0 else 0.0
        step.append(feedforward * gated + feedback * e_i)
    return pose_int_flat(att, step)
