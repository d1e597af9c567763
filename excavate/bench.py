"""``excavate bench``: how fast the hot loops are, measured side by side in one run.

The control step is timed inside the real loop (:func:`excavate.control.loop.run_scoop`) against a
backend that does nothing, so the figure is the loop's own cost per 2 ms period: trajectory sample,
RAIC attractor update, admittance step, pose operations and recording.
"""

from __future__ import annotations

import numpy as np

from excavate.backends.base import Backend, Observation, ScoopSetup
from excavate.config.experiment import Condition
from excavate.control.loop import run_scoop
from excavate.trajectory import plan_scoop

#: The reference condition of the benchmarks: RAIC with swivel, twist and dive, the heaviest step.
REFERENCE_CONDITION = {
    "name": "reference",
    "controller": {"type": "raic"},
    "primitives": {
        "swivel_amplitude_rad": "3*pi/16",
        "swivel_frequency_hz": 0.5,
        "twist_amplitude_rad": "pi/12",
        "twist_frequency_hz": 0.5,
        "dive_curve": 0.66,
    },
}


class _NullBackend(Backend):
    """Reports a fixed mid-scoop load and ignores commands: isolates the loop's own cost."""

    def __init__(self) -> None:
        self._obs: Observation | None = None

    def connect(self) -> None:
        pass

    def disconnect(self) -> None:
        pass

    def prepare_scoop(self, setup: ScoopSetup) -> Observation:
        self._obs = Observation(
            0.0, setup.start_pose.copy(), np.array([-20.0, 3.0, 5.0, 0.5, 1.0, 0.2])
        )
        return self._obs

    def read(self) -> Observation:
        assert self._obs is not None
        return self._obs

    def command(self, pose: np.ndarray) -> None:
        pass

    def halt(self) -> None:
        pass

    def withdraw(self, lift_m: float) -> None:
        pass

    def measure_volume(self) -> dict[str, float | None]:
        return {}


def control_step_us(repeats: int = 3) -> dict[str, float]:
    """Median and p99 of the loop's cost per control period, in microseconds.

    Args:
        repeats: whole reference scoops to time (about 6000 periods each).

    Returns:
        ``{"median_us", "p99_us", "periods"}`` over all repeats.
    """
    condition = Condition.model_validate(REFERENCE_CONDITION)
    trajectory = plan_scoop(condition.scoop, condition.primitives, (0.40, 0.0))
    setup = ScoopSetup(
        trajectory.poses[0],
        seed=0,
        trial=0,
        condition="reference",
        region_xy_m=trajectory.region_xy_m(),
    )
    backend = _NullBackend()
    samples = []
    for _ in range(repeats):
        result = run_scoop(backend, condition, trajectory, setup)
        samples.append(result.periods_s)
    us = np.concatenate(samples) * 1e6
    return {
        "median_us": float(np.median(us)),
        "p99_us": float(np.percentile(us, 99)),
        "periods": int(len(us)),
    }
