"""The metal scoop: geometry in its own (TCP) frame and its mounting on the UR5e flange.

Scoop frame (``shared/notes/method.md``): origin at the tip (middle of the cutting edge), x from
heel to tip along the longitudinal axis, y across the cutting edge, z = x × y. With pitch 0 the
bowl opening faces +z: the bottom plate lies in the x-y plane behind the tip (x in [-L, 0]), the
side walls and the back wall rise along +z, the front (the cutting edge) is open.

The handle leaves the back wall (at its top, for the default 4 cm walls) towards the flange in
the direction ``handle_dir`` (scoop frame), half-way (15 degrees back from +z) between the
directions that keep the wrist above the bed at the attack pitch (+60 degrees) and at the closing
pitch (-30 degrees).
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
        wall_height_m: height of the back wall, and of the side walls at the heel, above the
            bottom plate.
        thickness_m: sheet thickness.
        handle_length_m: from the handle's mount on the back wall to the flange.
        handle_radius_m: radius of the round handle bar.
        handle_tilt_rad: handle direction, rotated back from the scoop's +z towards -x.
        mass_kg: total mass of bowl and handle (steel sheet and bar).
        wall_front_height_m: height of the side walls at the cutting edge, rising linearly to
            ``wall_height_m`` at the heel (a tapered side wall); ``None``: rectangular walls,
            ``wall_height_m`` all along.
        wall_steps: boxes per tapered side wall: the slope is built as a staircase of this many
            steps, each as high as the slope at its middle.
        handle_mount_height_m: where the handle meets the back wall, above the bottom plate. It
            stays at the 4 cm scoop's rim when the walls are made taller, so that a taller bowl
            leaves the tool's frame (TCP) and the arm's posture unchanged.
    """

    length_m: float = 0.07
    width_m: float = 0.075
    wall_height_m: float = 0.04
    thickness_m: float = 0.003
    handle_length_m: float = 0.15
    handle_radius_m: float = 0.008
    handle_tilt_rad: float = math.radians(15.0)
    mass_kg: float = 0.45
    wall_front_height_m: float | None = None
    wall_steps: int = 8
    handle_mount_height_m: float = 0.04

    def side_wall_height_m(self, x_m: np.ndarray | float) -> np.ndarray | float:
        """Height of the side walls above the bottom plate at ``x_m`` (scoop frame, -L..0)."""
        if self.wall_front_height_m is None:
            return np.full(np.shape(x_m), self.wall_height_m)
        share_to_heel = np.clip(-np.asarray(x_m) / self.length_m, 0.0, 1.0)
        return (
            self.wall_front_height_m
            + (self.wall_height_m - self.wall_front_height_m) * share_to_heel
        )

    @property
    def bowl_volume_cm3(self) -> float:
        """Geometric volume of the open bowl bounded by plate, walls and the walls' rim."""
        front = float(self.side_wall_height_m(0.0))  # the walls' height at the cutting edge
        return self.length_m * self.width_m * 0.5 * (front + self.wall_height_m) * 1e6

    @property
    def handle_dir(self) -> np.ndarray:
        """Unit vector (scoop frame) from the handle's mount on the back wall towards the flange."""
        return np.array([-math.sin(self.handle_tilt_rad), 0.0, math.cos(self.handle_tilt_rad)])

    @property
    def mount_point(self) -> np.ndarray:
        """Where the handle meets the back wall (scoop frame)."""
        return np.array([-self.length_m, 0.0, self.handle_mount_height_m])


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
        Bottom plate, two side walls (a staircase of boxes each when tapered), back wall and
        the handle bar (as a thin box).
    """
    t, L, W, H = g.thickness_m, g.length_m, g.width_m, g.wall_height_m
    parts = [BoxPart((L / 2, W / 2 + t, t / 2), (-L / 2, 0.0, -t / 2))]
    steps = 1 if g.wall_front_height_m is None else g.wall_steps
    step_length = L / steps
    for k in range(steps):  # k = 0 at the cutting edge
        x_mid = -(k + 0.5) * step_length
        h = float(g.side_wall_height_m(x_mid))
        for side in (1.0, -1.0):
            parts.append(
                BoxPart((step_length / 2, t / 2, h / 2), (x_mid, side * (W / 2 + t / 2), h / 2))
            )
    parts.append(BoxPart((t / 2, W / 2 + t, H / 2), (-L - t / 2, 0.0, H / 2)))
    mid = g.mount_point + 0.5 * g.handle_length_m * g.handle_dir
    r = g.handle_radius_m
    # A box along its local z, tilted about y by -tilt so that local z = handle_dir.
    parts.append(
        BoxPart(
            (r, r, g.handle_length_m / 2), (mid[0], mid[1], mid[2]), (0.0, -g.handle_tilt_rad, 0.0)
        )
    )
    return parts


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
        & (z <= g.side_wall_height_m(x) + heap_m)
    )
