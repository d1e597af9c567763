"""Serial, --workers 2 and the Ray executor write identical records for the same seeds."""

import pytest

from excavate.config import load_experiment
from excavate.records import load_records
from excavate.runner import run_experiment

CONFIG = """
name: executors
seed: 4
trials: 3
backend: {type: kinematic}
scoop: {drag_length_m: 0.08}
conditions:
  - name: imp
  - name: raic_swivel
    controller: {type: raic}
    primitives: {swivel_amplitude_rad: pi/8, twist_amplitude_rad: pi/12}
"""


@pytest.fixture(scope="module")
def loaded(tmp_path_factory):
    p = tmp_path_factory.mktemp("exec") / "executors.yaml"
    p.write_text(CONFIG)
    return load_experiment(p)


def comparable(run_dir):
    return [r.comparable() for r in load_records(run_dir, verify_timeseries=True)]


@pytest.fixture(scope="module")
def serial(loaded, tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("serial") / "run"
    run_experiment(loaded, run_dir, workers=1)
    records = comparable(run_dir)
    assert len(records) == 6
    return records


def test_two_worker_processes_match_serial(loaded, serial, tmp_path):
    run_experiment(loaded, tmp_path / "run", workers=2)
    assert comparable(tmp_path / "run") == serial


def test_ray_executor_matches_serial(loaded, serial, tmp_path):
    pytest.importorskip("ray")
    outcome = run_experiment(loaded, tmp_path / "run", workers=2, executor="ray")
    assert outcome.status == "completed"
    assert comparable(tmp_path / "run") == serial
