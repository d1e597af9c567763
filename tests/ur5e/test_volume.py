"""Operator volumes and the camera's height-map difference (no camera needed)."""

from __future__ import annotations

import numpy as np
import pytest
from rich.console import Console

from excavate.backends.base import ScoopSetup
from excavate.backends.ur5e.volume import (
    VolumeMeter,
    ask_operator_volume,
    height_map,
    parse_volume,
    removed_volume_cm3,
)
from excavate.config.ur5e import CameraConfig


def test_parse_volume():
    assert parse_volume(" 84.5 ") == 84.5
    for skip in ("", "s", "skip", "-"):
        assert parse_volume(skip) is None
    for bad in ("-3", "nan", "inf", "lots"):
        with pytest.raises(ValueError):
            parse_volume(bad)


def test_no_prompt_records_none_and_says_so():
    console = Console(record=True)
    assert ask_operator_volume(console) is None  # EXCAVATE_NO_PROMPT=1 (conftest)
    assert "recorded as None" in console.export_text()


def _bed(removed: bool) -> np.ndarray:
    """A flat bed at z = 0 sampled every 2 mm over 0.2 x 0.2 m, with a 5 cm x 5 cm x 2 cm pit."""
    g = np.arange(0.001, 0.2, 0.002)
    x, y = np.meshgrid(g, g, indexing="ij")
    z = np.zeros_like(x)
    if removed:
        z[(x > 0.05) & (x < 0.1) & (y > 0.05) & (y < 0.1)] = -0.02
    return np.column_stack([x.ravel(), y.ravel(), z.ravel()])


def test_height_map_difference_is_the_removed_volume():
    region, cell = (0.0, 0.2, 0.0, 0.2), 0.01
    before, after = height_map(_bed(False), region, cell), height_map(_bed(True), region, cell)
    assert before.shape == (20, 20)
    assert removed_volume_cm3(before, after, cell) == pytest.approx(50.0, rel=0.01)  # 5x5x2 cm
    empty = np.full((2, 2), np.nan)
    assert removed_volume_cm3(empty, empty, cell) is None


def test_the_tool_in_view_is_left_out():
    region, cell = (0.0, 0.2, 0.0, 0.2), 0.01
    seen = _bed(False)
    seen[(seen[:, 0] < 0.03) & (seen[:, 1] < 0.03), 2] = 0.08  # the scoop above the start
    before, after = height_map(seen, region, cell), height_map(_bed(True), region, cell)
    assert removed_volume_cm3(before, after, cell) == pytest.approx(50.0, rel=0.01)


class FakeCamera:
    def __init__(self, config: CameraConfig) -> None:
        self.clouds = [_bed(False), _bed(True)]
        self.opened = self.closed = False

    def open(self) -> None:
        self.opened = True

    def points(self) -> np.ndarray:
        return self.clouds.pop(0)

    def close(self) -> None:
        self.closed = True


def test_volume_meter_with_a_camera():
    config = CameraConfig(pose_m_rad=(0.1, 0.1, 0.8, 3.14159, 0, 0), cell_m=0.01, margin_m=0.0)
    cameras: list[FakeCamera] = []

    def factory(c: CameraConfig) -> FakeCamera:
        cameras.append(FakeCamera(c))
        return cameras[-1]

    meter = VolumeMeter(config, ask=lambda console: 42.0, camera_factory=factory)
    meter.open()
    setup = ScoopSetup(np.eye(4), 0, 0, "c", region_xy_m=(0.0, 0.2, 0.0, 0.2))
    meter.begin(setup)
    volumes = meter.measure()
    meter.close()
    meter.close()
    assert volumes["operator"] == 42.0
    assert volumes["camera_heightmap"] == pytest.approx(50.0, rel=0.01)
    assert cameras[0].opened and cameras[0].closed


def test_volume_meter_without_a_camera():
    meter = VolumeMeter(None, ask=lambda console: None)
    meter.open()
    assert meter.measure() == {"operator": None, "camera_heightmap": None}
