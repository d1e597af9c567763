"""What the gain tuner measures in a scoop's time series: depth reached and ringing on contact.

Both read the CSV columns of :data:`excavate.records.TIMESERIES_COLUMNS` (docs/tune.md defines
them precisely):

* **Depth reached**: the largest depth of the *measured* tip below its start height (the terrain
  surface) over the penetrate and drag phases, as a fraction of the planned depth ``depth_m``.
* **Ringing**: in a window of ``window_s`` after first contact (the first sample whose force norm
  reaches ``contact_force_n``), the tracking error ``e = p_meas - p_plan`` of each translational
  axis is scanned for *reversals*: changes of direction after a swing of at least ``deadband_m``
  (a zig-zag with hysteresis, so sensor noise smaller than the deadband never counts). The metric
  is the largest reversal count over x, y, z; ``ringing_m`` is the largest swing between two
  turning points.
  An over-damped response has 0 reversals, one overshoot that settles has 1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DIG_PHASES = ("penetrate", "drag")


@dataclass(frozen=True)
class RingingSpec:
    """How ringing is measured.

    Attributes:
        contact_force_n: force norm that marks first contact.
        window_s: length of the window after first contact.
        deadband_m: smallest swing of the tracking error that counts as a reversal.
    """

    contact_force_n: float = 6.0
    window_s: float = 0.5
    deadband_m: float = 5e-4


@dataclass(frozen=True)
class Ringing:
    """Ringing of one scoop after first contact.

    Attributes:
        contact_t_s: time of first contact (None: the force never reached the threshold).
        reversals: largest reversal count over the x, y, z tracking errors.
        ringing_m: largest swing between two turning points (0 without a reversal).
    """

    contact_t_s: float | None
    reversals: int
    ringing_m: float


def depth_reached_m(ts: dict[str, np.ndarray]) -> float:
    """Deepest measured tip position below the start height during penetrate and drag.

    Args:
        ts: the scoop's time series (see :func:`excavate.records.read_timeseries`).

    Returns:
        Depth in m (0 when the scoop never dug or never got to the penetrate phase).
    """
    if len(ts["t_s"]) == 0:
        return 0.0
    mask = np.isin(ts["phase"], DIG_PHASES)
    if not mask.any():
        return 0.0
    surface = ts["plan_z_m"][0]
    return float(max(0.0, np.max(surface - ts["meas_z_m"][mask])))


def reversals(x: np.ndarray, deadband: float) -> tuple[int, float]:
    """Direction changes of ``x`` after swings of at least ``deadband`` (zig-zag with hysteresis).

    Args:
        x: a signal.
        deadband: the smallest swing that counts.

    Returns:
        (number of reversals, largest swing between two turning points; the first approach from
        ``x[0]`` to the first turning point is not a swing).
    """
    turning: list[float] = []
    if len(x) == 0:
        return 0, 0.0
    direction = 0
    anchor = extreme = float(x[0])
    for v in map(float, x[1:]):
        if direction == 0:
            if abs(v - anchor) >= deadband:
                direction = 1 if v > anchor else -1
                extreme = v
        elif (v - extreme) * direction > 0:
            extreme = v
        elif abs(v - extreme) >= deadband:
            turning.append(extreme)
            extreme, direction = v, -direction
    if not turning:
        return 0, 0.0
    points = np.array([*turning, extreme])
    return len(turning), float(np.max(np.abs(np.diff(points))))


def ringing(ts: dict[str, np.ndarray], spec: RingingSpec) -> Ringing:
    """The ringing metric of one scoop (module docstring).

    Args:
        ts: the scoop's time series.
        spec: contact threshold, window and deadband.

    Returns:
        Contact time, reversal count and largest counted swing.
    """
    force = np.linalg.norm(np.column_stack([ts["fx_n"], ts["fy_n"], ts["fz_n"]]), axis=1)
    hits = np.flatnonzero(force >= spec.contact_force_n)
    if len(hits) == 0:
        return Ringing(None, 0, 0.0)
    t = ts["t_s"]
    t_c = float(t[hits[0]])
    window = (t >= t_c) & (t <= t_c + spec.window_s)
    worst, swing = 0, 0.0
    for axis in ("x", "y", "z"):
        error = ts[f"meas_{axis}_m"][window] - ts[f"plan_{axis}_m"][window]
        n, s = reversals(error, spec.deadband_m)
        worst, swing = max(worst, n), max(swing, s)
    return Ringing(t_c, worst, swing)
