"""Synthetic run folders with known numbers, written through excavate.records like a real run (a
module of its own, not ``conftest``, so that a run of only some test folders imports the right
one)."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from excavate.records import TIMESERIES_COLUMNS, ScoopRecord, timeseries_csv, write_scoop


@dataclass
class Spec:
    """One condition of a synthetic run and the outcomes of its recorded scoops."""

    name: str
    terrain: str = "pebbles"
    controller: str = "impedance"
    volumes: list[float] = field(default_factory=list)
    pstops: list[bool] = field(default_factory=list)
    completion: list[float] = field(default_factory=list)
    failed: dict[int, str] = field(default_factory=dict)  # trial -> failure reason
    primitives: dict[str, float] = field(default_factory=dict)
    grid_point: dict[str, Any] = field(default_factory=dict)
    stiffness: float = 750.0
    method: str | None = None
    trials: int | None = None


PRIMITIVES = {
    "swivel_amplitude_rad": 0.0,
    "swivel_frequency_hz": 0.5,
    "twist_amplitude_rad": 0.0,
    "twist_frequency_hz": 0.5,
    "dive_curve": 0.0,
}


def timeseries(pstop_at: float | None, duration: float = 10.0, rate: float = 50.0) -> bytes:
    """A PDS-like scoop: down 0.07 m at 60° tip-down pitch, drag 0.25 m, close and lift."""
    t = np.arange(0.0, duration, 1.0 / rate)
    u = t / duration
    x = 0.40 + 0.35 * u
    z = np.where(u < 0.2, -0.35 * u, np.where(u < 0.8, -0.07, -0.07 + 0.85 * (u - 0.8)))
    pitch = np.where(u < 0.8, np.pi / 3, np.pi / 3 - (u - 0.8) * 5 * (np.pi / 3 + np.pi / 6))
    pose = np.stack([x, np.zeros_like(t), z, np.zeros_like(t), pitch, np.zeros_like(t)], axis=1)
    meas = pose + np.array([0.0, 0.0, 0.003, 0.0, 0.02, 0.0])
    force = np.stack([20 * np.sin(u * np.pi), 2 * np.cos(t), 30 * u, np.sin(t), 4 * u, 0.5 * u], 1)
    if pstop_at is not None:
        keep = t <= pstop_at
        t, pose, meas, force = t[keep], pose[keep], meas[keep], force[keep]
        force[-1, :3] = [50.0, 10.0, 40.0]
    phases = np.where(
        t / duration < 0.2, "penetrate", np.where(t / duration < 0.8, "drag", "scoop")
    )
    rows = np.column_stack([t, pose, pose, pose, meas, force])
    assert rows.shape[1] == len(TIMESERIES_COLUMNS) - 1
    return timeseries_csv(rows, list(phases))


def condition_config(spec: Spec) -> dict[str, Any]:
    return {
        "name": spec.name,
        "description": "",
        "method": spec.method,
        "trials": spec.trials,
        "terrain": {"preset": spec.terrain, "overrides": {}},
        "scoop": {"depth_m": 0.07, "drag_length_m": 0.25, "heading_rad": 0.0, "surface_z_m": 0.0},
        "primitives": {**PRIMITIVES, **spec.primitives},
        "controller": {"type": spec.controller, "stiffness_linear_n_m": spec.stiffness},
        "limits": {"force_n": 60.0, "torque_nm": 10.0},
        "grid_point": spec.grid_point,
    }


def scoop_record(run_name: str, spec: Spec, index: int, trial: int, **fields: Any) -> ScoopRecord:
    """A completed 10 s scoop of ``spec`` (no P-stop, 100 cm³ held) with ``fields`` replaced."""
    values: dict[str, Any] = {
        "run_name": run_name,
        "condition": spec.name,
        "method": spec.method or spec.name,
        "condition_index": index,
        "trial": trial,
        "seed": trial,
        "terrain": spec.terrain,
        "controller": spec.controller,
        "backend": "sim",
        "start_point_m": [0.4, 0.0],
        "status": "ok",
        "pstop": False,
        "completion_pct": 100.0,
        "volume_cm3": {"held_bulk": 100.0},
        "peak_force_n": 50.0,
        "peak_torque_nm": 4.0,
        "duration_s": 10.0,
        "planned_duration_s": 10.0,
        "wall_time_s": 1.0,
        "phase_start_s": {"penetrate": 0.0, "drag": 2.0, "scoop": 8.0},
        "primitives": {**PRIMITIVES, **spec.primitives},
        "grid_point": spec.grid_point,
    }
    return ScoopRecord(**{**values, **fields})


def write_run(
    folder: Path, specs: list[Spec], trials: int, status: str = "completed", name: str = "synth"
) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    config = {
        "name": name,
        "seed": 7,
        "trials": trials,
        "conditions": [condition_config(s) for s in specs],
    }
    (folder / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False), encoding="utf-8")
    meta = {"status": status, "started_at": "2025-01-01T00:00:00Z"}
    (folder / "meta.json").write_text(json.dumps(meta), encoding="utf-8")
    for index, spec in enumerate(specs):
        n = len(spec.volumes)
        for trial in range(n):
            pstop = spec.pstops[trial] if spec.pstops else False
            record = scoop_record(
                name,
                spec,
                index,
                trial,
                status="failed" if trial in spec.failed else "ok",
                pstop=pstop,
                completion_pct=spec.completion[trial] if spec.completion else 100.0,
                volume_cm3={"held_bulk": spec.volumes[trial], "heightmap": spec.volumes[trial] + 1},
                pstop_phase="drag" if pstop else None,
                pstop_time_s=5.0 if pstop else None,
                failure_reason=spec.failed.get(trial),
            )
            write_scoop(folder, record, timeseries(5.0 if pstop else None))
    return folder


#: Two conditions on pebbles with known numbers (baseline first).
BASE = Spec(
    "impedance_pds",
    volumes=[100.0, 110.0, 120.0, 130.0, 90.0],
    pstops=[True, False, False, True, False],
    completion=[40.0, 100.0, 100.0, 60.0, 100.0],
)
BEST = Spec(
    "raic_primitives",
    controller="raic",
    volumes=[140.0, 150.0, 160.0, 170.0, 0.0],
    pstops=[False, False, False, False, False],
    completion=[100.0, 100.0, 100.0, 100.0, 0.0],
    failed={4: "unreachable start pose"},
    primitives={"swivel_amplitude_rad": 0.3927},
)
