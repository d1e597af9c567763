"""kill -9 at 12 random moments of a real `excavate run` (a subprocess), then resume: every scoop
appears exactly once, each file is whole, and the records equal those of an uninterrupted run.

The run uses the kinematic backend so that 13 runs fit in CI's time; the runner, the loop, the
records and resume are the same code that runs on the simulator and the arm."""

import csv
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from excavate.records import load_records, read_record, scoop_paths

CONFIG = """
name: kill_test
seed: 11
trials: 3
backend: {type: kinematic}
scoop: {drag_length_m: 0.10}
conditions:
  - name: impedance_pds
  - name: raic_primitives
    controller: {type: raic}
    primitives: {swivel_amplitude_rad: pi/8, dive_curve: 0.5}
"""
EXPECTED = {(c, t) for c in ("impedance_pds", "raic_primitives") for t in range(3)}


def excavate(*args, timeout=120):
    return subprocess.run(
        [sys.executable, "-m", "excavate", *args], capture_output=True, text=True, timeout=timeout
    )


def records_by_key(run_dir):
    return {
        (r.condition, r.trial): r.comparable()
        for r in load_records(run_dir, verify_timeseries=True)
    }


def summary_rows(run_dir):
    with open(run_dir / "summary.csv") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    root = tmp_path_factory.mktemp("kill")
    config = root / "kill.yaml"
    config.write_text(CONFIG)
    started = time.perf_counter()
    done = excavate("run", str(config), "--out", str(root / "reference"))
    duration = time.perf_counter() - started
    assert done.returncode == 0, done.stderr
    return root, config, root / "reference", duration


def test_sigkill_at_random_points_then_resume_gives_the_uninterrupted_records(reference):
    root, config, reference_dir, duration = reference
    expected_records = records_by_key(reference_dir)
    assert set(expected_records) == EXPECTED
    rng = np.random.default_rng(2024)
    delays = rng.uniform(0.05, duration, size=12)
    for k, delay in enumerate(delays):
        run_dir = root / f"killed_{k:02d}"
        proc = subprocess.Popen(
            [sys.executable, "-m", "excavate", "run", str(config), "--out", str(run_dir)],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        time.sleep(delay)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)

        if not run_dir.exists():  # killed before the folder was complete: it never appeared
            done = excavate("run", str(config), "--out", str(run_dir))
        else:
            # Only whole files: every visible record parses and matches its CSV's hash.
            for json_path in run_dir.glob("scoops/*/trial_*.json"):
                assert read_record(json_path, verify_timeseries=True) is not None, json_path
            done = excavate("run", "--resume", str(run_dir))
        assert done.returncode == 0, (k, delay, done.stderr)

        scoop_files = sorted(p.relative_to(run_dir) for p in run_dir.glob("scoops/*/trial_*.json"))
        assert len(scoop_files) == len(EXPECTED)  # each scoop exactly once
        assert not list(run_dir.glob("**/.*.tmp"))
        assert records_by_key(run_dir) == expected_records, (k, delay)
        assert summary_rows(run_dir) == summary_rows(reference_dir)
        for c, t in EXPECTED:
            assert (
                scoop_paths(run_dir, c, t)[1].read_bytes()
                == scoop_paths(reference_dir, c, t)[1].read_bytes()
            )


def test_existing_folder_without_resume_is_refused(reference):
    root, config, reference_dir, _ = reference
    done = excavate("run", str(config), "--out", str(reference_dir))
    assert done.returncode == 2
    assert "--resume" in done.stderr and "Traceback" not in done.stderr


def test_out_pointing_at_a_file_or_read_only_folder_is_a_clear_error(reference, tmp_path):
    _, config, _, _ = reference
    a_file = tmp_path / "not_a_folder"
    a_file.write_text("x")
    done = excavate("run", str(config), "--out", str(a_file))
    assert done.returncode == 2 and "is a file" in done.stderr and "Traceback" not in done.stderr
    # A folder that cannot be made (its parent is a file; permissions would not stop root).
    done = excavate("run", str(config), "--out", str(a_file / "run"))
    assert (
        done.returncode == 2 and "cannot create" in done.stderr and "Traceback" not in done.stderr
    )


def test_sigterm_ends_the_run_as_interrupted_and_resume_completes_it(reference, tmp_path):
    """A scheduler's or ``kill``'s SIGTERM ends a run as Ctrl-C does: the records so far kept,
    ``meta.json`` says ``interrupted`` (Python's default would die without it), exit 143."""
    _, config, reference_dir, _ = reference
    run_dir = tmp_path / "terminated"
    proc = subprocess.Popen(
        [sys.executable, "-m", "excavate", "run", str(config), "--out", str(run_dir)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 60
    while not list(run_dir.glob("scoops/*/trial_*.json")) and time.monotonic() < deadline:
        time.sleep(0.01)
    os.kill(proc.pid, signal.SIGTERM)
    _, stderr = proc.communicate(timeout=30)
    assert proc.returncode == 143, stderr
    assert "interrupted" in stderr and "--resume" in stderr and "Traceback" not in stderr
    meta = json.loads((run_dir / "meta.json").read_text())
    assert meta["status"] == "interrupted" and meta["finished_at"] is not None
    kept = len(list(run_dir.glob("scoops/*/trial_*.json")))
    assert 1 <= kept < len(EXPECTED)

    done = excavate("run", "--resume", str(run_dir))
    assert done.returncode == 0, done.stderr
    assert records_by_key(run_dir) == records_by_key(reference_dir)
    assert json.loads((run_dir / "meta.json").read_text())["status"] == "completed"
