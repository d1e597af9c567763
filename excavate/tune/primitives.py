"""``excavate tune primitives``: search swivel, twist and dive for volume under a P-stop bound.

An Optuna study (TPE, seeded) in ``<study-dir>/study.db`` (SQLite) proposes (A_swivel, f_swivel,
A_twist, f_twist, s) within the Pydantic limits of :class:`PrimitivesConfig` (or narrower
``space`` bounds). Each trial is a run folder ``<study-dir>/trials/trial_NNNN`` of
``trials_per_point`` scoops; its objective is the mean volume with P-stops counted as 0 (the rule
of the paper's parameter sweeps). A trial whose P-stop rate exceeds the bound is infeasible: it
carries the Optuna constraint ``rate - bound`` (``Trial.set_constraint``; feasible when <= 0),
which TPE uses to model the feasible region, and the best point is the feasible trial of largest
volume (its objective is not penalised, so the figure shows what each point really scooped).

Resuming counts the COMPLETE trials and asks only ``budget - done`` new ones. The sampler's seed
is ``seed + number of trials in the study``, so a resumed search does not redraw the points of
its first invocation. A trial that was running when a search died is marked FAIL and its point
is enqueued again (so is the point of a trial stopped with Ctrl-C).

The objective's volume is ``held_bulk`` where the backend measures it (simulation), else the
first volume the backend reports (hardware).
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from excavate.config.experiment import Condition, PrimitivesConfig
from excavate.config.loader import LoadedExperiment
from excavate.records import STATUS_OK, ScoopRecord, atomic_write_text
from excavate.runner import config_fingerprint
from excavate.tune.common import (
    EXIT_FAILED,
    TrialRunner,
    TuneError,
    make_experiment,
    round_sig,
    safe_name,
    setup_of,
    write_fragment,
)
from excavate.tune.figures import plot_search

STUDY_NAME = "primitives"
VOLUME_METHOD = "held_bulk"


@dataclass(frozen=True)
class Dimension:
    """One searched field of ``primitives:`` and its closed range."""

    name: str
    low: float
    high: float


def search_space(bounds: dict[str, tuple[float, float]] | None = None) -> list[Dimension]:
    """The five primitive parameters with the limits of their Pydantic fields.

    An open lower limit (``gt``) becomes ``gt + 1e-3 * (high - gt)``, the nearest value a closed
    range can hold without touching it.

    Args:
        bounds: narrower ranges by field name (each must lie within the field's limits).

    Returns:
        The dimensions, in the order of :class:`PrimitivesConfig`.

    Raises:
        TuneError: an unknown field or a range outside its limits.
    """
    bounds = dict(bounds or {})
    out = []
    for name, info in PrimitivesConfig.model_fields.items():
        lo = hi = None
        lo_open = False
        for m in info.metadata:
            if getattr(m, "ge", None) is not None:
                lo = float(m.ge)
            if getattr(m, "gt", None) is not None:
                lo, lo_open = float(m.gt), True
            if getattr(m, "le", None) is not None:
                hi = float(m.le)
        assert lo is not None and hi is not None, name
        field_lo = lo + 1e-3 * (hi - lo) if lo_open else lo
        if name in bounds:
            b_lo, b_hi = bounds.pop(name)
            if not (field_lo <= b_lo < b_hi <= hi):
                raise TuneError(
                    f"--space {name}={b_lo:g}:{b_hi:g} must satisfy "
                    f"{field_lo:.4g} <= low < high <= {hi:.4g} (the field's limits)"
                )
            field_lo, hi = b_lo, b_hi
        out.append(Dimension(name, field_lo, hi))
    if bounds:
        raise TuneError(
            f"--space: unknown field(s) {', '.join(bounds)}; "
            f"searchable: {', '.join(PrimitivesConfig.model_fields)}"
        )
    return out


@dataclass(frozen=True)
class SearchSettings:
    """How the search runs.

    Attributes:
        budget: total COMPLETE trials wanted in the study (over every invocation).
        max_pstop_rate: the largest feasible P-stop rate (0..1).
        trials_per_point: scoops per trial.
        seed: base seed of the TPE sampler.
        space: the searched ranges.
    """

    budget: int
    max_pstop_rate: float = 0.25
    trials_per_point: int = 3
    seed: int = 0
    space: list[Dimension] = field(default_factory=search_space)


@dataclass
class SearchResult:
    """What the study holds after :func:`tune_primitives`.

    Attributes:
        rows: one dict per finished (COMPLETE) trial.
        ran: trials this invocation finished.
        requeued: interrupted trials whose points were enqueued again.
        best: the feasible row of largest volume (None: no feasible trial).
        fragment: the written ``primitives:`` fragment (None without a best).
    """

    rows: list[dict[str, Any]]
    ran: int
    requeued: int
    best: dict[str, Any] | None = None
    fragment: Path | None = None


def _optuna() -> Any:  # noqa: ANN401
    try:
        import optuna
    except ImportError:
        raise TuneError(
            "optuna is not installed: pip install 'excavate[tune]'", EXIT_FAILED
        ) from None
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    return optuna


def _identity(
    loaded: LoadedExperiment, condition: Condition, settings: SearchSettings
) -> dict[str, Any]:
    """What a resumed study must match: the scoops it runs and the problem it solves."""
    base = make_experiment(loaded, "identity", settings.trials_per_point, [_setup(condition, {})])
    return {
        "config_sha256": config_fingerprint(base),
        "terrain": condition.terrain.preset,
        "condition": condition.name,
        "trials_per_point": settings.trials_per_point,
        "max_pstop_rate": settings.max_pstop_rate,
        "seed": settings.seed,
        "space": [[d.name, d.low, d.high] for d in settings.space],
    }


def _setup(condition: Condition, params: dict[str, float]) -> dict[str, Any]:
    setup = setup_of(condition)
    setup["primitives"] = dict(params)
    return {"name": "point", **setup}


def open_study(
    study_dir: Path, identity: dict[str, Any], resume: bool, seed: int
) -> tuple[Any, int]:
    """Create or load the study, checking a resumed one matches; requeue interrupted trials.

    Args:
        study_dir: holds ``study.db``.
        identity: the settings the study was made with (see :func:`tune_primitives`).
        resume: continue an existing study (without it an existing one is refused).
        seed: base sampler seed.

    Returns:
        (the study, how many interrupted trials were enqueued again).

    Raises:
        TuneError: an existing study without ``resume``, or one made with other settings.
    """
    optuna = _optuna()
    db = study_dir / "study.db"
    if db.exists() and not resume:
        raise TuneError(f"{study_dir} holds a study already: add --resume to continue it")
    study_dir.mkdir(parents=True, exist_ok=True)
    storage = f"sqlite:///{db.resolve()}"
    existing = 0
    if db.exists():
        existing = len(optuna.load_study(study_name=STUDY_NAME, storage=storage).trials)
    sampler = optuna.samplers.TPESampler(seed=seed + existing)
    study = optuna.create_study(
        study_name=STUDY_NAME,
        storage=storage,
        direction="maximize",
        sampler=sampler,
        load_if_exists=True,
    )
    stored = study.user_attrs.get("identity")
    if stored is None:
        study.set_user_attr("identity", identity)
    elif stored != identity:
        diff = [k for k in identity if stored.get(k) != identity[k]]
        raise TuneError(
            f"{study_dir} was searched with other settings ({', '.join(diff)} differ); "
            "use the same file, terrain, --trials-per-point, --max-pstop-rate, --seed and --space, "
            "or another --study-dir"
        )
    state = optuna.trial.TrialState
    requeued = 0
    for t in study.get_trials(deepcopy=False, states=(state.RUNNING,)):
        study.tell(t.number, state=state.FAIL)
        study.enqueue_trial(t.params, user_attrs={"requeued_from": t.number})
        requeued += 1
    return study, requeued


def _volume(record: ScoopRecord) -> float:
    """The simulator's held bulk volume, else the first volume the backend measured."""
    measured = [record.volume_cm3.get(VOLUME_METHOD), *record.volume_cm3.values()]
    return float(next((v for v in measured if v is not None), 0.0))


def _objective(records: list[ScoopRecord], bound: float) -> dict[str, Any]:
    ok = [r for r in records if r.status == STATUS_OK]
    vols = [0.0 if r.pstop else _volume(r) for r in ok]
    rate = sum(r.pstop for r in ok) / len(ok)
    return {
        "volume_cm3": sum(vols) / len(vols),
        "pstop_rate": rate,
        "scoops": len(ok),
        "failed": len(records) - len(ok),
        "feasible": rate <= bound,
    }


def tune_primitives(
    loaded: LoadedExperiment,
    condition: Condition,
    study_dir: Path,
    settings: SearchSettings,
    runner: TrialRunner,
    resume: bool = False,
    fragment: Path | None = None,
) -> SearchResult:
    """Run (or continue) the search until the study holds ``budget`` COMPLETE trials.

    Args:
        loaded: the experiment file, loaded.
        condition: the setup searched (terrain, scoop, controller, limits).
        study_dir: the study folder (``study.db``, ``trials/``, figure, table, fragment).
        settings: budget, bound, scoops per point, seed and ranges.
        runner: runs each trial as a run folder.
        resume: continue the study in ``study_dir``.
        fragment: where the ``primitives:`` fragment goes (default ``study_dir/primitives.yaml``).

    Returns:
        Every finished trial, the best feasible one and the fragment.

    Raises:
        TuneError: bad settings, a mismatched or unrequested study, or a trial whose scoops all
            failed (the trial is marked FAIL first).
    """
    if settings.budget < 1 or settings.trials_per_point < 1:
        raise TuneError("--budget and --trials-per-point must be >= 1")
    if not 0.0 <= settings.max_pstop_rate <= 1.0:
        raise TuneError(f"--max-pstop-rate must be in [0, 1], got {settings.max_pstop_rate}")
    optuna = _optuna()
    state = optuna.trial.TrialState
    study, requeued = open_study(
        study_dir, _identity(loaded, condition, settings), resume, settings.seed
    )
    done = len(study.get_trials(deepcopy=False, states=(state.COMPLETE,)))
    todo = max(0, settings.budget - done)
    name = safe_name(f"{loaded.experiment.name}-tune-primitives", 60)
    ran = 0
    for _ in range(todo):
        trial = study.ask()
        params = {d.name: trial.suggest_float(d.name, d.low, d.high) for d in settings.space}
        run_dir = study_dir / "trials" / f"trial_{trial.number:04d}"
        trial.set_user_attr("run_dir", str(run_dir.relative_to(study_dir)))
        if runner.progress:
            runner.progress.trial_started(
                f"trial {trial.number} ({done + ran + 1}/{settings.budget})"
            )
        exp = make_experiment(
            loaded,
            f"{name}-{trial.number:04d}",
            settings.trials_per_point,
            [_setup(condition, params)],
        )
        try:
            records = runner.run(exp, run_dir)
        except KeyboardInterrupt:
            study.tell(trial, state=state.FAIL)
            study.enqueue_trial(params, user_attrs={"requeued_from": trial.number})
            raise
        except TuneError:
            study.tell(trial, state=state.FAIL)
            raise
        m = _objective(records, settings.max_pstop_rate)
        for key, value in m.items():
            trial.set_user_attr(key, value)
        trial.set_constraint("pstop_rate_over_bound", m["pstop_rate"] - settings.max_pstop_rate)
        study.tell(trial, m["volume_cm3"])
        ran += 1
        if runner.progress:
            runner.progress.trial_done()
    result = SearchResult(_rows(study, state), ran, requeued)
    feasible = [r for r in result.rows if r["feasible"]]
    if feasible:
        result.best = max(feasible, key=lambda r: (r["volume_cm3"], -r["number"]))
        result.fragment = write_fragment(
            fragment or study_dir / "primitives.yaml",
            {"primitives": {d.name: round_sig(result.best[d.name], 6) for d in settings.space}},
            [
                f"excavate tune primitives: {loaded.source or loaded.experiment.name}, terrain "
                f"{condition.terrain.preset} (condition {condition.name})",
                f"best of {len(result.rows)} trials: trial {result.best['number']}, "
                f"{result.best['volume_cm3']:.1f} cm3 mean (P-stop = 0), P-stop rate "
                f"{result.best['pstop_rate']:.0%} <= {settings.max_pstop_rate:.0%}",
                f"evidence: {study_dir} (study.db, trials.csv, search.png, trials/)",
            ],
        )
    if result.rows:
        plot_search(result.rows, study_dir / "search.png", settings.max_pstop_rate)
    _write_csv(study_dir / "trials.csv", result.rows, settings.space)
    return result


def _rows(study: Any, state: Any) -> list[dict[str, Any]]:  # noqa: ANN401
    rows = []
    for t in study.get_trials(deepcopy=False, states=(state.COMPLETE,)):
        rows.append(
            {
                "number": t.number,
                **t.params,
                **{
                    k: t.user_attrs[k]
                    for k in ("volume_cm3", "pstop_rate", "scoops", "failed", "feasible", "run_dir")
                },
            }
        )
    return rows


def _write_csv(path: Path, rows: list[dict[str, Any]], space: list[Dimension]) -> None:
    columns = [
        "number",
        *(d.name for d in space),
        "volume_cm3",
        "pstop_rate",
        "scoops",
        "failed",
        "feasible",
        "run_dir",
    ]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=columns, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: (f"{r[k]:.6g}" if isinstance(r[k], float) else r[k]) for k in columns})
    atomic_write_text(path, buf.getvalue())


def parse_space(items: list[str]) -> dict[str, tuple[float, float]]:
    """``--space NAME=LOW:HIGH`` options as ranges.

    Args:
        items: the option values.

    Returns:
        Ranges by field name (checked against the fields by :func:`search_space`).

    Raises:
        TuneError: a malformed item.
    """
    out: dict[str, tuple[float, float]] = {}
    for item in items:
        name, _, rng = item.partition("=")
        lo, _, hi = rng.partition(":")
        try:
            values = (float(lo), float(hi))
        except ValueError:
            raise TuneError(
                f"--space {item!r}: expected NAME=LOW:HIGH, e.g. swivel_frequency_hz=0.25:2"
            ) from None
        if not all(math.isfinite(v) for v in values):
            raise TuneError(f"--space {item!r}: the bounds must be finite")
        out[name.strip()] = values
    return out
