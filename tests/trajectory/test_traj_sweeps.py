"""Every primitive setting of the paper's sweeps, alone and combined, plans a sensible scoop."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from excavate.config.experiment import PrimitivesConfig, ScoopConfig
from excavate.trajectory import plan_scoop

SWIVEL_AMPLITUDES = (math.pi / 16, math.pi / 8, 3 * math.pi / 16)
TWIST_AMPLITUDES = (math.pi / 12, math.pi / 6, math.pi / 4)
FREQUENCIES_HZ = (0.5, 1.0, 2.0)  # the paper's pi, 2 pi, 4 pi rad/s
DIVE_CURVES = (0.33, 0.66, 1.0)
LOW_F = FREQUENCIES_HZ[0]

SWEEPS = (
    [{"swivel_amplitude_rad": a, "swivel_frequency_hz": LOW_F} for a in SWIVEL_AMPLITUDES]
    + [
        {"swivel_amplitude_rad": SWIVEL_AMPLITUDES[0], "swivel_frequency_hz": f}
        for f in FREQUENCIES_HZ
    ]
    + [{"twist_amplitude_rad": a, "twist_frequency_hz": LOW_F} for a in TWIST_AMPLITUDES]
    + [
        {"twist_amplitude_rad": TWIST_AMPLITUDES[0], "twist_frequency_hz": f}
        for f in FREQUENCIES_HZ
    ]
    + [{"dive_curve": s} for s in DIVE_CURVES]
)
SWIVELS = [{}] + [
    {"swivel_amplitude_rad": a, "swivel_frequency_hz": f}
    for a, f in itertools.product(SWIVEL_AMPLITUDES, FREQUENCIES_HZ)
]
TWISTS = [{}] + [
    {"twist_amplitude_rad": a, "twist_frequency_hz": f}
    for a, f in itertools.product(TWIST_AMPLITUDES, FREQUENCIES_HZ)
]
DIVES = [{}] + [{"dive_curve": s} for s in DIVE_CURVES]
# the hidden-obstacle runs: High swivel amplitude, Low frequency, dive 0.5 (depth 0.06, drag 0.35)
OBSTACLE = {
    "swivel_amplitude_rad": 3 * math.pi / 16,
    "swivel_frequency_hz": LOW_F,
    "dive_curve": 0.5,
}


def check_plan(scoop: ScoopConfig, prims: PrimitivesConfig) -> None:
    traj = plan_scoop(scoop, prims, (0.4, -0.08))
    assert np.all(np.isfinite(traj.poses))
    z = traj.poses[:, 2, 3]
    assert z.min() == pytest.approx(scoop.surface_z_m - scoop.depth_m, abs=1e-12)
    assert z[-1] == pytest.approx(scoop.surface_z_m + scoop.lift_height_m, abs=1e-12)
    assert traj.rpy_rad[-1].tolist() == pytest.approx(
        [0.0, scoop.closing_angle_rad, scoop.heading_rad], abs=1e-12
    )
    starts = list(traj.phase_start_s.values())
    assert starts == sorted(starts)


@pytest.mark.parametrize(
    "setting", SWEEPS, ids=lambda s: ",".join(f"{k}={v:.3g}" for k, v in s.items())
)
def test_each_sweep_setting(setting: dict[str, float]) -> None:
    check_plan(ScoopConfig(), PrimitivesConfig(**setting))


def test_every_combination_of_the_sweeps() -> None:
    scoop = ScoopConfig()
    for swivel, twist, dive in itertools.product(SWIVELS, TWISTS, DIVES):
        check_plan(scoop, PrimitivesConfig(**swivel, **twist, **dive))


def test_hidden_obstacle_settings() -> None:
    check_plan(ScoopConfig(depth_m=0.06, drag_length_m=0.35), PrimitivesConfig(**OBSTACLE))
