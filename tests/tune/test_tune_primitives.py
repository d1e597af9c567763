"""Primitive search on the fake bed: every trial recorded, resuming runs exactly the missing ones
and repeats none, P-stop-bound violations are infeasible, the best point becomes a fragment."""

import json

import pytest
from fakes import factory
from tune_helpers import experiment
from typer.testing import CliRunner

from excavate.cli import app
from excavate.config.loader import load_experiment
from excavate.records import load_records
from excavate.tune.common import TrialRunner, TuneError, condition_for_terrain
from excavate.tune.primitives import SearchSettings, search_space, tune_primitives

# Twist beyond 0.4 rad latches a P-stop on the fake bed (its roll excursion).
FACTORY = factory(slate={"pstop_roll_rad": 0.4})


def _search(tmp_path, budget, resume=False, study="study", **settings):
    loaded = experiment()
    condition = condition_for_terrain(loaded, "slate", None)
    runner = TrialRunner(backend_factory=FACTORY, cache_dir=tmp_path)
    return tune_primitives(
        loaded,
        condition,
        tmp_path / study,
        SearchSettings(budget=budget, trials_per_point=2, seed=3, **settings),
        runner,
        resume=resume,
    )


def _points(rows):
    return [tuple(r[d.name] for d in search_space()) for r in rows]


def test_a_search_records_every_trial_and_resumes_without_repeating(tmp_path):
    first = _search(tmp_path, budget=4)
    assert first.ran == 4 and [r["number"] for r in first.rows] == [0, 1, 2, 3]
    study = tmp_path / "study"
    for r in first.rows:
        records = load_records(study / r["run_dir"])
        assert len(records) == 2 and records[0].primitives["dive_curve"] == pytest.approx(
            r["dive_curve"]
        )
    assert (study / "study.db").is_file() and (study / "search.png").stat().st_size > 0

    second = _search(tmp_path, budget=6, resume=True)
    assert second.ran == 2 and len(second.rows) == 6
    assert _points(second.rows)[:4] == _points(first.rows)
    assert len(set(_points(second.rows))) == 6
    assert len(list((study / "trials").iterdir())) == 6

    third = _search(tmp_path, budget=6, resume=True)
    assert third.ran == 0 and len(third.rows) == 6


def test_pstop_rate_over_the_bound_is_infeasible_and_the_best_is_feasible(tmp_path):
    result = _search(tmp_path, budget=6)
    assert all(r["feasible"] == (r["pstop_rate"] <= 0.25) for r in result.rows)
    infeasible = [r for r in result.rows if not r["feasible"]]
    # Only a roll beyond 0.4 rad P-stops, which takes a twist amplitude near or above it (the
    # rotational admittance passes at most about the planned amplitude).
    assert infeasible and all(r["twist_amplitude_rad"] > 0.35 for r in infeasible)
    feasible = [r for r in result.rows if r["feasible"]]
    assert result.best == max(feasible, key=lambda r: r["volume_cm3"])
    fragment = tmp_path / "study" / "primitives.yaml"
    assert result.fragment == fragment
    (tmp_path / "exp.yaml").write_text(f"include: [{fragment}]\nname: best\n")
    prims = load_experiment(tmp_path / "exp.yaml").experiment.conditions[0].primitives
    assert prims.swivel_amplitude_rad == pytest.approx(result.best["swivel_amplitude_rad"])
    csv_rows = (tmp_path / "study" / "trials.csv").read_text().splitlines()
    assert len(csv_rows) == 1 + 6


def test_an_existing_study_needs_resume_and_the_same_settings(tmp_path):
    _search(tmp_path, budget=1)
    with pytest.raises(TuneError, match="--resume"):
        _search(tmp_path, budget=2)
    with pytest.raises(TuneError, match="max_pstop_rate"):
        _search(tmp_path, budget=2, resume=True, max_pstop_rate=0.5)


def test_an_interrupted_trial_is_requeued_on_resume(tmp_path):
    import optuna

    _search(tmp_path, budget=1)
    storage = f"sqlite:///{(tmp_path / 'study' / 'study.db').resolve()}"
    study = optuna.load_study(study_name="primitives", storage=storage)
    dead = study.ask(
        {d.name: optuna.distributions.FloatDistribution(d.low, d.high) for d in search_space()}
    )
    result = _search(tmp_path, budget=2, resume=True)
    assert result.requeued == 1 and result.ran == 1
    assert _points(result.rows)[1] == tuple(dead.params[d.name] for d in search_space())


def test_space_bounds_narrow_the_search_and_are_checked():
    dims = {d.name: d for d in search_space({"swivel_frequency_hz": (0.25, 2.0)})}
    assert (dims["swivel_frequency_hz"].low, dims["swivel_frequency_hz"].high) == (0.25, 2.0)
    assert dims["twist_frequency_hz"].low > 0.0 and dims["dive_curve"].high == 1.0
    with pytest.raises(TuneError, match="field's limits"):
        search_space({"dive_curve": (0.0, 2.0)})
    with pytest.raises(TuneError, match="unknown"):
        search_space({"dig_speed": (0.0, 1.0)})


@pytest.mark.parametrize(
    "args, message",
    [
        (["--terrain", "lava", "--budget", "2"], "unknown terrain"),
        (["--terrain", "slate", "--budget", "2", "--space", "dive_curve=a:b"], "NAME=LOW:HIGH"),
        (["--terrain", "slate", "--budget", "2", "--condition", "nope"], "no condition"),
        (["--terrain", "slate", "--budget", "0"], "budget"),
    ],
)
def test_cli_bad_input_exits_2(tmp_path, short_raw, args, message):
    (tmp_path / "exp.yaml").write_text(json.dumps({"name": "t", "terrain": {"preset": "slate"}}))
    result = CliRunner().invoke(
        app,
        [
            "tune",
            "primitives",
            str(tmp_path / "exp.yaml"),
            "--study-dir",
            str(tmp_path / "s"),
            *args,
        ],
    )
    assert result.exit_code == 2 and message in result.output and "Traceback" not in result.output


def test_cli_gains_on_a_missing_file_exits_2(tmp_path):
    result = CliRunner().invoke(app, ["tune", "gains", str(tmp_path / "none.yaml")])
    assert result.exit_code == 2 and "no such file" in result.output


@pytest.mark.parametrize("command", ["gains", "primitives"])
def test_tuning_on_a_real_arm_needs_yes(tmp_path, command):
    (tmp_path / "arm.yaml").write_text(
        json.dumps({"name": "arm", "backend": {"type": "ur5e", "host": "127.0.99.1"}})
    )
    extra = ["--terrain", "pebbles", "--budget", "1"] if command == "primitives" else []
    result = CliRunner().invoke(app, ["tune", command, str(tmp_path / "arm.yaml"), *extra])
    assert result.exit_code == 2 and "--yes" in result.output
