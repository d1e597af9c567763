"""Run folders and records written by the runner (with the fake backend)."""

import csv
import json

import pytest
from fake_backend import FakeBackend

from excavate.config import ConfigError, load_experiment
from excavate.config.loader import select_conditions
from excavate.records import TIMESERIES_COLUMNS, load_records, read_record, scoop_paths
from excavate.runner import RunError, run_experiment, scoop_tasks, trial_seed

CONFIG = """
name: fake
seed: 7
trials: 2
conditions:
  - name: imp
  - name: raic
    controller: {type: raic}
"""


def fake_factory(wall_x_m=None):
    return lambda *args, **kwargs: FakeBackend(wall_x_m=wall_x_m)


@pytest.fixture
def loaded(tmp_path):
    p = tmp_path / "fake.yaml"
    p.write_text(CONFIG)
    return load_experiment(p)


def test_run_folder_holds_config_meta_records_and_summary(tmp_path, loaded, monkeypatch):
    monkeypatch.setenv("NPY_ENABLE_CPU_FEATURES", "X86_V3")  # a replay of an AVX2 machine's run
    monkeypatch.delenv("NPY_DISABLE_CPU_FEATURES", raising=False)
    run_dir = tmp_path / "run"
    outcome = run_experiment(loaded, run_dir, backend_factory=fake_factory(0.5), cache_dir=tmp_path)
    assert outcome.status == "completed" and outcome.ran == 4
    meta = json.loads((run_dir / "meta.json").read_text())
    assert meta["status"] == "completed" and meta["seed"] == 7 and meta["expected_scoops"] == 4
    assert {"git_commit", "excavate"} <= set(meta["code"]) and "numpy" in meta["versions"]
    # what decides a chaotic scoop's last bits on this host (docs/simulator.md, Determinism)
    cpu = meta["host"]["cpu"]
    assert {
        "model",
        "numpy_simd",
        "openblas_core",
        "openblas_coretype_env",
        "numpy_enable_cpu_features_env",
        "numpy_disable_cpu_features_env",
    } == set(cpu)
    assert (cpu["numpy_enable_cpu_features_env"], cpu["numpy_disable_cpu_features_env"]) == (
        "X86_V3",
        None,
    )
    assert cpu["numpy_simd"] is None or "SSE2" in cpu["numpy_simd"] or "ASIMD" in cpu["numpy_simd"]
    assert (run_dir / "config.yaml").is_file() and (run_dir / "terrains" / "imp.yaml").is_file()
    records = load_records(run_dir)
    assert [(r.condition, r.trial) for r in records] == [
        (c, t) for c in ("imp", "raic") for t in range(2)
    ]
    r = records[0]
    assert isinstance(r.pstop, bool) and isinstance(r.completion_pct, float)
    assert r.status == "ok" and r.seed == trial_seed(7, 0)
    assert r.pstop and r.pstop_phase in ("penetrate", "drag") and len(r.pstop_wrench) == 6
    assert set(r.phase_start_s) == {"penetrate", "drag", "scoop", "lift", "end"}
    json_path, csv_path = scoop_paths(run_dir, "imp", 0)
    with open(csv_path) as f:
        rows = list(csv.reader(f))
    assert tuple(rows[0]) == TIMESERIES_COLUMNS and len(rows) - 1 == r.samples
    summary = list(csv.DictReader(open(run_dir / "summary.csv")))
    assert [s["condition"] for s in summary] == ["imp", "raic"]
    assert float(summary[0]["pstop_rate_pct"]) == 100.0


def test_conditions_share_trial_seeds_and_start_points(loaded):
    tasks = scoop_tasks(loaded.experiment)
    by_trial = {}
    for t in tasks:
        by_trial.setdefault(t.trial, set()).add((t.seed, t.start_xy_m))
    assert all(len(v) == 1 for v in by_trial.values())


def test_existing_run_folder_is_never_overwritten(tmp_path, loaded):
    run_dir = tmp_path / "run"
    run_experiment(loaded, run_dir, backend_factory=fake_factory(), cache_dir=tmp_path)
    with pytest.raises(RunError, match="--resume"):
        run_experiment(loaded, run_dir, backend_factory=fake_factory(), cache_dir=tmp_path)


def test_resume_runs_only_missing_scoops_and_matches(tmp_path, loaded):
    full = tmp_path / "full"
    run_experiment(loaded, full, backend_factory=fake_factory(), cache_dir=tmp_path)
    partial = tmp_path / "partial"
    run_experiment(loaded, partial, backend_factory=fake_factory(), cache_dir=tmp_path)
    json_path, csv_path = scoop_paths(partial, "raic", 1)
    json_path.unlink()
    outcome = run_experiment(
        loaded, partial, resume=True, backend_factory=fake_factory(), cache_dir=tmp_path
    )
    assert outcome.ran == 1 and outcome.skipped == 3
    a, b = (
        read_record(scoop_paths(full, "raic", 1)[0]),
        read_record(scoop_paths(partial, "raic", 1)[0]),
    )
    assert a.volume_cm3 == b.volume_cm3 and a.timeseries_sha256 == b.timeseries_sha256


def test_resume_refuses_a_changed_config_unless_forced(tmp_path, loaded):
    run_dir = tmp_path / "run"
    run_experiment(loaded, run_dir, backend_factory=fake_factory(), cache_dir=tmp_path)
    p = tmp_path / "changed.yaml"
    p.write_text(CONFIG.replace("trials: 2", "trials: 3"))
    changed = load_experiment(p)
    with pytest.raises(RunError, match="config"):
        run_experiment(
            changed, run_dir, resume=True, backend_factory=fake_factory(), cache_dir=tmp_path
        )
    run_experiment(
        changed,
        run_dir,
        resume=True,
        force=True,
        backend_factory=fake_factory(),
        cache_dir=tmp_path,
    )
    meta = json.loads((run_dir / "meta.json").read_text())
    assert meta["resumes"][-1]["forced"] is True
    assert len(load_records(run_dir)) == 6


def test_a_forced_resume_with_a_changed_config_makes_it_the_folders_and_keeps_the_old_one(
    tmp_path, loaded
):
    run_dir = tmp_path / "run"
    run_experiment(loaded, run_dir, backend_factory=fake_factory(), cache_dir=tmp_path)
    first_config = (run_dir / "config.yaml").read_text()
    first_sha = json.loads((run_dir / "meta.json").read_text())["config_sha256"]
    p = tmp_path / "changed.yaml"
    p.write_text(CONFIG.replace("trials: 2", "trials: 3"))
    argv = ["excavate", "run", "--resume", str(run_dir), "--set", "trials=3", "--force"]
    run_experiment(
        load_experiment(p),
        run_dir,
        resume=True,
        force=True,
        backend_factory=fake_factory(),
        cache_dir=tmp_path,
        argv=argv,
    )
    # The folder now describes the six scoops it holds; what it held before is kept.
    meta = json.loads((run_dir / "meta.json").read_text())
    assert meta["expected_scoops"] == 6 and meta["config_sha256"] != first_sha
    assert "trials: 3" in (run_dir / "config.yaml").read_text()
    assert (run_dir / "before-resume-1" / "config.yaml").read_text() == first_config
    assert (run_dir / "before-resume-1" / "terrains" / "imp.yaml").is_file()
    resume = meta["resumes"][-1]
    assert resume["argv"] == argv and resume["config_before"] == "before-resume-1"
    assert resume["config_sha256_before"] == first_sha
    # Resuming again with the folder's own config is not a change: nothing more is kept.
    again = load_experiment(run_dir / "config.yaml")
    run_experiment(again, run_dir, resume=True, backend_factory=fake_factory(), cache_dir=tmp_path)
    meta = json.loads((run_dir / "meta.json").read_text())
    assert meta["resumes"][-1]["reasons"] == [] and "config_before" not in meta["resumes"][-1]
    assert sorted(q.name for q in run_dir.glob("before-resume-*")) == ["before-resume-1"]


def test_backend_exception_is_a_failed_record_and_the_run_goes_on(tmp_path, loaded):
    class Exploding(FakeBackend):
        def command(self, pose):
            if self.steps > 50:
                raise RuntimeError("simulator diverged: particle left the box")
            super().command(pose)

    outcome = run_experiment(
        loaded, tmp_path / "run", backend_factory=lambda *a, **k: Exploding(), cache_dir=tmp_path
    )
    records = load_records(tmp_path / "run")
    assert outcome.status == "completed" and len(records) == 4
    assert all(
        r.status == "failed" and "diverged" in r.failure_reason and "Traceback" in r.traceback
        for r in records
    )


def test_lost_connection_records_the_scoop_and_stops_the_run(tmp_path, loaded):
    from excavate.backends.base import ConnectionLostError

    class Dropping(FakeBackend):
        def command(self, pose):
            if self.steps > 30:
                raise ConnectionLostError("RTDE connection to 127.0.0.2 lost")
            super().command(pose)

    outcome = run_experiment(
        loaded, tmp_path / "run", backend_factory=lambda *a, **k: Dropping(), cache_dir=tmp_path
    )
    records = load_records(tmp_path / "run")
    assert outcome.status == "failed" and "lost" in outcome.stopped_by
    assert len(records) == 1 and records[0].status == "failed"
    assert json.loads((tmp_path / "run" / "meta.json").read_text())["status"] == "failed"


def test_a_run_split_by_condition_records_what_the_whole_run_does(tmp_path, loaded):
    """--only: each part of a split run gives the same scoops as the whole run (same seeds and
    start points per trial), so ``excavate report A B`` of the parts is the whole table."""
    whole = tmp_path / "whole"
    run_experiment(loaded, whole, backend_factory=fake_factory(0.5), cache_dir=tmp_path)
    part = tmp_path / "part"
    only_raic = select_conditions(loaded, ["ra*"])
    assert [c.name for c in only_raic.experiment.conditions] == ["raic"]
    outcome = run_experiment(only_raic, part, backend_factory=fake_factory(0.5), cache_dir=tmp_path)
    assert outcome.ran == 2
    in_part = load_records(part)
    in_whole = [r for r in load_records(whole) if r.condition == "raic"]
    assert [(r.trial, r.seed, r.start_point_m, r.pstop, r.completion_pct) for r in in_part] == [
        (r.trial, r.seed, r.start_point_m, r.pstop, r.completion_pct) for r in in_whole
    ]


def test_only_pattern_that_matches_nothing_names_the_conditions(loaded):
    with pytest.raises(ConfigError) as exc:
        select_conditions(loaded, ["imp", "*.gravel"])
    (problem,) = exc.value.problems
    assert problem.path == "--only" and "'*.gravel' matches no condition" in problem.message
    assert "imp, raic" in problem.message
