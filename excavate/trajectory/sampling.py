"""The time grid of a plan: samples at the control period, the last one exactly at the end.

The plan is sampled by time (method.md: "sampled at the control rate by time"). Sample ``k`` is at
``k * dt`` for every ``k * dt`` before the end time, and one more sample is placed exactly at the
end time, so the last interval is at most one period (up to a relative tolerance of 1e-6 of a
period, which absorbs the rounding of ``end / dt`` and avoids a spurious near-zero last step).
Phase boundaries are not moved onto the grid: a sample belongs to the phase whose half-open
interval ``[start, next start)`` contains it, and the final sample belongs to the last phase.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["sample_times", "phase_indices"]

_STEP_ROUNDING = 1e-6


def sample_times(end_s: float, dt_s: float) -> np.ndarray:
    """Sample times ``0, dt, 2 dt, ...`` with the last sample exactly at ``end_s``.

    Args:
        end_s: end time of the plan, > 0.
        dt_s: control period, > 0.

    Returns:
        ndarray(N) of increasing times, ``t[0] == 0`` and ``t[-1] == end_s``.

    Raises:
        ValueError: ``end_s`` or ``dt_s`` not positive and finite.
    """
    if not (math.isfinite(end_s) and end_s > 0.0):
        raise ValueError(f"end time must be positive and finite, got {end_s!r}")
    if not (math.isfinite(dt_s) and dt_s > 0.0):
        raise ValueError(f"dt_s must be positive and finite, got {dt_s!r}")
    n_steps = max(1, math.ceil(end_s / dt_s - _STEP_ROUNDING))
    t = np.arange(n_steps + 1, dtype=float) * dt_s
    t[-1] = end_s
    return t


def phase_indices(t_s: np.ndarray, boundaries_s: tuple[float, ...]) -> np.ndarray:
    """Index of the phase each sample falls in.

    Args:
        t_s: sample times.
        boundaries_s: start times of the second, third, ... phase, non-decreasing. A phase of zero
            duration (two equal boundaries) receives no sample.

    Returns:
        ndarray(N) of int8: 0 before the first boundary, 1 from the first up to the second, ...
    """
    return np.searchsorted(np.asarray(boundaries_s, dtype=float), t_s, side="right").astype(np.int8)
