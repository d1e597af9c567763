"""`excavate run --resume DIR --only PATTERN`: finish one condition of a run folder, in place.

The conditions keep their places in the folder's experiment, so the resumed scoops carry the
same ``condition_index`` as the scoops recorded before and ``summary.csv`` keeps one row per
condition (before, a resume with ``--only`` numbered the selected conditions from 0)."""

import csv

from typer.testing import CliRunner

from excavate.cli import app
from excavate.records import load_records, scoop_paths

CONFIG = """
name: resume_only
seed: 5
trials: 2
backend: {type: kinematic}
scoop: {drag_length_m: 0.10}
conditions:
  - name: impedance_pds
  - name: raic_pds
    controller: {type: raic}
  - name: raic_primitives
    controller: {type: raic}
    primitives: {swivel_amplitude_rad: pi/8}
"""


def test_resume_with_only_keeps_each_conditions_index_and_runs_only_that_condition(tmp_path):
    config = tmp_path / "run.yaml"
    config.write_text(CONFIG)
    run_dir = tmp_path / "run"
    cli = CliRunner()
    first = cli.invoke(app, ["run", str(config), "--out", str(run_dir)])
    assert first.exit_code == 0, first.output
    whole = {(r.condition, r.trial): r.comparable() for r in load_records(run_dir)}
    # lose the second trial of the second and of the third condition
    for condition in ("raic_pds", "raic_primitives"):
        for path in scoop_paths(run_dir, condition, 1):
            path.unlink()

    resumed = cli.invoke(app, ["run", "--resume", str(run_dir), "--only", "raic_pri*"])
    assert resumed.exit_code == 0, resumed.output

    records = load_records(run_dir)
    assert {(r.condition, r.trial) for r in records} == set(whole) - {("raic_pds", 1)}
    assert {r.condition: r.condition_index for r in records} == {
        "impedance_pds": 0,
        "raic_pds": 1,
        "raic_primitives": 2,
    }
    again = next(r for r in records if (r.condition, r.trial) == ("raic_primitives", 1))
    assert again.comparable() == whole[("raic_primitives", 1)]
    with open(run_dir / "summary.csv") as f:
        rows = list(csv.DictReader(f))
    assert [(row["condition"], row["scoops"]) for row in rows] == [
        ("impedance_pds", "2"),
        ("raic_pds", "1"),
        ("raic_primitives", "2"),
    ]


def test_resume_with_an_only_pattern_that_matches_nothing_is_a_clear_error(tmp_path):
    run_dir = tmp_path / "run"  # the pattern is checked against the folder's config first
    run_dir.mkdir()
    (run_dir / "config.yaml").write_text(CONFIG)
    result = CliRunner().invoke(app, ["run", "--resume", str(run_dir), "--only", "*.gravel"])
    assert result.exit_code == 2
    assert "'*.gravel' matches no condition" in result.output
    assert "Traceback" not in result.output
