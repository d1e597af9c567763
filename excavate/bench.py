"""``excavate bench``: how fast the simulator and the control loop are, measured side by side.

Per terrain, one fixed reference scoop (RAIC with swivel, twist and dive, the paper's scoop and
P-stop limits) runs in three scenes, each measurement in its own child process (so its peak
memory is its own), interleaved in one run:

* ``fast``: the ``SimBackendConfig`` defaults (static rigid walls, grains beyond
  ``activation_radius_m`` of the scoop frozen until it comes near);
* ``slow``: the settings before the speed work (fixed-base multibody walls, PyBullet's
  ``createMultiBody`` default, every grain simulated): the physics reference;
* ``defaults``: the same scene with PyBullet's default engine parameters (50 solver iterations,
  2 cm contact breaking threshold, sorted pairs), multibody walls, every grain simulated.

Speeds are compared as real-time factors (simulated seconds per wall second): a P-stop ends the
scoops of two scenes at different times, so their wall times are not comparable, their rates are.
The physics check runs the slow and the fast scene on the same seeds and asks that their P-stop
rates and mean held volumes (the report's volume) agree within the seed-to-seed spread. The
height-map volume is shown beside it but not gated: a restored bed at rest drifts (the bench
measures it, ``rest_drift``), so its noise floor is of the order of the signal.

The control step is timed inside the real loop (:func:`excavate.control.loop.run_scoop`) against a
backend that does nothing, so the figure is the loop's own cost per 2 ms period: trajectory sample,
RAIC attractor update, admittance step, pose operations and recording.
"""

from __future__ import annotations

import os
import resource
import tempfile
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np

from excavate.backends.base import Backend, Observation, ScoopSetup
from excavate.config.experiment import PAPER_BEST_PRIMITIVES, Condition
from excavate.config.terrain import PRESET_DIR
from excavate.control.loop import run_scoop
from excavate.trajectory import plan_scoop

#: The reference condition of the benchmarks: RAIC with swivel, twist and dive, the heaviest step.
REFERENCE_CONDITION = {
    "name": "reference",
    "controller": {"type": "raic"},
    "primitives": PAPER_BEST_PRIMITIVES.model_dump(),
    "limits": {"force_n": 60, "torque_nm": 10},
}
#: The scenes compared, as overrides of ``SimBackendConfig``.
SCENES: dict[str, dict[str, Any]] = {
    "fast": {"static_bodies": "rigid"},
    "slow": {"static_bodies": "multibody", "activation_radius_m": None},
    "defaults": {
        "engine_preset": "pybullet_defaults",
        "static_bodies": "multibody",
        "activation_radius_m": None,
    },
}
BENCH_TERRAINS = ("pebbles", "gravel", "slate", "mulch")
#: The volume the physics check gates on (the report's); the others are shown beside it.
GATED_VOLUME = "held_bulk"
#: Physics time of the bed-at-rest drift measurement.
REST_DRIFT_S = 1.0
#: Resolved like the terrain presets (the repository's ``configs/``), not against the working
#: directory: a bench started elsewhere used to measure for minutes, then fail on this path.
PROJECTED_CONFIG = PRESET_DIR.parent / "paper_ablation.yaml"
EXPERIMENT_SEED = 0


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


# --------------------------------------------------------------------------- one measurement


@dataclass(frozen=True)
class ScoopJob:
    """One reference scoop to measure in a child process.

    Attributes:
        terrain: preset name.
        scene: key of :data:`SCENES`.
        trial: trial index (seed, start point, bed variant as in a run).
        cache_dir: bed cache.
        scoop: overrides of the reference scoop (``ScoopConfig`` fields).
        sim: overrides of ``SimBackendConfig`` common to all scenes.
        terrain_overrides: overrides of the preset.
    """

    terrain: str
    scene: str
    trial: int
    cache_dir: str
    scoop: dict[str, Any] = field(default_factory=dict)
    sim: dict[str, Any] = field(default_factory=dict)
    terrain_overrides: dict[str, Any] = field(default_factory=dict)


def _condition(job: ScoopJob) -> Condition:
    data = dict(REFERENCE_CONDITION, terrain={"preset": job.terrain}, scoop=dict(job.scoop))
    return Condition.model_validate(data)


def _backend(job: ScoopJob) -> Any:
    from excavate.backends.sim.backend import SimBackend
    from excavate.config.loader import load_terrain
    from excavate.config.sim import SimBackendConfig

    condition = _condition(job)
    config = SimBackendConfig(**{**job.sim, **SCENES[job.scene]})
    terrain = load_terrain(job.terrain, job.terrain_overrides or None)
    return SimBackend(
        config, terrain, condition.limits, condition.scoop.surface_z_m, Path(job.cache_dir)
    )


def _setup(job: ScoopJob) -> tuple[Condition, Any, ScoopSetup]:
    from excavate.runner import trial_seed

    condition = _condition(job)
    seed = trial_seed(EXPERIMENT_SEED, job.trial)
    points = condition.scoop.start_points_m
    x, y = points[job.trial % len(points)]
    jitter = np.random.default_rng(seed).uniform(-1.0, 1.0, 2) * condition.scoop.start_jitter_m
    start = (float(x + jitter[0]), float(y + jitter[1]))
    trajectory = plan_scoop(condition.scoop, condition.primitives, start)
    setup = ScoopSetup(
        trajectory.poses[0], seed, job.trial, condition.name, trajectory.region_xy_m()
    )
    return condition, trajectory, setup


def pour_job(job: ScoopJob) -> float:
    """Pour (or load) the job's bed; returns the wall seconds it took.

    Args:
        job: the scoop whose bed is needed.
    """
    from excavate.backends.sim.bed import load_or_pour_bed
    from excavate.backends.sim.world import patch_for_region

    backend = _backend(job)
    _, _, setup = _setup(job)
    patch = patch_for_region(
        setup.region_xy_m,
        backend.config,
        backend.surface_z_m,
        backend.terrain.bed.fill_height_m,
    )
    started = time.perf_counter()
    load_or_pour_bed(
        backend.terrain,
        backend.config.bed_variant(job.trial),
        patch,
        backend.config,
        backend.cache_dir,
    )
    return time.perf_counter() - started


def measure_job(job: ScoopJob) -> dict[str, Any]:
    """Run one reference scoop through the real control loop and time it.

    The bed must be in the cache (see :func:`pour_job`), so pouring is not timed.

    Args:
        job: what to run.

    Returns:
        Wall time, simulated time, real-time factor, particle-steps per second, grains (and how
        many stayed frozen), the outcome (P-stop, its time, volumes) and this process's peak
        resident memory.
    """
    condition, trajectory, setup = _setup(job)
    backend = _backend(job)
    backend.connect()
    try:
        started = time.perf_counter()
        result = run_scoop(backend, condition, trajectory, setup)
        wall = time.perf_counter() - started
        steps = backend.physics_steps
        simulated = steps * backend.config.physics_step_s
        grains, frozen = backend.grain_count, backend.frozen_grain_count
    finally:
        backend.disconnect()
    return {
        "terrain": job.terrain,
        "scene": job.scene,
        "trial": job.trial,
        "wall_s": wall,
        "simulated_s": simulated,
        "rtf": simulated / wall,
        "particle_steps_per_s": grains * steps / wall,
        "grains": grains,
        "frozen_at_end": frozen,
        "pstop": result.pstop,
        "pstop_time_s": result.pstop_index * Backend.control_period_s
        if result.pstop_index is not None
        else None,
        "volume_cm3": result.volume_cm3,
        "peak_memory_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
    }


def rest_drift_job(job: ScoopJob) -> dict[str, float]:
    """How much the job's restored bed moves at rest, the arm parked above it.

    Args:
        job: whose bed (its trial's variant and patch) to restore.

    Returns:
        ``heightmap_cm3_s`` (height-map volume lost per second) and ``median_mm_s`` (median grain
        displacement per second), over ``REST_DRIFT_S`` after the backend's ``restore_relax_s``.
    """
    _, _, setup = _setup(job)
    backend = _backend(job)
    backend.connect()
    try:
        drift = backend.rest_drift(setup, REST_DRIFT_S)
    finally:
        backend.disconnect()
    return {
        "heightmap_cm3_s": drift["heightmap_cm3"] / REST_DRIFT_S,
        "median_mm_s": drift["median_mm"] / REST_DRIFT_S,
    }


def _in_child(function: Callable[[ScoopJob], Any], job: ScoopJob) -> Any:
    """Run ``function(job)`` in a fresh process (its own peak memory, no state carried over)."""
    with ProcessPoolExecutor(1, mp_context=get_context("spawn")) as pool:
        return pool.submit(function, job).result()


def _parallel(jobs: list[ScoopJob], workers: int) -> float:
    """Wall seconds for ``jobs`` spread over ``workers`` processes (each job in its own process)."""
    started = time.perf_counter()
    with ProcessPoolExecutor(
        workers, mp_context=get_context("spawn"), max_tasks_per_child=1
    ) as pool:
        list(pool.map(measure_job, jobs))
    return time.perf_counter() - started


# --------------------------------------------------------------------------- the whole bench


@dataclass
class BenchOptions:
    """What ``excavate bench`` measures.

    Attributes:
        terrains: presets to measure.
        seeds: trials of the physics check (slow and fast scene each).
        parallel_scoops: scoops timed with 1 and with 2 workers.
        control_repeats: reference scoops timed for the control step.
        workers: workers of the projected run.
        cache_dir: bed cache (``None``: a fresh temporary folder, so pouring is timed too).
        scoop: overrides of the reference scoop (tests shorten it).
        sim: overrides of ``SimBackendConfig`` for every scene.
        terrain_overrides: overrides of every preset (tests use shallow beds).
        projected_config: experiment whose wall time is projected (``None``: skip).
    """

    terrains: tuple[str, ...] = BENCH_TERRAINS
    seeds: int = 3
    parallel_scoops: int = 4
    control_repeats: int = 3
    workers: int = 2
    cache_dir: Path | None = None
    scoop: dict[str, Any] = field(default_factory=dict)
    sim: dict[str, Any] = field(default_factory=dict)
    terrain_overrides: dict[str, Any] = field(default_factory=dict)
    projected_config: Path | None = PROJECTED_CONFIG

    @classmethod
    def quick(cls, **changes: Any) -> BenchOptions:
        """Fewer seeds and scoops: a few minutes instead of a quarter of an hour."""
        return cls(**{"seeds": 2, "parallel_scoops": 2, "control_repeats": 1, **changes})


def _spread(values: list[float]) -> dict[str, float]:
    arr = np.asarray(values, dtype=float)
    return {"mean": float(arr.mean()), "min": float(arr.min()), "max": float(arr.max())}


def _standard_error_sq(values: list[float]) -> float:
    """Squared standard error of the mean (sample variance / n; 0 for a single value)."""
    arr = np.asarray(values, dtype=float)
    return float(arr.var(ddof=1) / len(arr)) if len(arr) > 1 else 0.0


def physics_check(slow: list[dict[str, Any]], fast: list[dict[str, Any]]) -> dict[str, Any]:
    """Does the fast scene keep the slow scene's outcome on the same seeds?

    Passes when the P-stop rates differ by at most one scoop in ``len(slow)`` and the mean
    ``GATED_VOLUME`` of the two scenes differ by at most two standard errors of the difference
    (``sqrt(s_slow^2 / n + s_fast^2 / n)``, from the seed-to-seed spread of both scenes: the
    difference a change without physical effect stays within in ~95 % of runs). The other volumes
    are compared the same way and reported, not gated.

    A rule on the slow scene's range alone ("the fast mean inside [min, max]") fails whenever the
    slow seeds happen to agree (three pushes that all P-stop before the lift hold 0, 0, 0 cm^3,
    and any held grain in a fast seed is then "outside"), which says nothing about the physics.

    Args:
        slow: measurements of the slow scene, one per seed.
        fast: measurements of the fast scene on the same seeds.

    Returns:
        The rates, the volumes (both spreads, the difference of means, two standard errors), and
        ``passed``.
    """
    rate_slow = float(np.mean([m["pstop"] for m in slow]))
    rate_fast = float(np.mean([m["pstop"] for m in fast]))
    volumes = {}
    passed = abs(rate_fast - rate_slow) <= 1.0 / len(slow) + 1e-9
    for method in sorted(slow[0]["volume_cm3"]):
        slow_values = [m["volume_cm3"][method] or 0.0 for m in slow]
        fast_values = [m["volume_cm3"][method] or 0.0 for m in fast]
        difference = float(np.mean(fast_values) - np.mean(slow_values))
        two_se = 2.0 * float(
            np.sqrt(_standard_error_sq(slow_values) + _standard_error_sq(fast_values))
        )
        within = abs(difference) <= two_se + 1e-9
        volumes[method] = {
            "slow": _spread(slow_values),
            "fast": _spread(fast_values),
            "difference": difference,
            "two_standard_errors": two_se,
            "within": within,
            "gated": method == GATED_VOLUME,
        }
        if method == GATED_VOLUME:
            passed = passed and within
    return {
        "seeds": len(slow),
        "pstop_rate_slow": rate_slow,
        "pstop_rate_fast": rate_fast,
        "volume_cm3": volumes,
        "passed": bool(passed),
    }


def _terrain_bench(
    terrain: str, options: BenchOptions, cache: str, log: Callable[[str], None]
) -> dict[str, Any]:
    def job(scene: str, trial: int) -> ScoopJob:
        return ScoopJob(
            terrain, scene, trial, cache, options.scoop, options.sim, options.terrain_overrides
        )

    pour_s = [_in_child(pour_job, job("fast", t)) for t in range(options.seeds)]
    log(f"{terrain}: beds ready ({sum(pour_s):.1f} s)")
    runs: dict[str, list[dict[str, Any]]] = {"fast": [], "slow": [], "defaults": []}
    for trial in range(options.seeds):
        scenes = ("fast", "slow", "defaults") if trial == 0 else ("fast", "slow")
        for scene in scenes:
            m = _in_child(measure_job, job(scene, trial))
            runs[scene].append(m)
            log(
                f"{terrain} {scene:8s} seed {trial}: RTF {m['rtf']:.2f}, "
                f"{m['wall_s']:.1f} s wall, P-stop {m['pstop']}"
            )
    drift = _in_child(rest_drift_job, job("fast", 0))
    log(
        f"{terrain}: bed at rest drifts {drift['heightmap_cm3_s']:.0f} cm^3/s (height map), "
        f"median grain {drift['median_mm_s']:.2f} mm/s"
    )
    first = {scene: runs[scene][0] for scene in runs}
    fast = runs["fast"]
    return {
        "grains": first["fast"]["grains"],
        "frozen_at_end": first["fast"]["frozen_at_end"],
        "pour_s_per_bed": float(np.mean(pour_s)),
        "rtf": {scene: float(np.mean([m["rtf"] for m in runs[scene]])) for scene in runs},
        "particle_steps_per_s": float(np.mean([m["particle_steps_per_s"] for m in fast])),
        "wall_per_scoop_s": float(np.mean([m["wall_s"] for m in fast])),
        "simulated_per_scoop_s": float(np.mean([m["simulated_s"] for m in fast])),
        "peak_memory_mib": max(m["peak_memory_mib"] for ms in runs.values() for m in ms),
        # Same seed, same scene but the settings: rates compared on seed 0.
        "speedup_vs_slow": first["fast"]["rtf"] / first["slow"]["rtf"],
        "speedup_vs_defaults": first["fast"]["rtf"] / first["defaults"]["rtf"],
        "physics_check": physics_check(runs["slow"], fast),
        "rest_drift": drift,
        "runs": [m for ms in runs.values() for m in ms],
    }


def _parallel_bench(options: BenchOptions, cache: str) -> dict[str, Any]:
    """1 worker against 2 on ``parallel_scoops`` copies of one scoop (first terrain, seed 0).

    Identical scoops, so the ratio is the machine's parallel throughput: scoops of different
    lengths (a gravel scoop that P-stops at 4 s beside a slate scoop that runs 10 s) would
    measure the load imbalance of two jobs instead, which a real run of hundreds of scoops spreads.
    """
    job = ScoopJob(
        options.terrains[0],
        "fast",
        0,
        cache,
        options.scoop,
        options.sim,
        options.terrain_overrides,
    )
    jobs = [job] * options.parallel_scoops
    one = _parallel(jobs, 1)
    two = _parallel(jobs, 2)
    return {
        "scoops": len(jobs),
        "wall_1_worker_s": one,
        "wall_2_workers_s": two,
        "speedup_2_workers": one / two,
        "efficiency": one / two / 2.0,
    }


def project(
    config: Path, per_terrain: dict[str, dict[str, Any]], workers: int, efficiency: float
) -> dict[str, Any]:
    """Projected wall time of an experiment from the measured wall per scoop and per bed.

    ``sum over terrains (scoops x wall per scoop + beds x pour per bed) / (workers x efficiency)``,
    with the parallel efficiency measured with 2 workers (1.0 for one worker).

    Args:
        config: the experiment file.
        per_terrain: the bench's figures per terrain (``wall_per_scoop_s``, ``pour_s_per_bed``).
        workers: workers of the run.
        efficiency: measured parallel efficiency.

    Returns:
        Scoops per terrain, the terrains that were not measured, and the projected minutes.
    """
    from excavate.config import load_experiment
    from excavate.runner import scoop_tasks

    loaded = load_experiment(config)
    experiment = loaded.experiment
    counts: dict[str, int] = {}
    for task in scoop_tasks(experiment):
        name = loaded.terrains[task.condition].name
        counts[name] = counts.get(name, 0) + 1
    variants = getattr(experiment.backend, "bed_variants", 1)
    serial = 0.0
    for name, n in counts.items():
        if name in per_terrain:
            figures = per_terrain[name]
            serial += n * figures["wall_per_scoop_s"] + variants * figures["pour_s_per_bed"]
    eff = min(efficiency, 1.0) if workers > 1 else 1.0  # a noisy ratio above 2x is not a gain
    wall = serial / (workers * eff)
    return {
        "config": str(config),
        "workers": workers,
        "scoops": counts,
        "not_measured": sorted(set(counts) - set(per_terrain)),
        "serial_s": serial,
        "minutes": wall / 60.0,
    }


def run_bench(
    options: BenchOptions, log: Callable[[str], None] = lambda _message: None
) -> dict[str, Any]:
    """Every figure of ``excavate bench``.

    Args:
        options: what to measure.
        log: progress messages.

    Returns:
        ``control_step``, ``terrains`` (per preset), ``parallel``, ``projection`` (or ``None``),
        ``machine``, ``bar`` (the targets of the speed work, each with its measured value).
    """
    if options.projected_config is not None and not Path(options.projected_config).is_file():
        raise FileNotFoundError(f"projected config not found: {options.projected_config}")
    with tempfile.TemporaryDirectory(prefix="excavate-bench-") as tmp:
        cache = str(options.cache_dir or tmp)
        control = control_step_us(options.control_repeats)
        log(f"control step: median {control['median_us']:.1f} us, p99 {control['p99_us']:.1f} us")
        terrains = {t: _terrain_bench(t, options, cache, log) for t in options.terrains}
        parallel = _parallel_bench(options, cache)
        log(f"2 workers: {parallel['speedup_2_workers']:.2f}x one worker")
    projection = None
    if options.projected_config is not None:
        projection = project(
            options.projected_config, terrains, options.workers, parallel["efficiency"]
        )
    result = {
        "control_step": control,
        "terrains": terrains,
        "parallel": parallel,
        "projection": projection,
        "machine": {"cpus": os.cpu_count(), "load_1min": os.getloadavg()[0]},
    }
    result["bar"] = bar_checks(result)
    return result


def bar_checks(result: dict[str, Any]) -> list[dict[str, Any]]:
    """The targets of the speed work, each with the measured figure and whether it is met."""
    checks = []

    def add(name: str, value: float | None, target: float, at_least: bool) -> None:
        met = value is not None and (value >= target if at_least else value <= target)
        checks.append({"name": name, "value": value, "target": target, "met": bool(met)})

    for name, figures in result["terrains"].items():
        rtf_target = 1.0 if name in ("gravel", "slate") else 0.5
        add(f"{name}: real-time factor", figures["rtf"]["fast"], rtf_target, True)
        add(f"{name}: x PyBullet defaults", figures["speedup_vs_defaults"], 10.0, True)
        add(f"{name}: peak memory MiB", figures["peak_memory_mib"], 1024.0, False)
        checks.append(
            {
                "name": f"{name}: physics check",
                "value": None,
                "target": None,
                "met": figures["physics_check"]["passed"],
            }
        )
    add("control step median us", result["control_step"]["median_us"], 20.0, False)
    add("2 workers / 1 worker", result["parallel"]["speedup_2_workers"], 1.8, True)
    projection = result["projection"]
    if projection is not None:
        minutes = None if projection["not_measured"] else projection["minutes"]
        add(f"{projection['config']} minutes", minutes, 30.0, False)
    return checks


def render(result: dict[str, Any]) -> Any:
    """The rich tables of a bench result (terrains, then the bar)."""
    from rich.console import Group
    from rich.table import Table

    table = Table(title="Reference scoop: RTF fast / slow / PyBullet defaults (dflt)")
    for column in (
        "terrain",
        "grains",
        "RTF",
        "slow",
        "dflt",
        "x slow",
        "x dflt",
        "p-steps/s",
        "wall s",
        "MiB",
        "physics",
        "rest cm3/s",
    ):
        table.add_column(column, justify="left" if column == "terrain" else "right")
    for name, f in result["terrains"].items():
        check = f["physics_check"]
        table.add_row(
            name,
            str(f["grains"]),
            f"{f['rtf']['fast']:.2f}",
            f"{f['rtf']['slow']:.2f}",
            f"{f['rtf']['defaults']:.2f}",
            f"{f['speedup_vs_slow']:.2f}",
            f"{f['speedup_vs_defaults']:.1f}",
            f"{f['particle_steps_per_s']:.3g}",
            f"{f['wall_per_scoop_s']:.1f}",
            f"{f['peak_memory_mib']:.0f}",
            "pass" if check["passed"] else "FAIL",
            f"{f['rest_drift']['heightmap_cm3_s']:.0f}",
        )
    bar = Table(title="Against the bar")
    for column in ("target", "measured", "bar", "met"):
        bar.add_column(column)
    for c in result["bar"]:
        value = "" if c["value"] is None else f"{c['value']:.3g}"
        target = "" if c["target"] is None else f"{c['target']:.3g}"
        bar.add_row(c["name"], value, target, "yes" if c["met"] else "[red]no[/]")
    return Group(table, bar)
