"""Parameter-sweep statistics: excavated volume against each swept setting.

Volume rule: the paper's sweep rule, a P-stopped scoop counts as **0 cm³** whatever it held
(Parameter exploration figure, "counting P-stop events as 0"). Failed scoops are left out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from excavate.config.types import parse_angle_expression
from excavate.report.collect import Collection, Scoop
from excavate.report.stats import Interval, bootstrap_ci, mean_std

SWEEP_RULE = "P-stopped scoops count as 0 cm³ (the paper's sweep rule)"


@dataclass(frozen=True)
class SweepPoint:
    """Volume statistics of the scoops at one setting of one swept parameter on one terrain."""

    parameter: str
    terrain: str
    value: float | str
    others: tuple[tuple[str, str], ...]
    n: int
    pstops: int
    volume_mean_cm3: float
    volume_std_cm3: float
    volume_ci: Interval


def setting(scoop: Scoop, parameter: str) -> float | str:
    """The value of a swept parameter for a scoop, as a number where it is one.

    Primitive parameters are read from ``record.primitives`` (already in SI units); other grid
    values are parsed as numbers or expressions of pi, and otherwise kept as text.

    Args:
        scoop: a scoop whose ``grid_point`` holds ``parameter``.
        parameter: the dotted grid key, e.g. ``primitives.swivel_amplitude_rad``.

    Returns:
        The setting.
    """
    section, _, leaf = parameter.partition(".")
    if section == "primitives" and leaf in scoop.record.primitives:
        return float(scoop.record.primitives[leaf])
    raw: Any = scoop.record.grid_point[parameter]
    if isinstance(raw, bool) or not isinstance(raw, int | float | str):
        return str(raw)
    if isinstance(raw, str):
        try:
            return parse_angle_expression(raw)
        except ValueError:
            return raw
    return float(raw)


def sweep_volume(scoop: Scoop, volume_method: str) -> float | None:
    """A scoop's volume under the sweep rule: 0 for a P-stop, else the measured volume."""
    if scoop.record.pstop:
        return 0.0
    v = scoop.record.volume_cm3.get(volume_method)
    return None if v is None else float(v)


def build_sweep(collection: Collection, volume_method: str = "held_bulk") -> list[SweepPoint]:
    """Sweep points of every scoop with a non-empty ``grid_point``.

    Each grid key is a swept parameter; when a grid has several axes, the other axes' values
    label separate series (``others``).

    Args:
        collection: the merged runs.
        volume_method: key of ``record.volume_cm3`` used for scoops without a P-stop.

    Returns:
        Points sorted by parameter, terrain, other axes and setting.
    """
    groups: dict[tuple[str, str, tuple[tuple[str, str], ...], float | str], list[float]] = {}
    pstops: dict[tuple[str, str, tuple[tuple[str, str], ...], float | str], int] = {}
    for s in collection.scoops:
        if s.failed or not s.record.grid_point:
            continue
        v = sweep_volume(s, volume_method)
        if v is None:
            continue
        for parameter in s.record.grid_point:
            others = tuple(
                (k, str(val)) for k, val in sorted(s.record.grid_point.items()) if k != parameter
            )
            key = (parameter, s.record.terrain, others, setting(s, parameter))
            groups.setdefault(key, []).append(v)
            pstops[key] = pstops.get(key, 0) + int(bool(s.record.pstop))
    points = []
    for key, vols in groups.items():
        mean, std = mean_std(vols)
        parameter, terrain, others, value = key
        points.append(
            SweepPoint(
                parameter=parameter,
                terrain=terrain,
                value=value,
                others=others,
                n=len(vols),
                pstops=pstops[key],
                volume_mean_cm3=mean,
                volume_std_cm3=std,
                volume_ci=bootstrap_ci(vols),
            )
        )
    points.sort(key=lambda p: (p.parameter, p.terrain, p.others, _order(p.value)))
    return points


def _order(value: float | str) -> tuple[int, float, str]:
    if isinstance(value, float) and math.isfinite(value):
        return (0, value, "")
    return (1, 0.0, str(value))
