"""Gain tuning on the fake bed: stiffness stops exactly at the first penetrating value, damping
stops where the ringing falls under the threshold, the pilot picks the hardest terrain."""

import json

import pytest
from fakes import factory, quasi_static_fraction
from tune_helpers import experiment

from excavate.config.loader import load_experiment
from excavate.records import load_records
from excavate.tune.common import TrialRunner, TuneError
from excavate.tune.gains import (
    DAMPING_RATIO,
    STIFFNESS_RATIO,
    GainSettings,
    pick_terrain,
    schedule,
    tune_gains,
)

SETTINGS = GainSettings(k_start_n_m=500.0, k_factor=2.0, b_start_ns_m=5.0, b_factor=2.0)


@pytest.fixture(scope="module")
def tuned(tmp_path_factory):
    out = tmp_path_factory.mktemp("gains") / "tune"
    loaded = experiment()
    runner = TrialRunner(backend_factory=factory(), cache_dir=out.parent)
    return out, tune_gains(loaded, out, SETTINGS, runner)


def test_stiffness_rises_until_the_first_penetration_without_pstop_and_stops_there(tuned):
    out, result = tuned
    k_values = schedule(500.0, 2.0, 12, 1e5)
    expected = next(k for k in k_values if quasi_static_fraction(k) >= 0.9)  # 8000 N/m
    stiffness = [t for t in result.trials if t.stage == "stiffness"]
    assert [t.k_lin for t in stiffness] == [k for k in k_values if k <= expected]
    assert [t.passed for t in stiffness] == [False] * (len(stiffness) - 1) + [True]
    assert result.stiffness is stiffness[-1] and result.stiffness.k_lin == expected
    assert all(t.k_rot == pytest.approx(t.k_lin * 80 / 750) for t in stiffness)
    assert stiffness[-2].depth_fraction_min < 0.9 <= stiffness[-1].depth_fraction_min
    assert all(t.pstops == 0 and t.scoops == 2 for t in stiffness)


def test_damping_rises_until_the_ringing_is_below_the_threshold(tuned):
    out, result = tuned
    damping = [t for t in result.trials if t.stage == "damping"]
    assert all(t.k_lin == result.stiffness.k_lin for t in damping)
    assert [t.b_lin for t in damping] == [5.0 * 2**i for i in range(len(damping))]
    assert all(t.b_rot == pytest.approx(t.b_lin * 12 / 330) for t in damping)
    assert damping[0].reversals_max > SETTINGS.max_reversals  # the soft start rings
    assert result.damping is damping[-1] and damping[-1].reversals_max <= SETTINGS.max_reversals
    assert all(t.reversals_max > SETTINGS.max_reversals for t in damping[:-1])
    assert damping[-1].ringing_mm_max < damping[0].ringing_mm_max


def test_every_trial_is_a_run_folder_with_a_figure_and_the_evidence_is_kept(tuned):
    out, result = tuned
    for t in result.trials:
        run_dir = out / t.run_dir
        assert len(load_records(run_dir)) == 2 and (run_dir / "tuning.png").stat().st_size > 0
        assert json.loads((run_dir / "meta.json").read_text())["status"] == "completed"
    saved = json.loads((out / "tune.json").read_text())
    assert len(saved["trials"]) == len(result.trials) and saved["terrain"] == "slate"
    assert (out / "gains.png").stat().st_size > 0


def test_the_fragment_is_included_by_a_config(tuned, tmp_path, short_raw):
    out, result = tuned
    (tmp_path / "gains.yaml").write_text((out / "gains.yaml").read_text())
    (tmp_path / "exp.yaml").write_text(
        "include: [gains.yaml]\nname: uses_gains\nconditions: [{name: imp}, {name: raic, controller: {type: raic}}]\n"
    )
    loaded = load_experiment(tmp_path / "exp.yaml")
    for c in loaded.experiment.conditions:
        assert c.controller.stiffness_linear_n_m == result.stiffness.k_lin
        assert c.controller.damping_linear_ns_m == result.damping.b_lin
        assert c.controller.stiffness_rotational_nm_rad == pytest.approx(
            result.stiffness.k_lin * STIFFNESS_RATIO, rel=1e-3
        )
        assert c.controller.damping_rotational_nms_rad == pytest.approx(
            result.damping.b_lin * DAMPING_RATIO, rel=1e-3
        )


def test_the_pilot_picks_the_terrain_with_the_highest_pstop_rate(tmp_path):
    loaded = experiment(
        conditions=[
            {"name": "on_slate"},
            {"name": "on_gravel", "terrain": {"preset": "gravel"}},
            {"name": "slate_again", "controller": {"type": "raic"}},
        ]
    )
    # Gravel's fake bed trips the P-stop at 30 N: at the paper's gains it P-stops, slate does not.
    runner = TrialRunner(
        backend_factory=factory(gravel={"force_limit_n": 30.0}), cache_dir=tmp_path
    )
    condition, rows = pick_terrain(loaded, GainSettings(), tmp_path, runner)
    assert condition.name == "on_gravel"
    assert {r["terrain"]: r["pstop_rate"] for r in rows} == {"slate": 0.0, "gravel": 1.0}
    assert len(load_records(tmp_path / "pilot")) == 2 * 2  # one condition per distinct terrain
    chosen, rows = pick_terrain(loaded, GainSettings(terrain="slate"), tmp_path / "x", runner)
    assert chosen.name == "on_slate" and rows == []
    with pytest.raises(TuneError, match="not in the config"):
        pick_terrain(loaded, GainSettings(terrain="mulch"), tmp_path / "y", runner)


def test_no_passing_stiffness_is_reported_without_a_fragment(tmp_path):
    runner = TrialRunner(backend_factory=factory(), cache_dir=tmp_path)
    settings = GainSettings(k_start_n_m=100.0, k_factor=1.5, max_trials=3, scoops=1)
    result = tune_gains(experiment(), tmp_path / "t", settings, runner)
    assert result.stiffness is None and result.fragment is None and len(result.trials) == 3
    assert not (tmp_path / "t" / "gains.yaml").exists()
    with pytest.raises(TuneError, match="not empty"):
        tune_gains(experiment(), tmp_path / "t", settings, runner)


def test_a_scoop_that_reaches_depth_but_pstops_does_not_pass(tmp_path):
    # A P-stop during the drag (penetration ends at 0.81 s), after the depth was reached.
    runner = TrialRunner(backend_factory=factory(slate={"pstop_at_s": 1.1}), cache_dir=tmp_path)
    settings = GainSettings(k_start_n_m=8000.0, max_trials=1, scoops=1)
    result = tune_gains(experiment(), tmp_path / "t", settings, runner)
    trial = result.trials[0]
    assert trial.depth_fraction_min >= 0.9 and trial.pstops == 1 and not trial.passed
