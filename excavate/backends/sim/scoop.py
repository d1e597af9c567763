"""The metal scoop: geometry in its own (TCP) frame and its mounting on the UR5e flange.

Scoop frame (``shared/notes/method.md``): origin at the tip (middle of the cutting edge), x from
heel to tip along the longitudinal axis, y across the cutting edge, z = x × y. With pitch 0 the
bowl opening faces +z: the bottom plate lies in the x-y plane behind the tip (x in [-L, 0]), the
side walls and the back wall rise along +z, the front (the cutting edge) is open.

The handle leaves the top of the back wall towards the flange in the direction ``handle_dir``
(scoop frame), half-way (15 degrees back from +z) between the directions that keep the wrist
above the bed at the attack pitch (+60 degrees) and at the closing pitch (-30 degrees).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ScoopGeometry:
    """Dimensions of the scoop (metres, kilograms).

    Attributes:
        length_m: bottom plate length, heel to tip.
        width_m: cutting-edge width (inner, between the side walls).
        wall_height_m: height of the side and back walls above the bottom plate.
        thickness_m: sheet thickness.
        handle_length_m: from the top of the back wall to the flange.
        handle_radius_m: radius of the round handle bar.
        handle_tilt_rad: handle direction, rotated back from the scoop's +z towards -x.
        mass_kg: total mass of bowl and handle (steel sheet and bar).
        edge_bevel_rad: None: the bottom plate ends in a square face ``thickness_m`` high. An
            angle: the plate's front ``thickness_m / tan(angle)`` is a wedge, sharp at the plate's
            top (inside) face, its underside bevelled up to the tip at that angle, as a
            sharpened cutting edge is (:func:`edge_bevel_vertices`).
    """

    length_m: float = 0.07
    width_m: float = 0.075
    wall_height_m: float = 0.04
    thickness_m: float = 0.003
    handle_length_m: float = 0.15
    handle_radius_m: float = 0.008
    handle_tilt_rad: float = math.radians(15.0)
    mass_kg: float = 0.45
    edge_bevel_rad: float | None = None

    def __post_init__(self) -> None:
        if self.edge_bevel_rad is not None and not 0.0 < self.edge_bevel_rad < math.pi / 2:
            raise ValueError(f"edge_bevel_rad must be in (0, pi/2), got {self.edge_bevel_rad!r}")

    @property
    def bevel_length_m(self) -> float:
        """How far behind the tip the underside's bevel reaches (0 for a square edge)."""
        if self.edge_bevel_rad is None:
            return 0.0
        return self.thickness_m / math.tan(self.edge_bevel_rad)

    @property
    def bowl_volume_cm3(self) -> float:
        """Geometric volume of the open box bounded by plate, walls and the rim plane."""
        return self.length_m * self.width_m * self.wall_height_m * 1e6

    @property
    def handle_dir(self) -> np.ndarray:
        """Unit vector (scoop frame) from the top of the back wall towards the flange."""
        return np.array([-math.sin(self.handle_tilt_rad), 0.0, math.cos(self.handle_tilt_rad)])

    @property
    def mount_point(self) -> np.ndarray:
        """Where the handle meets the back wall (scoop frame)."""
        return np.array([-self.length_m, 0.0, self.wall_height_m])


@dataclass(frozen=True)
class BoxPart:
    """One box of the scoop's compound collision shape, in the scoop frame."""

    half_extents: tuple[float, float, float]
    center: tuple[float, float, float]
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)


def scoop_parts(g: ScoopGeometry) -> list[BoxPart]:
    """Boxes making up the bowl and the handle (scoop frame).

    The bottom plate's top face is the x-y plane, so the tip (origin) lies on the cutting edge.

    Args:
        g: the scoop geometry.

    Returns:
        Bottom plate (less the wedge of a bevelled edge, :func:`edge_bevel_vertices`), two side
        walls, back wall and the handle bar (as a thin box).
    """
    t, L, W, H = g.thickness_m, g.length_m, g.width_m, g.wall_height_m
    plate = L - g.bevel_length_m  # the bevel's wedge (edge_bevel_vertices) makes up the rest
    parts = [
        BoxPart((plate / 2, W / 2 + t, t / 2), (-L + plate / 2, 0.0, -t / 2)),
        BoxPart((L / 2, t / 2, H / 2), (-L / 2, W / 2 + t / 2, H / 2)),
        BoxPart((L / 2, t / 2, H / 2), (-L / 2, -(W / 2 + t / 2), H / 2)),
        BoxPart((t / 2, W / 2 + t, H / 2), (-L - t / 2, 0.0, H / 2)),
    ]
    mid = g.mount_point + 0.5 * g.handle_length_m * g.handle_dir
    r = g.handle_radius_m
    # A box along its local z, tilted about y by -tilt so that local z = handle_dir.
    parts.append(
        BoxPart(
            (r, r, g.handle_length_m / 2), (mid[0], mid[1], mid[2]), (0.0, -g.handle_tilt_rad, 0.0)
        )
    )
    return parts


def edge_bevel_vertices(g: ScoopGeometry) -> np.ndarray | None:
    """The wedge at the front of the bottom plate of a bevelled edge (scoop frame), or None.

    A triangular prism across the plate's width: its top face continues the plate's top (inside)
    face to the tip, its back face meets the plate's front face, its underside rises from the
    plate's underside to the cutting edge at ``edge_bevel_rad``. The tip stays at the origin.

    Args:
        g: the scoop geometry.

    Returns:
        (6, 3) vertices, or None for a square edge.
    """
    if g.edge_bevel_rad is None:
        return None
    b, t, half = g.bevel_length_m, g.thickness_m, g.width_m / 2 + g.thickness_m
    return np.array(
        [[x, y, z] for y in (-half, half) for x, z in ((0.0, 0.0), (-b, 0.0), (-b, -t))]
    )


def flange_to_tip(g: ScoopGeometry) -> np.ndarray:
    """The 4x4 transform of the tip (TCP) frame in the UR5e flange (tool0) frame.

    The flange z axis points along the handle towards the scoop; the flange y axis is the scoop's
    y axis (across the cutting edge).

    Args:
        g: the scoop geometry.

    Returns:
        T_flange_tip (4x4).
    """
    z_f = -g.handle_dir
    y_f = np.array([0.0, 1.0, 0.0])
    x_f = np.cross(y_f, z_f)
    T_tip_flange = np.eye(4)
    T_tip_flange[:3, :3] = np.column_stack([x_f, y_f, z_f])
    T_tip_flange[:3, 3] = g.mount_point + g.handle_length_m * g.handle_dir
    return np.linalg.inv(T_tip_flange)


def points_in_bowl(
    points_tip: np.ndarray, g: ScoopGeometry, margin_m: float, heap_m: float
) -> np.ndarray:
    """Which points (scoop frame) lie inside the bowl, including a heap above the rim.

    Args:
        points_tip: (N, 3) positions in the scoop frame.
        g: the scoop geometry.
        margin_m: tolerance added on the open front and the sides (a grain's radius).
        heap_m: how far above the rim plane (z = wall height) material still counts as held.

    Returns:
        Boolean mask (N,).
    """
    x, y, z = points_tip[:, 0], points_tip[:, 1], points_tip[:, 2]
    return (
        (x >= -g.length_m)
        & (x <= margin_m)
        & (np.abs(y) <= g.width_m / 2 + margin_m)
        & (z >= 0.0)
        & (z <= g.wall_height_m + heap_m)
    )
