"""Load run folders and merge them into one collection of scoops.

Only the files of :mod:`excavate.records` are read (``config.yaml``, ``meta.json`` and the scoop
records), so a report works on a folder copied from another machine and on a run still going.
"""

from __future__ import annotations

import json
import math
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from excavate.records import STATUS_FAILED, ScoopRecord, load_records
from excavate.report.errors import ReportError

#: Sections of a condition that define what a row (condition name × material) means: two runs
#: whose conditions share a name and a terrain must agree on all of them to be merged.
ROW_DEFINING_SECTIONS: tuple[str, ...] = ("controller", "primitives", "scoop", "limits", "terrain")

DEFAULT_FORCE_LIMIT_N = 60.0
DEFAULT_TORQUE_LIMIT_NM = 10.0


@dataclass(frozen=True)
class Scoop:
    """One recorded scoop and the run folder that holds its time series."""

    record: ScoopRecord
    run_dir: Path

    @property
    def failed(self) -> bool:
        """True when the scoop could not be carried out (excluded from the statistics)."""
        return self.record.status == STATUS_FAILED

    @property
    def method(self) -> str:
        """The report row's name (see :func:`row_name`)."""
        r = self.record
        return row_name(r.condition, r.method, r.grid_point)

    @property
    def label(self) -> str:
        """``condition/trial``, the name a user gives to choose this scoop."""
        return f"{self.record.condition}/{self.record.trial}"


@dataclass
class Completeness:
    """How many scoops of one condition of one run are recorded against how many were planned."""

    run_dir: Path
    condition: str
    expected: int | None
    recorded: int

    @property
    def missing(self) -> int | None:
        """Scoops planned but not (yet) recorded; None when the plan is unknown."""
        return None if self.expected is None else max(self.expected - self.recorded, 0)


@dataclass
class Run:
    """One run folder: its resolved config (as a plain mapping), meta and scoops."""

    path: Path
    config: dict[str, Any]
    meta: dict[str, Any]
    scoops: list[Scoop]

    @property
    def status(self) -> str:
        """``meta.json``'s status (running, completed, failed, interrupted) or ``unknown``."""
        return str(self.meta.get("status", "unknown"))

    @property
    def conditions(self) -> list[dict[str, Any]]:
        """The config's conditions in config order (empty when the config is missing)."""
        return [c for c in self.config.get("conditions", []) or [] if isinstance(c, dict)]

    def completeness(self) -> list[Completeness]:
        """Recorded vs expected scoops per condition.

        Expected is the condition's ``trials``, else the experiment's; conditions only the records
        know (not in the config) have an unknown expectation.
        """
        default = self.config.get("trials")
        counts = Counter(s.record.condition for s in self.scoops)
        out = []
        for c in self.conditions:
            trials = c.get("trials") or default
            expected = int(trials) if isinstance(trials, int) else None
            out.append(
                Completeness(self.path, str(c.get("name")), expected, counts.get(c.get("name"), 0))
            )
        planned = {c.condition for c in out}
        out += [Completeness(self.path, n, None, k) for n, k in counts.items() if n not in planned]
        return out


@dataclass
class Collection:
    """Several runs merged: all their scoops, the condition order and notes about the merge."""

    runs: list[Run]
    notes: list[str] = field(default_factory=list)

    @property
    def scoops(self) -> list[Scoop]:
        """Every scoop of every run, runs in the order given."""
        return [s for run in self.runs for s in run.scoops]

    def method_order(self) -> list[str]:
        """Methods (row names) in config order, first run first, then those only records know."""
        order: list[str] = []
        for run in self.runs:
            for name in [condition_method(c) for c in run.conditions] + [
                s.method for s in run.scoops
            ]:
                if name not in order:
                    order.append(name)
        return order

    def material_order(self) -> list[str]:
        """Materials (``record.terrain``) in the order they first appear."""
        order: list[str] = []
        for s in self.scoops:
            if s.record.terrain not in order:
                order.append(s.record.terrain)
        return order

    def rows(self) -> list[tuple[str, str, list[Scoop]]]:
        """``(material, method, scoops)`` per row that has scoops that ran (failed ones left
        out), materials in first-seen order and methods in config order: the rows of the
        per-row analysis tables."""
        groups: dict[tuple[str, str], list[Scoop]] = {}
        for s in self.scoops:
            if not s.failed:
                groups.setdefault((s.record.terrain, s.method), []).append(s)
        return [
            (terrain, method, groups[terrain, method])
            for terrain in self.material_order()
            for method in self.method_order()
            if (terrain, method) in groups
        ]

    def condition_config(self, scoop: Scoop) -> dict[str, Any]:
        """The config entry of a scoop's condition (empty when its run's config lacks it)."""
        for run in self.runs:
            if run.path == scoop.run_dir:
                for c in run.conditions:
                    if c.get("name") == scoop.record.condition:
                        return c
        return {}

    def pstop_limits(self, scoop: Scoop) -> tuple[float, float]:
        """(force N, torque Nm) that trip this scoop's P-stop: the config's, else 60 N, 10 Nm."""
        limits = self.condition_config(scoop).get("limits") or {}
        return (
            float(limits.get("force_n", DEFAULT_FORCE_LIMIT_N)),
            float(limits.get("torque_nm", DEFAULT_TORQUE_LIMIT_NM)),
        )


def row_name(condition: str, method: str | None, grid_point: dict[str, Any]) -> str:
    """The name of the table row a condition's scoops go to.

    The condition's ``method`` (shared by one method's conditions on several terrains), else its
    name. A grid copies its parent's ``method`` to every grid point, so a method that is not the
    condition's own name gets the grid point appended (``raic+swivel_amplitude_rad=pi/16``): the
    points of a sweep stay separate rows. A condition's name already holds its grid point.

    Args:
        condition: the condition's name.
        method: its ``method`` field (None or empty: none).
        grid_point: its grid point (empty: not from a grid).

    Returns:
        The row name.
    """
    if not method or method == condition:
        return condition
    labels = [f"{k.split('.')[-1]}={_short(v)}" for k, v in grid_point.items()]
    return "+".join([method, *labels])


def _short(value: Any) -> str:
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def condition_method(condition: dict[str, Any]) -> str:
    """A config condition's row name (see :func:`row_name`)."""
    name = str(condition.get("name"))
    return row_name(name, condition.get("method"), condition.get("grid_point") or {})


def load_run(run_dir: Path) -> Run:
    """Read one run folder.

    Args:
        run_dir: a folder holding ``scoops/`` and normally ``config.yaml`` and ``meta.json``.

    Returns:
        The run; a missing ``config.yaml`` or ``meta.json`` gives an empty mapping.

    Raises:
        ReportError: the folder does not exist, is not a run, or its config or meta is unreadable.
    """
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise ReportError(f"{run_dir}: no such run folder")
    if not (run_dir / "scoops").is_dir() and not (run_dir / "config.yaml").is_file():
        raise ReportError(f"{run_dir}: not a run folder (no config.yaml and no scoops/)")
    config = _read_mapping(run_dir / "config.yaml", yaml.safe_load)
    meta = _read_mapping(run_dir / "meta.json", json.loads)
    scoops = [Scoop(r, run_dir) for r in load_records(run_dir)]
    return Run(run_dir, config, meta, scoops)


def load_runs(run_dirs: list[Path]) -> Collection:
    """Read and merge run folders.

    Scoops of one method on one material are pooled, within a run and across runs; pooling is
    refused when the conditions disagree on what the method is (see :func:`check_consistent`).

    Args:
        run_dirs: one or more run folders.

    Returns:
        The merged collection, with notes on missing configs and unfinished runs.

    Raises:
        ReportError: no folder given, the same folder twice, an unreadable folder, or configs that
            disagree on a row.
    """
    if not run_dirs:
        raise ReportError("no run folder given")
    resolved = [Path(p).resolve() for p in run_dirs]
    if len(set(resolved)) != len(resolved):
        raise ReportError("the same run folder is given twice; its scoops would count double")
    runs = [load_run(Path(p)) for p in run_dirs]
    collection = Collection(runs)
    for run in runs:
        if not run.config:
            collection.notes.append(f"{run.path}: no config.yaml; expected scoop counts unknown")
        if run.status != "completed":
            collection.notes.append(
                f"{run.path}: run status is {run.status!r}; reporting what is recorded"
            )
    check_consistent(collection)
    return collection


def check_consistent(collection: Collection) -> None:
    """Refuse to pool conditions that define the same row differently.

    Two conditions (of one run or of several) make the same row when they share a method and a
    terrain preset; they must then agree on every field of :data:`ROW_DEFINING_SECTIONS`.

    Raises:
        ReportError: naming the method, the terrain, both conditions and runs, and the first
            differing field.
    """
    seen: dict[tuple[str, str], tuple[str, dict[str, Any]]] = {}
    for run in collection.runs:
        for cond in run.conditions:
            method = condition_method(cond)
            preset = str((cond.get("terrain") or {}).get("preset", ""))
            where = f"condition {cond.get('name')!r} of {run.path}"
            flat = {
                k: v for s in ROW_DEFINING_SECTIONS for k, v in _flatten(cond.get(s), s).items()
            }
            if (method, preset) not in seen:
                seen[(method, preset)] = (where, flat)
                continue
            other_where, other = seen[(method, preset)]
            for dotted in sorted(set(flat) | set(other)):
                if not _same(flat.get(dotted, _ABSENT), other.get(dotted, _ABSENT)):
                    raise ReportError(
                        f"conditions disagree on method {method!r} on terrain {preset!r}: field "
                        f"{dotted!r} is {_show(other.get(dotted, _ABSENT))} in {other_where} but "
                        f"{_show(flat.get(dotted, _ABSENT))} in {where}; give them different "
                        "methods or report the runs separately"
                    )


_ABSENT = object()


def _flatten(value: Any, prefix: str) -> dict[str, Any]:
    if isinstance(value, dict):
        out: dict[str, Any] = {}
        for k, v in value.items():
            out.update(_flatten(v, f"{prefix}.{k}"))
        return out
    return {prefix: value}


def _same(a: Any, b: Any) -> bool:
    numbers = (int, float)
    if isinstance(a, numbers) and isinstance(b, numbers) and bool not in (type(a), type(b)):
        return math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=1e-12)
    if isinstance(a, list | tuple) and isinstance(b, list | tuple):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    return a == b


def _show(value: Any) -> str:
    return "absent" if value is _ABSENT else repr(value)


def _read_mapping(path: Path, parse: Any) -> dict[str, Any]:
    if not path.is_file():
        return {}
    try:
        data = parse(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, yaml.YAMLError) as exc:
        raise ReportError(f"{path}: unreadable ({exc})") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ReportError(f"{path}: expected a mapping at the top level")
    return data
