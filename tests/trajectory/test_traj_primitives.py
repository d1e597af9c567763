"""Swivel (eq. 2) and twist (eq. 3): active through penetrate and drag, back to 0 in the scoop."""

from __future__ import annotations

import math

import numpy as np
import pytest
from traj_helpers import phase_mask

from excavate.config.experiment import PrimitivesConfig, ScoopConfig
from excavate.trajectory import plan_scoop
from excavate.trajectory.primitives import oscillation_rad

START = (0.45, 0.05)


@pytest.mark.parametrize("dive", [0.0, 0.5])
def test_swivel_only(paper_scoop: ScoopConfig, dive: float) -> None:
    A, f = 3 * math.pi / 16, 1.0
    traj = plan_scoop(
        paper_scoop,
        PrimitivesConfig(swivel_amplitude_rad=A, swivel_frequency_hz=f, dive_curve=dive),
        START,
    )
    t = traj.t_s
    active = phase_mask(traj, "penetrate") | phase_mask(traj, "drag")
    offset = traj.rpy_rad[:, 2] - paper_scoop.heading_rad
    np.testing.assert_allclose(offset[active], A * np.sin(2 * math.pi * f * t[active]), atol=1e-12)
    assert np.all(traj.rpy_rad[:, 0] == 0.0)
    t2 = traj.phase_start_s["scoop"]
    sc = phase_mask(traj, "scoop")
    tau = (t[sc] - t2) / paper_scoop.scoop_duration_s
    np.testing.assert_allclose(
        offset[sc], A * math.sin(2 * math.pi * f * t2) * (1 - tau), atol=1e-12
    )
    np.testing.assert_allclose(offset[phase_mask(traj, "lift")], 0.0, atol=1e-15)
    assert traj.rpy_rad[-1, 2] == pytest.approx(paper_scoop.heading_rad, abs=1e-15)
    # the swivel turns the scoop about the tip: it does not move the tip
    plain = plan_scoop(paper_scoop, PrimitivesConfig(dive_curve=dive), START)
    np.testing.assert_array_equal(traj.poses[:, :3, 3], plain.poses[:, :3, 3])


@pytest.mark.parametrize("dive", [0.0, 1.0])
def test_twist_only(paper_scoop: ScoopConfig, dive: float) -> None:
    A, f = math.pi / 4, 2.0
    traj = plan_scoop(
        paper_scoop,
        PrimitivesConfig(twist_amplitude_rad=A, twist_frequency_hz=f, dive_curve=dive),
        START,
    )
    t = traj.t_s
    active = phase_mask(traj, "penetrate") | phase_mask(traj, "drag")
    np.testing.assert_allclose(
        traj.rpy_rad[active, 0], A * np.sin(2 * math.pi * f * t[active]), atol=1e-12
    )
    assert np.all(traj.rpy_rad[:, 2] == paper_scoop.heading_rad)
    np.testing.assert_allclose(traj.rpy_rad[phase_mask(traj, "lift"), 0], 0.0, atol=1e-15)
    assert traj.rpy_rad[-1, 0] == pytest.approx(0.0, abs=1e-15)
    # twist is roll about the scoop's own x axis: the axis is unchanged, the edge turns about it
    plain = plan_scoop(paper_scoop, PrimitivesConfig(dive_curve=dive), START)
    np.testing.assert_allclose(traj.poses[:, :3, 0], plain.poses[:, :3, 0], atol=1e-15)


def test_oscillation_is_continuous_at_the_end_of_the_drag() -> None:
    t2, back = 3.3, 1.5
    eps = 1e-9
    t = np.array([t2 - eps, t2, t2 + eps, t2 + back, t2 + back + 1.0])
    y = oscillation_rad(t, 0.4, 0.7, t2, back)
    assert y[0] == pytest.approx(y[1], abs=1e-8) and y[1] == pytest.approx(y[2], abs=1e-8)
    assert y[1] == pytest.approx(0.4 * math.sin(2 * math.pi * 0.7 * t2))
    assert y[3] == 0.0 and y[4] == 0.0
