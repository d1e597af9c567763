"""Volumes of a scoop on hardware: the operator's figure, and optionally a depth camera's.

* ``operator``: after each scoop the operator is asked for the measured volume in cm^3 (Enter
  skips). Without a terminal (stdin is not a TTY) or with ``EXCAVATE_NO_PROMPT=1`` nobody is
  asked, the figure is recorded as None, and a line says so.
* ``camera_heightmap``: with ``backend.camera`` set, a RealSense depth camera (pyrealsense2,
  ``pip install excavate[camera]``, imported only when used) takes a height map of the scoop's
  region before the descent and after the scoop; the volume is the net height removed times the
  cell area. Cells without depth in either map, or more than ``_TOOL_CLEARANCE_M`` above the
  map's median (the scoop or arm in view), are left out.
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Callable
from typing import Any

import numpy as np
from rich.console import Console
from rich.prompt import Prompt

from excavate.backends.base import BackendError, ScoopSetup
from excavate.config.ur5e import CameraConfig
from excavate.geometry import pose_from_xyz_rotvec

NO_PROMPT_ENV = "EXCAVATE_NO_PROMPT"
OPERATOR_KEY = "operator"
CAMERA_KEY = "camera_heightmap"
MAX_VOLUME_CM3 = 100_000.0
_TOOL_CLEARANCE_M = 0.03
_FRAMES_PER_MAP = 5
_SKIP_WORDS = ("", "s", "skip", "-")


def prompting_enabled() -> bool:
    """Whether an operator can be asked: stdin is a terminal and EXCAVATE_NO_PROMPT is not 1."""
    return os.environ.get(NO_PROMPT_ENV) != "1" and sys.stdin is not None and sys.stdin.isatty()


def parse_volume(text: str) -> float | None:
    """The operator's answer as cm^3, None for a skip.

    Args:
        text: what was typed.

    Returns:
        The volume, or None for an empty answer, ``s``, ``skip`` or ``-``.

    Raises:
        ValueError: not a finite number in [0, MAX_VOLUME_CM3].
    """
    text = text.strip().lower()
    if text in _SKIP_WORDS:
        return None
    value = float(text)
    if not (math.isfinite(value) and 0.0 <= value <= MAX_VOLUME_CM3):
        raise ValueError(f"a volume must be a number from 0 to {MAX_VOLUME_CM3:g} cm^3")
    return value


def ask_operator_volume(console: Console) -> float | None:
    """Ask the operator for the scoop's measured volume, until the answer is valid.

    Args:
        console: where to ask (and to say that nobody was asked).

    Returns:
        The volume in cm^3, or None when skipped or when no prompt is possible.
    """
    if not prompting_enabled():
        console.print(
            f"[yellow]volume:[/] no operator prompt (stdin is not a terminal or {NO_PROMPT_ENV}=1); "
            "recorded as None"
        )
        return None
    while True:
        answer = Prompt.ask(
            "Measured volume of this scoop in cm³ (Enter to skip)", console=console, default=""
        )
        try:
            return parse_volume(answer)
        except ValueError as exc:
            console.print(f"[red]{exc}[/]")


# --------------------------------------------------------------------------- height maps


def height_map(
    points_m: np.ndarray, region_xy_m: tuple[float, float, float, float], cell_m: float
) -> np.ndarray:
    """Mean height per grid cell of a point cloud (robot base frame).

    Args:
        points_m: (n, 3) points.
        region_xy_m: (x_min, x_max, y_min, y_max) of the map.
        cell_m: cell size.

    Returns:
        (nx, ny) heights, NaN where no point fell.
    """
    x0, x1, y0, y1 = region_xy_m
    nx = max(1, int(math.ceil((x1 - x0) / cell_m)))
    ny = max(1, int(math.ceil((y1 - y0) / cell_m)))
    ix = np.floor((points_m[:, 0] - x0) / cell_m).astype(int)
    iy = np.floor((points_m[:, 1] - y0) / cell_m).astype(int)
    inside = (ix >= 0) & (ix < nx) & (iy >= 0) & (iy < ny)
    flat = ix[inside] * ny + iy[inside]
    counts = np.bincount(flat, minlength=nx * ny)
    sums = np.bincount(flat, weights=points_m[inside, 2], minlength=nx * ny)
    with np.errstate(invalid="ignore", divide="ignore"):
        heights = np.where(counts > 0, sums / np.maximum(counts, 1), np.nan)
    return heights.reshape(nx, ny)


def removed_volume_cm3(before: np.ndarray, after: np.ndarray, cell_m: float) -> float | None:
    """Net volume taken from the bed between two height maps.

    Args:
        before: heights before the scoop.
        after: heights after it (same grid).
        cell_m: cell size.

    Returns:
        The volume in cm^3 (positive when material was removed), None without usable cells.
    """
    before, after = _bed_only(before), _bed_only(after)
    valid = np.isfinite(before) & np.isfinite(after)
    if not valid.any():
        return None
    return float(np.sum(before[valid] - after[valid]) * cell_m * cell_m * 1e6)


def _bed_only(heights: np.ndarray) -> np.ndarray:
    if not np.isfinite(heights).any():
        return heights
    return np.where(heights > np.nanmedian(heights) + _TOOL_CLEARANCE_M, np.nan, heights)


class RealSenseCamera:
    """A RealSense depth camera giving point clouds in the robot base frame.

    Args:
        config: serial, pose and range.
    """

    def __init__(self, config: CameraConfig) -> None:
        self.config = config
        self._rs: Any = None
        self._pipeline: Any = None
        self._T_base_camera = pose_from_xyz_rotvec(np.array(config.pose_m_rad))

    def open(self) -> None:
        """Start the depth stream.

        Raises:
            BackendError: pyrealsense2 is not installed or no camera answers.
        """
        try:
            import pyrealsense2 as rs  # optional extra: excavate[camera]
        except ImportError:
            raise BackendError(
                "backend.camera is set but pyrealsense2 is not installed: pip install excavate[camera]"
            ) from None
        self._rs = rs
        settings = rs.config()
        if self.config.serial:
            settings.enable_device(self.config.serial)
        settings.enable_stream(rs.stream.depth)
        pipeline = rs.pipeline()
        try:
            pipeline.start(settings)
        except RuntimeError as exc:
            raise BackendError(f"cannot start the depth camera: {exc}") from exc
        self._pipeline = pipeline

    def points(self) -> np.ndarray:
        """Points of a few depth frames, robot base frame.

        Returns:
            (n, 3) points in metres.
        """
        rs = self._rs
        clouds = []
        for _ in range(_FRAMES_PER_MAP):
            depth = self._pipeline.wait_for_frames().get_depth_frame()
            vertices = np.asanyarray(rs.pointcloud().calculate(depth).get_vertices())
            xyz = vertices.view(np.float32).reshape(-1, 3).astype(float)
            keep = (xyz[:, 2] > 0.0) & (xyz[:, 2] < self.config.max_range_m)
            clouds.append(xyz[keep])
        cam = np.concatenate(clouds)
        T = self._T_base_camera
        return cam @ T[:3, :3].T + T[:3, 3]

    def close(self) -> None:
        """Stop the stream (safe to call twice)."""
        pipeline, self._pipeline = self._pipeline, None
        if pipeline is not None:
            pipeline.stop()


class VolumeMeter:
    """Measures each scoop's volume: always the operator's figure, the camera's when configured.

    Args:
        camera: the camera settings, or None for no camera.
        console: where the operator is asked (default: stderr).
        ask: the operator prompt (tests replace it).
        camera_factory: builds the camera (tests replace it).
    """

    def __init__(
        self,
        camera: CameraConfig | None,
        console: Console | None = None,
        ask: Callable[[Console], float | None] = ask_operator_volume,
        camera_factory: Callable[[CameraConfig], RealSenseCamera] = RealSenseCamera,
    ) -> None:
        self.camera_config = camera
        self.console = console or Console(stderr=True)
        self._ask = ask
        self._camera_factory = camera_factory
        self._camera: RealSenseCamera | None = None
        self._region: tuple[float, float, float, float] | None = None
        self._before: np.ndarray | None = None

    def open(self) -> None:
        """Start the camera, if one is configured."""
        if self.camera_config is not None and self._camera is None:
            camera = self._camera_factory(self.camera_config)
            camera.open()
            self._camera = camera

    def begin(self, setup: ScoopSetup) -> None:
        """Take the 'before' height map of the scoop's region (the tool above the start).

        Args:
            setup: the scoop, for its region.
        """
        self._before = None
        if self._camera is None or self.camera_config is None:
            return
        m = self.camera_config.margin_m
        x0, x1, y0, y1 = setup.region_xy_m
        self._region = (x0 - m, x1 + m, y0 - m, y1 + m)
        self._before = height_map(self._camera.points(), self._region, self.camera_config.cell_m)

    def measure(self) -> dict[str, float | None]:
        """The volumes of the scoop that just ended.

        Returns:
            ``{"operator": ..., "camera_heightmap": ...}`` in cm^3, None where not measured.
        """
        camera_volume = None
        if self._camera is not None and self._before is not None and self._region is not None:
            assert self.camera_config is not None
            after = height_map(self._camera.points(), self._region, self.camera_config.cell_m)
            camera_volume = removed_volume_cm3(self._before, after, self.camera_config.cell_m)
        self._before = None
        return {OPERATOR_KEY: self._ask(self.console), CAMERA_KEY: camera_volume}

    def close(self) -> None:
        """Stop the camera (safe to call twice)."""
        camera, self._camera = self._camera, None
        if camera is not None:
            camera.close()
