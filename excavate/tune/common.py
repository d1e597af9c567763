"""Shared pieces of the tuners: trial experiments, running them, fragments, progress."""

from __future__ import annotations

import datetime as _dt
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TaskID,
    TextColumn,
    TimeElapsedColumn,
)

from excavate.backends import make_backend
from excavate.config.experiment import Condition, TerrainRef
from excavate.config.loader import SETUP_KEYS, ConfigError, LoadedExperiment, validate_raw
from excavate.config.terrain import preset_names
from excavate.records import STATUS_OK, ScoopRecord, atomic_write_text, load_records
from excavate.runner import BackendFactory, RunError, run_experiment

EXIT_BAD_INPUT = 2
EXIT_FAILED = 1


class TuneError(Exception):
    """A tuner cannot start or finish; ``code`` is the exit code the CLI should use.

    Args:
        message: what went wrong and what to do, in one or two sentences.
        code: 2 for bad input (the default), 1 for a procedure that ran but found no answer.
    """

    def __init__(self, message: str, code: int = EXIT_BAD_INPUT) -> None:
        super().__init__(message)
        self.code = code


def stamp() -> str:
    """The local time as ``YYYY-MM-DD_HH-MM-SS`` (for default output folders)."""
    return _dt.datetime.now().strftime("%Y-%m-%d_%H-%M-%S")


def safe_name(text: str, limit: int = 40) -> str:
    """``text`` reduced to the characters an experiment name allows (``[A-Za-z0-9_-]``)."""
    return re.sub(r"[^A-Za-z0-9_\-]", "_", text)[:limit] or "tune"


# --------------------------------------------------------------------------- experiments


def setup_of(condition: Condition) -> dict[str, Any]:
    """A condition's setup as plain data.

    Args:
        condition: any condition.

    Returns:
        ``{terrain, scoop, primitives, controller, limits}`` as JSON-ready dicts.
    """
    return {k: getattr(condition, k).model_dump(mode="json") for k in SETUP_KEYS}


def impedance_controller(
    condition: Condition, k_lin: float, k_rot: float, b_lin: float, b_rot: float
) -> dict[str, Any]:
    """Plain impedance control with these gains and the condition's mass and inertia.

    Args:
        condition: where the mass and inertia come from.
        k_lin: linear stiffness, N/m.
        k_rot: rotational stiffness, Nm/rad.
        b_lin: linear damping, Ns/m.
        b_rot: rotational damping, Nms/rad.

    Returns:
        A ``controller:`` section.
    """
    return {
        "type": "impedance",
        "stiffness_linear_n_m": k_lin,
        "stiffness_rotational_nm_rad": k_rot,
        "damping_linear_ns_m": b_lin,
        "damping_rotational_nms_rad": b_rot,
        "mass_linear_kg": condition.controller.mass_linear_kg,
        "inertia_rotational_kg_m2": condition.controller.inertia_rotational_kg_m2,
    }


def make_experiment(
    loaded: LoadedExperiment, name: str, trials: int, conditions: list[dict[str, Any]]
) -> LoadedExperiment:
    """An experiment with the source's seed and backend and the given full conditions.

    Args:
        loaded: the experiment the tuner was given.
        name: the new experiment's name (``[A-Za-z0-9_-]``).
        trials: scoops per condition.
        conditions: each a name plus a whole setup (see :func:`setup_of`).

    Returns:
        The validated experiment.

    Raises:
        TuneError: a tuned value lies outside the config's limits.
    """
    e = loaded.experiment
    raw = {
        "name": name,
        "description": f"excavate tune trial of {e.name}",
        "seed": e.seed,
        "trials": trials,
        "backend": e.backend.model_dump(mode="json"),
        "conditions": conditions,
    }
    try:
        return validate_raw(raw, {}, [], source=loaded.source)
    except ConfigError as exc:
        raise TuneError(f"a tuning trial is not a valid experiment: {exc}") from None


def condition_for_terrain(loaded: LoadedExperiment, preset: str, name: str | None) -> Condition:
    """The condition a tuner works on for terrain ``preset``.

    ``name`` picks a condition explicitly; otherwise the first condition on that preset; otherwise
    the first condition with its terrain replaced by the plain preset.

    Args:
        loaded: the experiment file, loaded.
        preset: a terrain preset name.
        name: a condition name, or None.

    Returns:
        The condition.

    Raises:
        TuneError: unknown condition or preset, or the named condition is on another terrain.
    """
    e = loaded.experiment
    if name is not None:
        try:
            condition = e.condition(name)
        except KeyError as exc:
            raise TuneError(str(exc.args[0])) from None
        if condition.terrain.preset != preset:
            raise TuneError(
                f"condition {name!r} is on terrain {condition.terrain.preset!r}, not {preset!r}"
            )
        return condition
    for c in e.conditions:
        if c.terrain.preset == preset:
            return c
    if preset not in preset_names():
        raise TuneError(
            f"unknown terrain {preset!r}; the config uses "
            f"{', '.join(sorted({c.terrain.preset for c in e.conditions}))}; shipped presets: "
            f"{', '.join(preset_names())}"
        )
    return e.conditions[0].model_copy(update={"terrain": TerrainRef(preset=preset)})


# --------------------------------------------------------------------------- running trials


class ScoopProgress:
    """The ``progress`` object :func:`run_experiment` wants, driving one bar of a :class:`TuneProgress`."""

    def __init__(self, bars: TuneProgress) -> None:
        self.bars = bars

    def start(self, tasks: list[Any], skipped_records: list[ScoopRecord]) -> None:
        """Reset the scoop bar for a new trial."""
        self.bars.reset_scoops(len(tasks), len(skipped_records))

    def advance(self, record: ScoopRecord) -> None:
        """Count one finished scoop."""
        self.bars.scoop_done(record)

    def stop(self) -> None:
        """Nothing to close: the bars outlive a trial."""


class TuneProgress:
    """Two rich bars: tuning trials and the scoops of the current trial.

    Args:
        console: where to draw (nothing is drawn when it is not a terminal).
        total_trials: the trial bar's length (None: unknown).
    """

    def __init__(self, console: Console, total_trials: int | None) -> None:
        self._progress = Progress(
            TextColumn("{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[note]}"),
            TimeElapsedColumn(),
            console=console,
            transient=False,
        )
        self._trials: TaskID = self._progress.add_task("trials", total=total_trials, note="")
        self._scoops: TaskID = self._progress.add_task("  scoops", total=None, note="")
        self._pstops = 0

    def __enter__(self) -> TuneProgress:
        self._progress.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._progress.stop()

    def trial_started(self, label: str) -> None:
        """Show which trial runs."""
        self._progress.update(self._trials, note=label)

    def trial_done(self) -> None:
        """Count one finished trial."""
        self._progress.advance(self._trials)

    def reset_scoops(self, total: int, done: int) -> None:
        """A new trial with ``total`` scoops, ``done`` of them recorded already."""
        self._pstops = 0
        self._progress.reset(self._scoops, total=total, completed=done, note="")

    def scoop_done(self, record: ScoopRecord) -> None:
        """Count one scoop and its P-stop."""
        self._pstops += int(record.pstop)
        self._progress.update(self._scoops, advance=1, note=f"P-stops {self._pstops}")


@dataclass
class TrialRunner:
    """Runs one tuning trial as a run folder (tests pass a fake ``backend_factory``).

    Attributes:
        backend_factory: builds backends, as for :func:`run_experiment`.
        cache_dir: settled-bed cache (None: the runner's default).
        progress: bars to drive, or None.
        argv: the command line, recorded in each run's meta.json.
    """

    backend_factory: BackendFactory = make_backend
    cache_dir: Path | None = None
    progress: TuneProgress | None = None
    argv: list[str] = field(default_factory=list)

    def run(
        self, loaded: LoadedExperiment, run_dir: Path, resume: bool = False
    ) -> list[ScoopRecord]:
        """Carry out the trial's scoops into ``run_dir``.

        Args:
            loaded: the trial's experiment.
            run_dir: its run folder.
            resume: continue a folder left by an interrupted trial.

        Returns:
            The trial's records.

        Raises:
            TuneError: the folder exists, or every scoop failed (the first reason is given).
        """
        try:
            run_experiment(
                loaded,
                run_dir,
                resume=resume,
                cache_dir=self.cache_dir,
                progress=ScoopProgress(self.progress) if self.progress else None,
                argv=self.argv,
                backend_factory=self.backend_factory,
            )
        except RunError as exc:
            raise TuneError(str(exc)) from None
        records = load_records(run_dir)
        if records and all(r.status != STATUS_OK for r in records):
            raise TuneError(
                f"every scoop of {run_dir} failed, first: {records[0].failure_reason}", EXIT_FAILED
            )
        return records


# --------------------------------------------------------------------------- fragments


def write_fragment(path: Path, data: dict[str, Any], comment: list[str]) -> Path:
    """Write a config fragment that an experiment file can ``include:``.

    Args:
        path: the YAML file (its folder is created).
        data: top-level sections, e.g. ``{"controller": {...}}``.
        comment: lines written as ``#`` comments above the data (provenance).

    Returns:
        ``path``.

    Raises:
        TuneError: the file cannot be written.
    """
    text = "".join(f"# {line}\n" for line in comment)
    text += yaml.safe_dump(data, sort_keys=False, default_flow_style=False)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(path, text)
    except OSError as exc:
        raise TuneError(f"cannot write {path}: {exc.strerror}", EXIT_FAILED) from None
    return path


def round_sig(x: float, digits: int = 4) -> float:
    """``x`` rounded to ``digits`` significant digits (for fragments people read)."""
    return float(f"{x:.{digits}g}")
