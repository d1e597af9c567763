"""`excavate run` on the simulator, end to end: the same seeds give the same records, serially and
with two worker processes (each with its own PyBullet instance)."""

import pytest

from excavate.config import load_experiment
from excavate.records import load_records
from excavate.runner import run_experiment

pytestmark = pytest.mark.slow

CONFIG = """
name: sim_determinism
seed: 3
trials: 2
backend: {type: sim, bed_margin_m: 0.05, bed_variants: 1, settle_max_s: 2.5}
terrain: {preset: pebbles, overrides: {bed: {fill_height_m: 0.10}}}
scoop: {depth_m: 0.04, drag_length_m: 0.04, drag_speed_m_s: 0.08, scoop_duration_s: 0.6, lift_height_m: 0.06, lift_speed_m_s: 0.1}
conditions:
  - name: raic_swivel
    controller: {type: raic}
    primitives: {swivel_amplitude_rad: pi/8, swivel_frequency_hz: 1.0}
"""


def test_serial_and_two_workers_write_identical_records(tmp_path):
    config = tmp_path / "det.yaml"
    config.write_text(CONFIG)
    loaded = load_experiment(config)
    cache = tmp_path / "cache"
    run_experiment(loaded, tmp_path / "serial", workers=1, cache_dir=cache)
    run_experiment(loaded, tmp_path / "parallel", workers=2, cache_dir=cache)
    serial = load_records(tmp_path / "serial", verify_timeseries=True)
    parallel = load_records(tmp_path / "parallel", verify_timeseries=True)
    assert len(serial) == 2 and all(r.status == "ok" for r in serial)
    assert [r.comparable() for r in serial] == [r.comparable() for r in parallel]
    assert any(r.peak_force_n > 0 for r in serial)  # it touched the bed
