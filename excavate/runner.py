"""Conditions x trials -> scoops: run folders, seeds, workers, progress, resume.

Each scoop is a :class:`ScoopTask` with its own seed, derived from the experiment seed and the
trial index only, so every condition meets the same beds and start points (common random numbers:
differences between methods are not drowned in bed-to-bed noise), and a scoop's outcome does not
depend on which worker ran it or in which order. Records are written by the driver process, one
scoop at a time, atomically, as each scoop ends.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import multiprocessing as mp
import os
import platform
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import traceback
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from excavate import __version__
from excavate.backends import make_backend
from excavate.backends.base import Backend, ConnectionLostError, ScoopSetup
from excavate.config.experiment import Condition, Experiment
from excavate.config.loader import LoadedExperiment, condition_matches
from excavate.config.terrain import TerrainPreset
from excavate.control.loop import ScoopResult, run_scoop
from excavate.records import (
    STATUS_FAILED,
    STATUS_OK,
    ScoopRecord,
    atomic_write_text,
    load_records,
    read_record,
    scoop_paths,
    summarise,
    timeseries_csv,
    write_json,
    write_scoop,
    write_summary,
)
from excavate.trajectory import Trajectory, plan_scoop

REPO_ROOT = Path(__file__).resolve().parents[1]


class RunError(Exception):
    """The run cannot start or continue (existing folder, config mismatch on resume, ...)."""


@dataclass(frozen=True)
class ScoopTask:
    """One scoop to carry out."""

    condition_index: int
    condition: str
    trial: int
    seed: int
    start_xy_m: tuple[float, float]


def trial_seed(experiment_seed: int, trial: int) -> int:
    """The seed of trial ``trial``: the same in every condition (common random numbers)."""
    return int(np.random.SeedSequence([experiment_seed, trial]).generate_state(1)[0])


def scoop_tasks(experiment: Experiment) -> list[ScoopTask]:
    """Every scoop of the experiment, condition by condition, trial by trial.

    Trial i starts at ``start_points_m[i mod n]`` plus a uniform offset of at most
    ``start_jitter_m`` drawn from the trial's seed.
    """
    tasks = []
    for ci, c in enumerate(experiment.conditions):
        for trial in range(c.trials or experiment.trials):
            seed = trial_seed(experiment.seed, trial)
            x, y = c.scoop.start_points_m[trial % len(c.scoop.start_points_m)]
            jitter = np.random.default_rng(seed).uniform(-1.0, 1.0, size=2) * c.scoop.start_jitter_m
            tasks.append(
                ScoopTask(ci, c.name, trial, seed, (float(x + jitter[0]), float(y + jitter[1])))
            )
    return tasks


def plan_for(condition: Condition, task: ScoopTask, dt_s: float) -> Trajectory:
    """The planned trajectory of one scoop."""
    return plan_scoop(condition.scoop, condition.primitives, task.start_xy_m, dt_s=dt_s)


# --------------------------------------------------------------------------- one scoop


BackendFactory = Callable[..., Backend]


class _BackendPool:
    """Connected backends of one process, one per physics setting (terrain, limits, surface)."""

    def __init__(
        self,
        experiment: Experiment,
        terrains: dict[str, TerrainPreset],
        cache_dir: Path,
        factory: BackendFactory = make_backend,
    ) -> None:
        self.experiment = experiment
        self.terrains = terrains
        self.cache_dir = cache_dir
        self.factory = factory
        self._open: dict[str, Backend] = {}

    def _key(self, condition: Condition) -> str:
        terrain = self.terrains[condition.name]
        return json.dumps(
            [
                terrain.model_dump(mode="json"),
                condition.limits.model_dump(mode="json"),
                condition.scoop.surface_z_m,
            ]
        )

    def get(self, condition: Condition) -> Backend:
        """The connected backend for this condition's physics, opened on first use."""
        key = self._key(condition)
        if key not in self._open:
            terrain = self.terrains[condition.name]
            backend = self.factory(
                self.experiment.backend,
                terrain,
                condition.limits,
                condition.scoop.surface_z_m,
                self.cache_dir,
            )
            backend.connect()
            self._open[key] = backend
        return self._open[key]

    def discard(self, condition: Condition) -> None:
        """Drop a backend that raised, so the next scoop starts from a fresh one."""
        backend = self._open.pop(self._key(condition), None)
        if backend is not None:
            try:
                backend.disconnect()
            except Exception:  # noqa: BLE001 - the scoop's own error is the one worth reporting
                pass

    def close(self) -> None:
        for backend in self._open.values():
            try:
                backend.disconnect()
            except Exception:  # noqa: BLE001 - closing everything matters more than one error
                pass
        self._open.clear()


def scoop_setup(condition: Condition, task: ScoopTask, trajectory: Trajectory) -> ScoopSetup:
    """What the backend is told of a scoop before it starts (its start pose, seed, bed, region).

    Args:
        condition: the scoop's condition.
        task: the scoop's trial and seed.
        trajectory: its plan (``plan_for``).

    Returns:
        The setup ``run_scoop`` passes to ``prepare_scoop``.
    """
    return ScoopSetup(
        start_pose=trajectory.poses[0],
        seed=task.seed,
        trial=task.trial,
        condition=condition.name,
        region_xy_m=trajectory.region_xy_m(margin_m=0.0),
    )


def execute(pool: _BackendPool, run_name: str, task: ScoopTask) -> tuple[ScoopRecord, bytes]:
    """Carry out one scoop and build its record; a failure becomes a ``failed`` record."""
    experiment = pool.experiment
    condition = experiment.conditions[task.condition_index]
    dt = Backend.control_period_s
    started = time.perf_counter()
    trajectory = plan_for(condition, task, dt)
    result: ScoopResult | None = None
    failure: tuple[str, str] | None = None
    try:
        backend = pool.get(condition)
        result = run_scoop(backend, condition, trajectory, scoop_setup(condition, task, trajectory))
    except ConnectionLostError as exc:
        # Recorded like any failure, then the run stops (see run_experiment).
        failure = (f"{type(exc).__name__}: {exc}", traceback.format_exc())
        pool.discard(condition)
    except Exception as exc:  # noqa: BLE001 - a failed scoop is recorded, the run goes on
        failure = (f"{type(exc).__name__}: {exc}", traceback.format_exc())
        pool.discard(condition)
    wall = time.perf_counter() - started
    return _record(
        run_name, experiment, condition, task, trajectory, result, failure, pool.terrains, wall
    )


def _record(
    run_name: str,
    experiment: Experiment,
    condition: Condition,
    task: ScoopTask,
    trajectory: Trajectory,
    result: ScoopResult | None,
    failure: tuple[str, str] | None,
    terrains: dict[str, TerrainPreset],
    wall_s: float,
) -> tuple[ScoopRecord, bytes]:
    dt = Backend.control_period_s
    start = trajectory.poses[0][:3, 3].tolist()
    common: dict[str, Any] = dict(
        run_name=run_name,
        condition=condition.name,
        method=condition.method or condition.name,
        condition_index=task.condition_index,
        trial=task.trial,
        seed=task.seed,
        terrain=terrains[condition.name].name,
        controller=condition.controller.type,
        backend=experiment.backend.type,
        start_point_m=start,
        planned_duration_s=trajectory.duration_s,
        wall_time_s=wall_s,
        phase_start_s=dict(trajectory.phase_start_s),
        primitives=condition.primitives.model_dump(),
        grid_point=condition.grid_point,
    )
    if result is None:
        assert failure is not None
        record = ScoopRecord(
            **common,
            status=STATUS_FAILED,
            pstop=False,
            completion_pct=0.0,
            volume_cm3={},
            peak_force_n=float("nan"),
            peak_torque_nm=float("nan"),
            duration_s=0.0,
            failure_reason=failure[0],
            traceback=failure[1],
        )
        return record, timeseries_csv(np.zeros((0, 31)), [])
    pstop_time = result.pstop_index * dt if result.pstop_index is not None else None
    timing = dict(result.timing)
    max_misses = getattr(experiment.backend, "max_deadline_misses", None)
    if max_misses is not None:  # hardware: too many missed deadlines mark the scoop late
        timing["late"] = int(timing.get("deadline_misses", 0)) > max_misses
    record = ScoopRecord(
        **common,
        status=STATUS_OK,
        pstop=result.pstop,
        completion_pct=result.completion_pct,
        volume_cm3=result.volume_cm3,
        peak_force_n=result.peak_force_n,
        peak_torque_nm=result.peak_torque_nm,
        duration_s=(len(result.rows) - 1) * dt,
        pstop_phase=result.phases[result.pstop_index] if result.pstop_index is not None else None,
        pstop_time_s=pstop_time,
        pstop_wrench=result.rows[result.pstop_index, 25:31].tolist()
        if result.pstop_index is not None
        else None,
        stop_reason=result.stop_reason,
        timing=timing,
        samples=len(result.rows),
    )
    return record, timeseries_csv(result.rows, result.phases)


# --------------------------------------------------------------------------- workers

_WORKER_POOL: _BackendPool | None = None
_WORKER_RUN_NAME = ""
_WORKER_KEY = ""  # which experiment a Ray worker's pool was built for


def _worker_init(
    experiment_json: str, terrains_json: dict[str, str], cache_dir: str, run_name: str
) -> None:
    global _WORKER_POOL, _WORKER_RUN_NAME
    experiment = Experiment.model_validate_json(experiment_json)
    terrains = {k: TerrainPreset.model_validate_json(v) for k, v in terrains_json.items()}
    _WORKER_POOL = _BackendPool(experiment, terrains, Path(cache_dir))
    _WORKER_RUN_NAME = run_name


def _worker_execute(task: ScoopTask) -> tuple[ScoopRecord, bytes]:
    assert _WORKER_POOL is not None
    return execute(_WORKER_POOL, _WORKER_RUN_NAME, task)


def _ray_task(
    init_args: tuple[str, dict[str, str], str, str], task: ScoopTask
) -> tuple[ScoopRecord, bytes]:
    """One scoop as a Ray task: the worker process keeps its backends between tasks."""
    global _WORKER_KEY
    key = hashlib.sha256(json.dumps(init_args, sort_keys=True).encode()).hexdigest()
    if _WORKER_POOL is None or key != _WORKER_KEY:
        if _WORKER_POOL is not None:
            _WORKER_POOL.close()
        _worker_init(*init_args)
        _WORKER_KEY = key
    return _worker_execute(task)


def _ray_results(
    init_args: tuple[str, dict[str, str], str, str],
    tasks: list[ScoopTask],
    workers: int,
    address: str | None,
) -> Iterator[tuple[ScoopRecord, bytes]]:
    """Scoops as Ray tasks on a cluster (``address``) or a local Ray instance; results in the
    order they finish, written by the driver."""
    try:
        import ray
    except ImportError:
        raise RunError("--executor ray needs Ray: pip install 'excavate[cluster]'") from None
    started_here = not ray.is_initialized()
    if started_here:
        kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False}
        if address:
            kwargs["address"] = address
        else:
            kwargs["num_cpus"] = workers
        try:
            ray.init(**kwargs)
        except (ConnectionError, RuntimeError, ValueError) as exc:
            raise RunError(
                f"cannot reach the Ray cluster at {address or 'a local instance'}: {exc}"
            ) from None
    remote = ray.remote(num_cpus=1, max_retries=0)(_ray_task)
    pending = [remote.remote(init_args, task) for task in tasks]
    try:
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            yield ray.get(done[0])
    finally:
        for ref in pending:
            ray.cancel(ref, force=True)
        if started_here:
            ray.shutdown()


def _results(
    loaded: LoadedExperiment,
    tasks: list[ScoopTask],
    workers: int,
    cache_dir: Path,
    run_name: str,
    factory: BackendFactory,
    executor: str = "local",
    address: str | None = None,
) -> Iterator[tuple[ScoopRecord, bytes]]:
    init_args = (
        loaded.experiment.model_dump_json(),
        {k: v.model_dump_json() for k, v in loaded.terrains.items()},
        str(cache_dir),
        run_name,
    )
    if executor == "ray":
        yield from _ray_results(init_args, tasks, workers, address)
        return
    if workers <= 1:
        pool = _BackendPool(loaded.experiment, loaded.terrains, cache_dir, factory)
        try:
            for task in tasks:
                yield execute(pool, run_name, task)
        finally:
            pool.close()
        return
    ctx = mp.get_context("spawn")  # a fresh interpreter per worker: one PyBullet instance each
    with ctx.Pool(
        workers, initializer=_worker_init, initargs=init_args, maxtasksperchild=None
    ) as pool:
        yield from pool.imap_unordered(_worker_execute, tasks, chunksize=1)


# --------------------------------------------------------------------------- the run


def default_run_dir(experiment: Experiment, runs_root: Path = Path("runs")) -> Path:
    """``runs/<name>/<YYYY-MM-DD_HH-MM-SS>``, with a suffix if that folder exists already."""
    stamp = _dt.datetime.now().strftime("%Y-%m-%d_%H-%M-%S")
    base = runs_root / experiment.name / stamp
    candidate, k = base, 1
    while candidate.exists():
        candidate = base.with_name(f"{stamp}_{k}")
        k += 1
    return candidate


def config_fingerprint(loaded: LoadedExperiment) -> str:
    """SHA-256 of the resolved experiment and terrains: what a resumed run must match."""
    blob = json.dumps(
        {
            "experiment": loaded.experiment.model_dump(mode="json"),
            "terrains": {k: v.model_dump(mode="json") for k, v in sorted(loaded.terrains.items())},
        },
        sort_keys=True,
    )
    return hashlib.sha256(blob.encode()).hexdigest()


def code_version() -> dict[str, Any]:
    """The package version and git commit of the code that runs."""
    info: dict[str, Any] = {"excavate": __version__, "git_commit": None, "git_dirty": None}
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            cwd=REPO_ROOT,
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=REPO_ROOT,
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        ).stdout.strip()
        info.update(git_commit=commit, git_dirty=bool(dirty))
    except (OSError, subprocess.SubprocessError):
        pass
    return info


def _versions() -> dict[str, str | None]:
    out: dict[str, str | None] = {"python": sys.version.split()[0]}
    for pkg in ("numpy", "scipy", "pydantic", "pybullet", "ur_rtde", "typer", "rich", "pyyaml"):
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            out[pkg] = None
    return out


def _cpu() -> dict[str, Any]:
    """What decides the last bits of the numerics: the CPU, numpy's SIMD kernels, OpenBLAS's core.

    A scoop is chaotic: on another kind of CPU the BLAS and libm results differ in their last
    bits, and the same seed can end in another outcome (docs/simulator.md, Determinism). Each
    entry is ``None`` where this platform does not tell.
    """
    model = None
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    simd = None
    try:
        from numpy._core._multiarray_umath import __cpu_features__

        simd = sorted(name for name, present in __cpu_features__.items() if present)
    except ImportError:
        pass
    return {
        "model": model or platform.processor() or None,
        "numpy_simd": simd,
        "openblas_core": _openblas_core(),
        "openblas_coretype_env": os.environ.get("OPENBLAS_CORETYPE"),
        # numpy_simd lists what the CPU has; these say what numpy was allowed to use of it.
        "numpy_enable_cpu_features_env": os.environ.get("NPY_ENABLE_CPU_FEATURES"),
        "numpy_disable_cpu_features_env": os.environ.get("NPY_DISABLE_CPU_FEATURES"),
    }


def _openblas_core() -> str | None:
    """The kernel set numpy's bundled OpenBLAS chose for this CPU (e.g. ``Haswell``)."""
    try:
        import ctypes

        import numpy as np  # noqa: F401  (loads the library whose core is asked)

        for line in Path("/proc/self/maps").read_text().splitlines():
            path = line.split()[-1]
            if "openblas" in Path(path).name and ".so" in path:
                library = ctypes.CDLL(path)
                for symbol in ("scipy_openblas_get_corename64_", "openblas_get_corename"):
                    function = getattr(library, symbol, None)
                    if function is not None:
                        function.restype = ctypes.c_char_p
                        return function().decode()
    except (OSError, AttributeError, ValueError):
        pass
    return None


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")


@dataclass
class RunOutcome:
    """What a finished (or stopped) run produced."""

    run_dir: Path
    status: str
    summary: list[dict[str, Any]]
    ran: int
    skipped: int
    stopped_by: str | None = None


class RunFolder:
    """One run's folder: resolved config, metadata with status and heartbeat, records."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)

    @property
    def meta_path(self) -> Path:
        return self.path / "meta.json"

    def read_meta(self) -> dict[str, Any]:
        try:
            return json.loads(self.meta_path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return {}

    def update_meta(self, **fields: Any) -> None:
        meta = self.read_meta()
        meta.update(fields)
        write_json(self.meta_path, meta)

    def create(self, loaded: LoadedExperiment, argv: list[str]) -> None:
        """Make a new folder with the resolved config and metadata; never overwrite one."""
        if self.path.exists() and not self.path.is_dir():
            raise RunError(f"{self.path} is a file, not a run folder; choose another --out")
        if self.path.is_dir() and any(self.path.iterdir()):
            raise RunError(
                f"{self.path} is a run folder that is not empty; use --resume {self.path} to continue it, "
                "or choose another --out"
            )
        # Built in a hidden sibling and renamed into place: the run folder exists only whole.
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            staging = Path(
                tempfile.mkdtemp(prefix=f".{self.path.name}.creating-", dir=self.path.parent)
            )
            (staging / "terrains").mkdir()
            (staging / "scoops").mkdir()
        except OSError as exc:
            raise RunError(f"cannot create the run folder {self.path}: {exc.strerror}") from None
        experiment = loaded.experiment
        _write_config(staging, loaded)
        write_json(
            staging / "meta.json",
            {
                "name": experiment.name,
                "seed": experiment.seed,
                "config_source": str(loaded.source) if loaded.source else None,
                "config_sha256": config_fingerprint(loaded),
                "code": code_version(),
                "versions": _versions(),
                "host": {
                    "hostname": socket.gethostname(),
                    "platform": platform.platform(),
                    "cpus": os.cpu_count(),
                    "cpu": _cpu(),
                },
                "argv": argv,
                "started_at": _now(),
                "finished_at": None,
                "heartbeat_at": _now(),
                "status": "running",
                "expected_scoops": _expected_scoops(experiment),
                "resumes": [],
            },
        )
        try:
            if self.path.is_dir():
                self.path.rmdir()  # the empty folder the user named
            os.replace(staging, self.path)
        except OSError as exc:
            shutil.rmtree(staging, ignore_errors=True)
            raise RunError(f"cannot create the run folder {self.path}: {exc.strerror}") from None

    def check_resume(
        self, loaded: LoadedExperiment, force: bool, argv: list[str] | None = None
    ) -> None:
        """Refuse to resume with a different config or code unless ``force`` (recorded).

        A forced resume with a different config makes it the folder's: the config (and terrain
        presets) the folder held until then are kept in ``before-resume-N/``, and ``config.yaml``,
        ``terrains/``, the config's fingerprint and the expected scoop count become the new
        config's, so that the folder describes every scoop it holds. Each resume is listed in
        meta.json's ``resumes`` with its command line.
        """
        meta = self.read_meta()
        if not meta:
            raise RunError(f"{self.path} is not a run folder (no readable meta.json)")
        problems = []
        config_changed = meta.get("config_sha256") != config_fingerprint(loaded)
        if config_changed:
            problems.append(
                "the config (or a terrain preset) differs from the one the run started with"
            )
        saved_commit = (meta.get("code") or {}).get("git_commit")
        now_commit = code_version().get("git_commit")
        if saved_commit and now_commit and saved_commit != now_commit:
            problems.append(f"the code differs (run: {saved_commit[:10]}, now: {now_commit[:10]})")
        for stale in self.path.glob("**/.*.tmp"):  # partial writes of a killed run
            stale.unlink(missing_ok=True)
        if problems and not force:
            raise RunError(
                "cannot resume: "
                + "; ".join(problems)
                + ". Use --force to resume anyway (it is recorded)."
            )
        resume: dict[str, Any] = {
            "at": _now(),
            "forced": bool(problems),
            "reasons": problems,
            "argv": argv,
        }
        changes: dict[str, Any] = {}
        if config_changed:
            kept = self._keep_config_before_resume()
            _write_config(self.path, loaded)
            resume.update(config_before=kept.name, config_sha256_before=meta.get("config_sha256"))
            changes = {
                "config_sha256": config_fingerprint(loaded),
                "expected_scoops": _expected_scoops(loaded.experiment),
            }
        self.update_meta(
            status="running",
            heartbeat_at=_now(),
            resumes=[*meta.get("resumes", []), resume],
            **changes,
        )

    def _keep_config_before_resume(self) -> Path:
        """Copy ``config.yaml`` and ``terrains/`` into a new ``before-resume-N/`` (the first N
        free, so that no earlier copy is overwritten), made whole in a hidden sibling first.

        Returns:
            The new folder.
        """
        staging = Path(tempfile.mkdtemp(prefix=".before-resume-", dir=self.path))
        for name in ("config.yaml", "terrains"):
            source = self.path / name
            if source.is_dir():
                shutil.copytree(source, staging / name)
            elif source.is_file():
                shutil.copy2(source, staging / name)
        n = 1
        while (self.path / f"before-resume-{n}").exists():
            n += 1
        kept = self.path / f"before-resume-{n}"
        os.replace(staging, kept)
        for stale in (self.path / "terrains").glob("*.yaml"):  # the new config writes its own
            stale.unlink()
        return kept


def _write_config(folder: Path, loaded: LoadedExperiment) -> None:
    """Write the resolved experiment to ``folder/config.yaml`` and each terrain preset it uses
    to ``folder/terrains/NAME.yaml``, each file atomically."""
    atomic_write_text(
        folder / "config.yaml",
        yaml.safe_dump(loaded.experiment.model_dump(mode="json"), sort_keys=False),
    )
    (folder / "terrains").mkdir(exist_ok=True)
    for name, terrain in loaded.terrains.items():
        atomic_write_text(
            folder / "terrains" / f"{name}.yaml",
            yaml.safe_dump(terrain.model_dump(mode="json"), sort_keys=False),
        )


def _expected_scoops(experiment: Experiment) -> int:
    """How many scoops the experiment's conditions ask for in all."""
    return sum(c.trials or experiment.trials for c in experiment.conditions)


def run_experiment(
    loaded: LoadedExperiment,
    run_dir: Path,
    workers: int = 1,
    resume: bool = False,
    force: bool = False,
    cache_dir: Path | None = None,
    progress: Any = None,
    argv: list[str] | None = None,
    backend_factory: BackendFactory = make_backend,
    executor: str = "local",
    address: str | None = None,
    only: list[str] | None = None,
) -> RunOutcome:
    """Carry out every scoop of an experiment into ``run_dir``.

    Args:
        loaded: the validated experiment.
        run_dir: the run folder (created; or continued with ``resume``).
        workers: parallel processes (1 = in this process).
        resume: keep the scoops already recorded whole and run only the rest.
        force: resume even if the config or code differs (recorded in meta.json).
        cache_dir: where settled beds are cached.
        progress: an object with ``start(tasks)``, ``advance(record)`` and ``stop()``, or None.
        argv: the command line, for meta.json.
        backend_factory: builds backends (tests pass a fake; workers always use the real one).
        executor: ``local`` (this process or ``workers`` processes) or ``ray`` (Ray tasks on the
            cluster at ``address``, or on a local Ray instance with ``workers`` CPUs).
        address: the Ray cluster address.
        only: run only the scoops of the conditions matching these patterns (``--only`` on a
            resume). The conditions keep their places in the folder's experiment, so their
            records keep their ``condition_index``.

    Returns:
        The outcome with the per-condition summary.

    Raises:
        RunError: the folder exists (without ``resume``) or does not match (with it).
        KeyboardInterrupt: after marking the run ``interrupted`` (records so far are kept).
    """
    folder = RunFolder(run_dir)
    if resume:
        folder.check_resume(loaded, force, argv or sys.argv)
    else:
        folder.create(loaded, argv or sys.argv)
    cache_dir = cache_dir or default_cache_dir()
    tasks = scoop_tasks(loaded.experiment)
    if only:
        tasks = [t for t in tasks if condition_matches(t.condition, only)]
    todo = [t for t in tasks if read_record(scoop_paths(run_dir, t.condition, t.trial)[0]) is None]
    skipped = len(tasks) - len(todo)
    if progress is not None:
        wanted = {(t.condition, t.trial) for t in tasks}
        done = [r for r in load_records(run_dir) if (r.condition, r.trial) in wanted]
        progress.start(tasks, skipped_records=done)
    ran = 0
    status = "failed"
    stopped_by: str | None = None
    try:
        for record, csv_bytes in _results(
            loaded,
            todo,
            workers,
            cache_dir,
            loaded.experiment.name,
            backend_factory,
            executor,
            address,
        ):
            write_scoop(run_dir, record, csv_bytes)
            ran += 1
            folder.update_meta(heartbeat_at=_now())
            if progress is not None:
                progress.advance(record)
            if (record.failure_reason or "").startswith(ConnectionLostError.__name__):
                stopped_by = record.failure_reason
                break
        status = "failed" if stopped_by else "completed"
    except KeyboardInterrupt:
        status = "interrupted"
        raise
    finally:
        summary = summarise(load_records(run_dir))
        write_summary(run_dir, summary)
        folder.update_meta(
            status=status, finished_at=_now(), heartbeat_at=_now(), stopped_by=stopped_by
        )
        if progress is not None:
            progress.stop()
    return RunOutcome(
        run_dir=run_dir,
        status=status,
        summary=summary,
        ran=ran,
        skipped=skipped,
        stopped_by=stopped_by,
    )


def default_cache_dir() -> Path:
    """Settled-bed cache: ``$EXCAVATE_CACHE_DIR`` or ``~/.cache/excavate``."""
    return Path(os.environ.get("EXCAVATE_CACHE_DIR", "~/.cache/excavate")).expanduser()
