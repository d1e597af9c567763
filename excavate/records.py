"""Run folders and per-scoop records on disk: the only interface between running and reporting.

Layout of one run (``runs/<name>/<YYYY-MM-DD_HH-MM-SS>/`` or ``--out DIR``)::

    config.yaml                 the resolved experiment (conditions and grid expanded)
    terrains/<condition>.yaml   the resolved terrain preset each condition ran on
    meta.json                   git commit, versions, seed, host, times, status, heartbeat
    scoops/<condition>/trial_<NNN>.csv    time series at the control rate
    scoops/<condition>/trial_<NNN>.json   the scoop's summary (written last: its presence
                                          means the scoop is recorded whole)
    summary.csv                 one row per condition, rebuilt from the JSON records

Every file is written atomically (temporary file in the same folder, fsync, rename, fsync of the
folder), so a crash or ``kill -9`` leaves either the old file or the new one, never half of one.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import os
import tempfile
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

SCHEMA_VERSION = 1

#: Columns of a scoop's time series CSV. Poses are [x, y, z] in m and a rotation vector
#: [rx, ry, rz] in rad (UR convention); the wrench is the environment's on the tool, world frame,
#: about the tip.
TIMESERIES_COLUMNS: tuple[str, ...] = (
    "t_s",
    "phase",
    *(f"plan_{a}" for a in ("x_m", "y_m", "z_m", "rx_rad", "ry_rad", "rz_rad")),
    *(f"att_{a}" for a in ("x_m", "y_m", "z_m", "rx_rad", "ry_rad", "rz_rad")),
    *(f"cmd_{a}" for a in ("x_m", "y_m", "z_m", "rx_rad", "ry_rad", "rz_rad")),
    *(f"meas_{a}" for a in ("x_m", "y_m", "z_m", "rx_rad", "ry_rad", "rz_rad")),
    "fx_n",
    "fy_n",
    "fz_n",
    "tx_nm",
    "ty_nm",
    "tz_nm",
)

#: Record fields that measure the host, not the scoop (wall time, loop jitter): they differ between
#: two runs of the same seeds and are left out when records are compared.
HOST_DEPENDENT_FIELDS = ("wall_time_s", "timing")

STATUS_OK = "ok"
STATUS_FAILED = "failed"


@dataclass
class ScoopRecord:
    """The JSON summary of one scoop. Field names carry their units.

    ``status`` is ``ok`` when the scoop ran to its end or to a protective stop (a P-stop is an
    outcome, not a failure) and ``failed`` when it could not be carried out (unreachable pose,
    simulator divergence, backend exception); failures hold ``failure_reason`` and ``traceback``.
    ``volume_cm3`` maps each measuring method to its figure (``held_bulk``, ``heightmap`` in
    simulation; ``operator``, ``camera_heightmap`` on hardware), ``None`` where not measured.
    """

    run_name: str
    condition: str
    condition_index: int
    trial: int
    seed: int
    terrain: str
    controller: str
    backend: str
    start_point_m: list[float]
    status: str
    pstop: bool
    completion_pct: float
    volume_cm3: dict[str, float | None]
    peak_force_n: float
    peak_torque_nm: float
    duration_s: float
    planned_duration_s: float
    wall_time_s: float
    phase_start_s: dict[str, float]
    primitives: dict[str, float]
    grid_point: dict[str, Any] = field(default_factory=dict)
    method: str = ""
    pstop_phase: str | None = None
    pstop_time_s: float | None = None
    pstop_wrench: list[float] | None = None
    stop_reason: str | None = None
    failure_reason: str | None = None
    traceback: str | None = None
    timing: dict[str, float | int | bool] = field(default_factory=dict)
    samples: int = 0
    timeseries_file: str = ""
    timeseries_sha256: str = ""
    schema_version: int = SCHEMA_VERSION

    def to_json(self) -> str:
        """The record as indented JSON, non-finite numbers written as null."""
        return json.dumps(_finite(asdict(self)), indent=2, sort_keys=True) + "\n"

    def comparable(self) -> dict[str, Any]:
        """The record without :data:`HOST_DEPENDENT_FIELDS`: equal for equal seeds and code."""
        data = json.loads(self.to_json())
        for key in HOST_DEPENDENT_FIELDS:
            data.pop(key, None)
        return data

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> ScoopRecord:
        """A record from its JSON dict (unknown keys from newer versions are ignored)."""
        known = {f for f in cls.__dataclass_fields__}
        return cls(**{k: v for k, v in data.items() if k in known})


def _finite(x: Any) -> Any:
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_finite(v) for v in x]
    if isinstance(x, np.generic):
        return _finite(x.item())
    return x


# --------------------------------------------------------------------------- atomic files


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically: temp file in the same folder, fsync, rename, fsync dir.

    Args:
        path: destination; its folder must exist.
        data: the whole content.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    _fsync_dir(path.parent)


def atomic_write_text(path: Path, text: str) -> None:
    """:func:`atomic_write_bytes` for UTF-8 text."""
    atomic_write_bytes(path, text.encode("utf-8"))


def _fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


# --------------------------------------------------------------------------- scoop files


def scoop_paths(run_dir: Path, condition: str, trial: int) -> tuple[Path, Path]:
    """(json, csv) paths of one scoop's record."""
    folder = Path(run_dir) / "scoops" / condition
    stem = f"trial_{trial:03d}"
    return folder / f"{stem}.json", folder / f"{stem}.csv"


def timeseries_csv(rows: np.ndarray, phases: Sequence[str]) -> bytes:
    """The CSV bytes of a scoop's time series.

    Args:
        rows: (N, len(TIMESERIES_COLUMNS) - 1) numbers, every column but ``phase``, in order.
        phases: N phase names.

    Returns:
        UTF-8 CSV with the header :data:`TIMESERIES_COLUMNS`.
    """
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(TIMESERIES_COLUMNS)
    for row, phase in zip(rows, phases, strict=True):
        values = [f"{v:.9g}" for v in row]
        w.writerow([values[0], phase, *values[1:]])
    return buf.getvalue().encode("utf-8")


def write_scoop(run_dir: Path, record: ScoopRecord, timeseries: bytes) -> Path:
    """Write one scoop atomically: the CSV first, then the JSON that refers to it.

    The JSON is the commit point: a scoop counts as recorded iff its JSON exists, parses and its
    CSV's hash matches (see :func:`load_records`).

    Returns:
        The JSON path.
    """
    json_path, csv_path = scoop_paths(run_dir, record.condition, record.trial)
    json_path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_bytes(csv_path, timeseries)
    record.timeseries_file = csv_path.name
    record.timeseries_sha256 = hashlib.sha256(timeseries).hexdigest()
    atomic_write_text(json_path, record.to_json())
    return json_path


def read_record(json_path: Path, verify_timeseries: bool = True) -> ScoopRecord | None:
    """A scoop record, or None when the file is missing, partial or its CSV does not match."""
    try:
        data = json.loads(Path(json_path).read_text(encoding="utf-8"))
        record = ScoopRecord.from_dict(data)
    except (OSError, ValueError, TypeError):
        return None
    if verify_timeseries and record.timeseries_file:
        csv_path = Path(json_path).with_name(record.timeseries_file)
        try:
            digest = hashlib.sha256(csv_path.read_bytes()).hexdigest()
        except OSError:
            return None
        if digest != record.timeseries_sha256:
            return None
    return record


def load_records(run_dir: Path, verify_timeseries: bool = False) -> list[ScoopRecord]:
    """Every whole scoop record of a run, sorted by (condition_index, trial)."""
    out = []
    for p in sorted((Path(run_dir) / "scoops").glob("*/trial_*.json")):
        r = read_record(p, verify_timeseries=verify_timeseries)
        if r is not None:
            out.append(r)
    out.sort(key=lambda r: (r.condition_index, r.trial))
    return out


def read_timeseries(run_dir: Path, record: ScoopRecord) -> dict[str, np.ndarray]:
    """A scoop's time series as columns (``phase`` as an array of str)."""
    _, csv_path = scoop_paths(run_dir, record.condition, record.trial)
    with open(csv_path, newline="", encoding="utf-8") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = list(reader)
    cols: dict[str, np.ndarray] = {}
    for j, name in enumerate(header):
        values = [r[j] for r in rows]
        cols[name] = np.array(values) if name == "phase" else np.array(values, dtype=float)
    return cols


# --------------------------------------------------------------------------- summaries


SUMMARY_COLUMNS = (
    "condition",
    "terrain",
    "controller",
    "scoops",
    "failed",
    "volume_method",
    "volume_cm3_mean",
    "volume_cm3_std",
    "pstop_rate_pct",
    "completion_pct_mean",
)


def summarise(
    records: Iterable[ScoopRecord], volume_method: str = "held_bulk"
) -> list[dict[str, Any]]:
    """One row per condition: volume mean ± std (measured volume, P-stops included as measured),
    P-stop rate and mean completion over the scoops that ran (failed scoops counted apart)."""
    by_condition: dict[tuple[int, str], list[ScoopRecord]] = {}
    for r in records:
        by_condition.setdefault((r.condition_index, r.condition), []).append(r)
    rows = []
    for (_, name), rs in sorted(by_condition.items()):
        ran = [r for r in rs if r.status == STATUS_OK]
        vols = [r.volume_cm3.get(volume_method) for r in ran]
        vols = [v for v in vols if v is not None]
        rows.append(
            {
                "condition": name,
                "terrain": rs[0].terrain,
                "controller": rs[0].controller,
                "scoops": len(ran),
                "failed": len(rs) - len(ran),
                "volume_method": volume_method,
                "volume_cm3_mean": float(np.mean(vols)) if vols else float("nan"),
                "volume_cm3_std": float(np.std(vols, ddof=1)) if len(vols) > 1 else float("nan"),
                "pstop_rate_pct": 100.0 * sum(r.pstop for r in ran) / len(ran)
                if ran
                else float("nan"),
                "completion_pct_mean": float(np.mean([r.completion_pct for r in ran]))
                if ran
                else float("nan"),
            }
        )
    return rows


def write_summary(run_dir: Path, rows: list[dict[str, Any]]) -> Path:
    """``summary.csv`` of a run, written atomically."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=SUMMARY_COLUMNS, lineterminator="\n")
    w.writeheader()
    for row in rows:
        w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()})
    path = Path(run_dir) / "summary.csv"
    atomic_write_text(path, buf.getvalue())
    return path


def write_json(path: Path, data: dict[str, Any]) -> None:
    """A JSON file written atomically."""
    atomic_write_text(Path(path), json.dumps(_finite(data), indent=2, sort_keys=True) + "\n")
