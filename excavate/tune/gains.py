"""``excavate tune gains``: the paper's gain-tuning procedure, automated (docs/tune.md).

1. The hardest terrain of the config: with one terrain, that one; with several, the one with the
   highest P-stop rate in a short pilot (PDS, impedance control at the config's gains), ties broken
   by the shallowest depth reached and then by grain size x friction.
2. Stiffness: linear and rotational together in the paper's ratio 750:80 on a geometric schedule
   from a low start, damping held at the config's values. The first stiffness whose scoops all
   reach ``depth_fraction`` of the planned depth without a P-stop is kept.
3. Damping: linear and rotational in the ratio 330:12 on a geometric schedule, at the kept
   stiffness. The first damping whose scoops all make contact, ring with at most
   ``max_reversals`` reversals (:mod:`excavate.tune.metrics`) and do not P-stop is kept.

Every trial is a run folder ``<out>/<stage>/<NN>_...``; ``tune.json`` holds every measurement,
``gains.png`` the search, and each trial folder ``tuning.png``, the search up to that trial with
that trial's tracking error after contact.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from excavate.config.experiment import Condition, ImpedanceConfig
from excavate.config.loader import LoadedExperiment
from excavate.records import STATUS_OK, ScoopRecord, read_timeseries, write_json
from excavate.tune.common import (
    TrialRunner,
    TuneError,
    impedance_controller,
    make_experiment,
    round_sig,
    safe_name,
    setup_of,
    write_fragment,
)
from excavate.tune.figures import plot_gains
from excavate.tune.metrics import RingingSpec, depth_reached_m, ringing

#: The paper's tuned gains set the ratios of rotational to linear gain.
STIFFNESS_RATIO = 80.0 / 750.0  # Nm/rad per N/m
DAMPING_RATIO = 12.0 / 330.0  # Nms/rad per Ns/m


@dataclass(frozen=True)
class GainSettings:
    """How the gain tuner searches.

    Attributes:
        scoops: scoops per trial.
        max_trials: the most trials per stage.
        k_start_n_m: first linear stiffness.
        k_factor: ratio of successive stiffnesses.
        b_start_ns_m: first linear damping.
        b_factor: ratio of successive dampings.
        depth_fraction: share of the planned depth every scoop must reach.
        max_reversals: the most reversals a well-damped scoop may show.
        ringing: how ringing is measured.
        pilot_scoops: scoops per terrain in the pilot.
        terrain: a terrain preset to tune on instead of the pilot's choice.
    """

    scoops: int = 2
    max_trials: int = 12
    k_start_n_m: float = 100.0
    k_factor: float = 1.25
    b_start_ns_m: float = 10.0
    b_factor: float = 1.5
    depth_fraction: float = 0.9
    max_reversals: int = 1
    ringing: RingingSpec = field(default_factory=RingingSpec)
    pilot_scoops: int = 2
    terrain: str | None = None


@dataclass
class GainTrial:
    """One trial of a stage and what it measured (over all its scoops)."""

    stage: str
    index: int
    k_lin: float
    k_rot: float
    b_lin: float
    b_rot: float
    run_dir: str
    scoops: int
    pstops: int
    failed: int
    depth_fraction_min: float
    reversals_max: int | None
    ringing_mm_max: float
    passed: bool


@dataclass
class GainsResult:
    """The outcome of :func:`tune_gains`.

    Attributes:
        terrain: the preset tuned on.
        condition: the config condition whose setup was used.
        pilot: per-terrain pilot figures (empty with one terrain).
        trials: every trial, in order.
        stiffness: the kept stiffness trial (None: none passed).
        damping: the kept damping trial (None: none passed or not reached).
        fragment: the written fragment (None without a result).
    """

    terrain: str
    condition: str
    pilot: list[dict[str, Any]]
    trials: list[GainTrial]
    stiffness: GainTrial | None = None
    damping: GainTrial | None = None
    fragment: Path | None = None

    @property
    def controller(self) -> dict[str, Any] | None:
        """The tuned ``controller:`` section, or None."""
        if self.stiffness is None or self.damping is None:
            return None
        return {
            "type": "impedance",
            "stiffness_linear_n_m": round_sig(self.damping.k_lin),
            "stiffness_rotational_nm_rad": round_sig(self.damping.k_rot),
            "damping_linear_ns_m": round_sig(self.damping.b_lin),
            "damping_rotational_nms_rad": round_sig(self.damping.b_rot),
        }


def schedule(start: float, factor: float, n: int, limit: float) -> list[float]:
    """``start * factor**i`` for i < n, cut where it would pass ``limit``.

    Args:
        start: the first value.
        factor: the ratio of successive values.
        n: the most values.
        limit: the largest value allowed.

    Returns:
        The schedule.

    Raises:
        TuneError: a start that is not positive or a factor that is not > 1.
    """
    if start <= 0.0 or factor <= 1.0:
        raise TuneError(f"a schedule needs start > 0 and factor > 1, got {start} and {factor}")
    values = [start * factor**i for i in range(n)]
    return [v for v in values if v <= limit]


def _field_limit(name: str) -> float:
    for m in ImpedanceConfig.model_fields[name].metadata:
        if hasattr(m, "le"):
            return float(m.le)
    return float("inf")


# --------------------------------------------------------------------------- the terrain


def pick_terrain(
    loaded: LoadedExperiment, settings: GainSettings, out_dir: Path, runner: TrialRunner
) -> tuple[Condition, list[dict[str, Any]]]:
    """The condition on the hardest terrain, and the pilot's figures per terrain.

    Args:
        loaded: the experiment file, loaded.
        settings: ``terrain`` (skips the pilot) and ``pilot_scoops``.
        out_dir: the tuning folder; the pilot's run folder is ``out_dir/pilot``.
        runner: runs the pilot.

    Returns:
        (the first condition on the chosen terrain, one dict per terrain: P-stop rate, mean depth
        fraction, grain size x friction; empty without a pilot).

    Raises:
        TuneError: ``settings.terrain`` is not a terrain of the config.
    """
    e = loaded.experiment
    by_terrain: dict[str, Condition] = {}
    for c in e.conditions:
        by_terrain.setdefault(c.terrain.model_dump_json(), c)
    candidates = list(by_terrain.values())
    if settings.terrain is not None:
        chosen = [c for c in candidates if c.terrain.preset == settings.terrain]
        if not chosen:
            known = ", ".join(sorted({c.terrain.preset for c in candidates}))
            raise TuneError(f"--terrain {settings.terrain!r} is not in the config (it has {known})")
        return chosen[0], []
    if len(candidates) == 1:
        return candidates[0], []
    conditions = []
    for i, c in enumerate(candidates):
        setup = setup_of(c)
        setup["primitives"] = {}
        ctl = c.controller
        setup["controller"] = impedance_controller(
            c,
            ctl.stiffness_linear_n_m,
            ctl.stiffness_rotational_nm_rad,
            ctl.damping_linear_ns_m,
            ctl.damping_rotational_nms_rad,
        )
        conditions.append({"name": f"{safe_name(c.terrain.preset)}_{i}", **setup})
    name = safe_name(f"{e.name}-tune-pilot", 80)
    pilot = make_experiment(loaded, name, settings.pilot_scoops, conditions)
    if runner.progress:
        runner.progress.trial_started("pilot: P-stop rate per terrain")
    run_dir = out_dir / "pilot"
    records = runner.run(pilot, run_dir)
    rows = []
    for spec, c in zip(conditions, candidates, strict=True):
        rs = [r for r in records if r.condition == spec["name"] and r.status == STATUS_OK]
        depths = [_depth_fraction(run_dir, r, c.scoop.depth_m) for r in rs]
        terrain = pilot.terrains[spec["name"]]
        rows.append(
            {
                "condition": c.name,
                "terrain": c.terrain.preset,
                "scoops": len(rs),
                "pstop_rate": sum(r.pstop for r in rs) / len(rs) if rs else 0.0,
                "depth_fraction_mean": float(np.mean(depths)) if depths else 0.0,
                "grain_size_x_friction": 0.5
                * (terrain.particle.size_min_m + terrain.particle.size_max_m)
                * terrain.particle.friction,
            }
        )
    best = max(
        range(len(rows)),
        key=lambda i: (
            rows[i]["pstop_rate"],
            -rows[i]["depth_fraction_mean"],
            rows[i]["grain_size_x_friction"],
        ),
    )
    return candidates[best], rows


# --------------------------------------------------------------------------- one trial


def _depth_fraction(run_dir: Path, record: ScoopRecord, planned_m: float) -> float:
    return depth_reached_m(read_timeseries(run_dir, record)) / planned_m


def _measure(
    run_dir: Path, records: list[ScoopRecord], planned_m: float, spec: RingingSpec
) -> dict[str, Any]:
    ok = [r for r in records if r.status == STATUS_OK]
    depth, revs, ring = [], [], []
    for r in ok:
        ts = read_timeseries(run_dir, r)
        depth.append(depth_reached_m(ts) / planned_m)
        rg = ringing(ts, spec)
        if rg.contact_t_s is not None:
            revs.append(rg.reversals)
            ring.append(rg.ringing_m)
    return {
        "scoops": len(ok),
        "pstops": sum(r.pstop for r in ok),
        "failed": len(records) - len(ok),
        "depth_fraction_min": min(depth) if depth else 0.0,
        # None unless every scoop made contact: ringing cannot be judged without it.
        "reversals_max": max(revs) if ok and len(revs) == len(ok) else None,
        "ringing_mm_max": 1e3 * max(ring) if ring else 0.0,
    }


@dataclass
class _Stage:
    """One stage's fixed parts: the name, the pass test and the gains of trial i."""

    name: str
    values: list[float]
    gains: Callable[[float], tuple[float, float, float, float]]
    passes: Callable[[dict[str, Any]], bool]


def _run_stage(
    stage: _Stage,
    loaded: LoadedExperiment,
    condition: Condition,
    settings: GainSettings,
    out_dir: Path,
    runner: TrialRunner,
    result: GainsResult,
) -> GainTrial | None:
    for i, value in enumerate(stage.values):
        k_lin, k_rot, b_lin, b_rot = stage.gains(value)
        label = f"{stage.name} {i + 1}: K {k_lin:.4g} N/m, B {b_lin:.4g} Ns/m"
        if runner.progress:
            runner.progress.trial_started(label)
        setup = setup_of(condition)
        setup["primitives"] = {}  # plain PDS, as in the paper
        setup["controller"] = impedance_controller(condition, k_lin, k_rot, b_lin, b_rot)
        tag = f"{i + 1:02d}_K{k_lin:.4g}_B{b_lin:.4g}"
        name = safe_name(f"{loaded.experiment.name}-tune-{stage.name}-{tag}", 80)
        trial_exp = make_experiment(
            loaded, name, settings.scoops, [{"name": safe_name(tag, 100), **setup}]
        )
        run_dir = out_dir / stage.name / tag
        records = runner.run(trial_exp, run_dir)
        m = _measure(run_dir, records, condition.scoop.depth_m, settings.ringing)
        trial = GainTrial(
            stage=stage.name,
            index=i + 1,
            k_lin=k_lin,
            k_rot=k_rot,
            b_lin=b_lin,
            b_rot=b_rot,
            run_dir=str(run_dir.relative_to(out_dir)),
            passed=stage.passes(m),
            **m,
        )
        result.trials.append(trial)
        _save(out_dir, result, settings)
        ts = read_timeseries(run_dir, records[0]) if records[0].status == STATUS_OK else None
        plot_gains(
            result.trials, settings, run_dir / "tuning.png", trace=ts, trace_label=trial.run_dir
        )
        if runner.progress:
            runner.progress.trial_done()
        if trial.passed:
            return trial
    return None


def _save(out_dir: Path, result: GainsResult, settings: GainSettings) -> None:
    write_json(
        out_dir / "tune.json",
        {
            "tuner": "gains",
            "settings": asdict(settings),
            "terrain": result.terrain,
            "condition": result.condition,
            "pilot": result.pilot,
            "trials": [asdict(t) for t in result.trials],
            "controller": result.controller,
            "fragment": str(result.fragment) if result.fragment else None,
        },
    )


# --------------------------------------------------------------------------- the procedure


def tune_gains(
    loaded: LoadedExperiment,
    out_dir: Path,
    settings: GainSettings,
    runner: TrialRunner,
    fragment: Path | None = None,
) -> GainsResult:
    """Tune stiffness, then damping, on the config's hardest terrain (module docstring).

    Args:
        loaded: the experiment file, loaded.
        out_dir: the tuning folder (must not exist or be empty).
        settings: schedules, criteria and scoops per trial.
        runner: runs each trial as a run folder.
        fragment: where the ``controller:`` fragment goes (default ``out_dir/gains.yaml``).

    Returns:
        Every trial and the kept gains; ``fragment`` is set when both stages passed.

    Raises:
        TuneError: bad settings, an existing folder, or a trial whose scoops all failed.
    """
    if out_dir.exists() and (not out_dir.is_dir() or any(out_dir.iterdir())):
        raise TuneError(f"{out_dir} exists and is not empty; choose another --out")
    if settings.scoops < 1 or settings.max_trials < 1 or not 0.0 < settings.depth_fraction <= 1.0:
        raise TuneError("--scoops and --max-trials must be >= 1 and the depth fraction in (0, 1]")
    out_dir.mkdir(parents=True, exist_ok=True)
    condition, pilot = pick_terrain(loaded, settings, out_dir, runner)
    result = GainsResult(condition.terrain.preset, condition.name, pilot, [])
    _save(out_dir, result, settings)
    ctl = condition.controller
    k_values = schedule(
        settings.k_start_n_m,
        settings.k_factor,
        settings.max_trials,
        min(
            _field_limit("stiffness_linear_n_m"),
            _field_limit("stiffness_rotational_nm_rad") / STIFFNESS_RATIO,
        ),
    )
    stiffness = _Stage(
        "stiffness",
        k_values,
        lambda k: (k, k * STIFFNESS_RATIO, ctl.damping_linear_ns_m, ctl.damping_rotational_nms_rad),
        lambda m: (
            m["failed"] == 0
            and m["pstops"] == 0
            and m["depth_fraction_min"] >= settings.depth_fraction
        ),
    )
    result.stiffness = _run_stage(stiffness, loaded, condition, settings, out_dir, runner, result)
    if result.stiffness is not None:
        k = result.stiffness
        b_values = schedule(
            settings.b_start_ns_m,
            settings.b_factor,
            settings.max_trials,
            min(
                _field_limit("damping_linear_ns_m"),
                _field_limit("damping_rotational_nms_rad") / DAMPING_RATIO,
            ),
        )
        damping = _Stage(
            "damping",
            b_values,
            lambda b: (k.k_lin, k.k_rot, b, b * DAMPING_RATIO),
            lambda m: (
                m["failed"] == 0
                and m["pstops"] == 0
                and m["reversals_max"] is not None
                and m["reversals_max"] <= settings.max_reversals
            ),
        )
        result.damping = _run_stage(damping, loaded, condition, settings, out_dir, runner, result)
    plot_gains(result.trials, settings, out_dir / "gains.png")
    if result.controller is not None:
        result.fragment = write_fragment(
            fragment or out_dir / "gains.yaml",
            {"controller": result.controller},
            [
                f"excavate tune gains: {loaded.source or loaded.experiment.name}, terrain "
                f"{result.terrain} (condition {result.condition})",
                f"evidence: {out_dir} (tune.json, gains.png, one run folder per trial)",
                "include it from an experiment file: include: [gains.yaml]",
            ],
        )
    _save(out_dir, result, settings)
    return result


def failure_message(result: GainsResult, settings: GainSettings) -> str:
    """Why the tuner found no gains, for the CLI (exit code 1).

    Args:
        result: a result without a fragment.
        settings: the criteria, quoted in the message.

    Returns:
        One sentence with what to change.
    """
    if result.stiffness is None:
        return (
            f"no stiffness up to {result.trials[-1].k_lin:.4g} N/m reached "
            f"{100 * settings.depth_fraction:.0f}% of the planned depth without a P-stop on "
            f"{result.terrain}; raise --k-start, --k-factor or --max-trials"
        )
    return (
        f"no damping up to {result.trials[-1].b_lin:.4g} Ns/m brought the ringing to "
        f"<= {settings.max_reversals} reversal(s) without a P-stop; raise --b-factor or --max-trials"
    )
