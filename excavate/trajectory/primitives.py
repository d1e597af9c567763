"""The swivel, twist and dive primitives (paper: Swivel, Twist and Dive Primitive, eqs. 2-5).

Swivel and twist are oscillations of yaw and roll (:func:`oscillation_rad`). The dive replaces the
PDS penetration and the first ``s l`` of the drag by a blend of the PDS polyline and a quadratic
Bezier curve (:class:`DiveSegment`); ``docs/trajectory.md`` gives the exact reading of eq. 4 and
eq. 5 that this module implements.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.interpolate import CubicHermiteSpline

from excavate.trajectory.pds import penetration_run_m

__all__ = ["oscillation_rad", "DiveSegment"]

_CELLS_PER_LEG = 8192  # retiming grid resolution on each leg of the dive curve
_MIN_CURVE_FRACTION = 1e-7  # s*l below this share of the attack line: treated as straight


def oscillation_rad(
    t_s: np.ndarray,
    amplitude_rad: float,
    frequency_hz: float,
    active_until_s: float,
    return_duration_s: float,
) -> np.ndarray:
    """Swivel yaw offset (eq. 2) or twist roll (eq. 3) with its return to zero.

    ``A sin(2 pi f t)`` from t = 0 to ``active_until_s`` (t2, the end of the drag); then the value
    reached at t2 goes linearly to 0 over ``return_duration_s`` (the scoop phase); 0 afterwards.
    The angle is therefore continuous, and zero from the end of the scoop phase on.

    Args:
        t_s: (N,) times.
        amplitude_rad: A_swivel or A_twist.
        frequency_hz: f_swivel or f_twist (ordinary frequency, the sine's argument is 2 pi f t).
        active_until_s: t2, end of the oscillation.
        return_duration_s: duration of the linear return (the scoop phase), > 0.

    Returns:
        ndarray(N) of angles in radians.
    """
    t = np.asarray(t_s, dtype=float)
    omega = 2.0 * math.pi * frequency_hz
    at_end = amplitude_rad * math.sin(omega * active_until_s)
    remaining = 1.0 - np.clip((t - active_until_s) / return_duration_s, 0.0, 1.0)
    return np.where(t < active_until_s, amplitude_rad * np.sin(omega * t), at_end * remaining)


class DiveSegment:
    """The penetrate phase of a plan: the dive curve p_dive (eq. 4) with its pitch (eq. 5).

    In the heading plane (run along the heading from p, rise above the surface) with
    ``A = (d / tan(pitch_a), -d)`` the PDS drag-start point and ``H = (s l, 0)``:

    * PDS polyline ``Q(u)``: p -> A -> A + H at constant speed in u (u = arc-length fraction).
    * Bezier ``B(u) = 2 u (1 - u) A + u^2 (A + H)`` with control points p, A, A + H.
    * ``P(u) = (1 - s) Q(u) + s B(u)`` (eq. 4); it ends at depth d with a horizontal tangent, where
      the straight drag of the remaining ``(1 - s) l`` takes over.
    * Pitch ``(1 - s) pitch_a + s atan2(-B'_z, |B'_xy|)`` (eq. 5 on the Bezier, sign flipped so a
      descending tangent gives a positive pitch): exactly the attack pitch at s = 0, exactly
      tangent to the path at s = 1, continuous in time for every s.
    * Timing: the tip moves along P at ``v_d + (v_p - v_d) gamma / pitch_a``, gamma the slope
      angle of P (penetrate speed while descending at the attack angle, drag speed while
      horizontal); u(t) is obtained by integrating ``dt/du = |P'| / v`` and a cubic Hermite
      interpolant with the exact slopes.

    With ``s l = 0`` all control points lie on the attack line and the segment is the straight PDS
    penetration, evaluated in closed form (so s = 0 is exactly PDS); ``s l`` below 1e-7 of the
    attack-line length (nanometres) is treated the same way: such a bend is no path to follow.

    Args:
        attack_pitch_rad: pitch_a in (0, pi/2) (:func:`~.pds.attack_pitch_rad`).
        depth_m: d.
        drag_length_m: l, the PDS drag length.
        dive_curve: s in [0, 1].
        penetrate_speed_m_s: v_p.
        drag_speed_m_s: v_d.

    Attributes:
        duration_s: t1, the duration of the segment (the penetrate phase).
        curve_drag_m: the part ``s l`` of the drag absorbed by the curve.
        straight_drag_m: ``(1 - s) l``, left for the straight drag phase.
        end_run_m: run of the end point ``A + H``, at depth d.
        end_pitch_rad: pitch at the end, ``(1 - s) pitch_a`` (``pitch_a`` when straight).
        is_straight: whether the segment is the straight attack line.
    """

    def __init__(
        self,
        attack_pitch_rad: float,
        depth_m: float,
        drag_length_m: float,
        dive_curve: float,
        penetrate_speed_m_s: float,
        drag_speed_m_s: float,
    ) -> None:
        if not 0.0 <= dive_curve <= 1.0:
            raise ValueError(f"dive curve s must be in [0, 1], got {dive_curve!r}")
        self.attack_pitch_rad = attack_pitch_rad
        self.depth_m = depth_m
        self.dive_curve = dive_curve
        self.penetrate_speed_m_s = penetrate_speed_m_s
        self.drag_speed_m_s = drag_speed_m_s
        self._run_a = penetration_run_m(depth_m, attack_pitch_rad)
        self._attack_len = math.hypot(self._run_a, depth_m)
        self.is_straight = dive_curve * drag_length_m < _MIN_CURVE_FRACTION * self._attack_len
        self.curve_drag_m = 0.0 if self.is_straight else dive_curve * drag_length_m
        self.straight_drag_m = drag_length_m - self.curve_drag_m
        if self.is_straight:
            self.duration_s = self._attack_len / penetrate_speed_m_s
            self.end_pitch_rad = attack_pitch_rad
        else:
            self._build_timing()
            self.end_pitch_rad = (1.0 - dive_curve) * attack_pitch_rad
        self.end_run_m = self._run_a + self.curve_drag_m

    def _path_derivative(self, u: np.ndarray, leg: int) -> tuple[np.ndarray, np.ndarray]:
        """dP/du (run, rise) on leg 0 (PDS penetration part of Q) or leg 1 (PDS drag part)."""
        s, a, d, L = self.dive_curve, self._run_a, self.depth_m, self.curve_drag_m
        total = self._attack_len + L
        if leg == 0:
            q_run, q_rise = total * a / self._attack_len, -total * d / self._attack_len
        else:
            q_run, q_rise = total, 0.0
        b_run = 2.0 * (1.0 - u) * a + 2.0 * u * L
        b_rise = -2.0 * (1.0 - u) * d
        return (1.0 - s) * q_run + s * b_run, (1.0 - s) * q_rise + s * b_rise

    def _build_timing(self) -> None:
        """Tabulate t(u) per leg and build the Hermite interpolants u(t), in time from leg start."""
        total = self._attack_len + self.curve_drag_m
        u_break = self._attack_len / total
        spans = ((0.0, u_break), (u_break, self.curve_drag_m / total))  # (start, width) in u
        self._legs: list[tuple[float, CubicHermiteSpline]] = []
        t_start = 0.0
        for leg, (u0, width) in enumerate(spans):
            u = u0 + width * np.linspace(0.0, 1.0, _CELLS_PER_LEG + 1)
            d_run, d_rise = self._path_derivative(u, leg)
            slope = np.clip(np.arctan2(-d_rise, d_run) / self.attack_pitch_rad, 0.0, 1.0)
            speed = self.drag_speed_m_s + (self.penetrate_speed_m_s - self.drag_speed_m_s) * slope
            dt_du = np.hypot(d_run, d_rise) / speed
            t_local = np.zeros_like(u)
            t_local[1:] = np.cumsum(0.5 * (dt_du[1:] + dt_du[:-1]) * (width / _CELLS_PER_LEG))
            self._legs.append((t_start, CubicHermiteSpline(t_local, u, 1.0 / dt_du)))
            t_start += float(t_local[-1])
        self.duration_s = t_start

    def _u_at(self, t_s: np.ndarray) -> np.ndarray:
        """Curve parameter u at times t (curved case only)."""
        t = np.clip(t_s, 0.0, self.duration_s)
        (_, first), (second_start, second) = self._legs
        on_first = t < second_start
        u = np.empty_like(t)
        u[on_first] = first(t[on_first])
        u[~on_first] = second(t[~on_first] - second_start)
        return np.clip(u, 0.0, 1.0)

    def evaluate(self, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Tip run, rise and pitch at times ``t_s`` in [0, duration_s] (eqs. 4 and 5).

        Args:
            t_s: (N,) times from the start of the penetration.

        Returns:
            (run_m, rise_m, pitch_rad), each ndarray(N), in the heading plane.
        """
        t = np.asarray(t_s, dtype=float)
        a, d, p_a = self._run_a, self.depth_m, self.attack_pitch_rad
        if self.is_straight:
            frac = np.clip(t / self.duration_s, 0.0, 1.0)
            return a * frac, -d * frac, np.full_like(t, p_a)
        s, L, attack_len = self.dive_curve, self.curve_drag_m, self._attack_len
        u = self._u_at(t)
        along = u * (attack_len + L)
        on_attack = np.minimum(along, attack_len)
        q_run = on_attack * (a / attack_len) + np.maximum(along - attack_len, 0.0)
        q_rise = -on_attack * (d / attack_len)
        w_ctrl, w_end = 2.0 * u * (1.0 - u), u * u
        b_run = (w_ctrl + w_end) * a + w_end * L
        b_rise = -(w_ctrl + w_end) * d
        tangent = np.arctan2((1.0 - u) * d, (1.0 - u) * a + u * L)
        pitch = (1.0 - s) * p_a + s * tangent
        return (1.0 - s) * q_run + s * b_run, (1.0 - s) * q_rise + s * b_rise, pitch
