"""Config loading: shipped configs validate; every error class names the field and line, exit 2."""

import json
import math
from pathlib import Path

import pytest
from typer.testing import CliRunner

from excavate.cli import app
from excavate.config import ConfigError, load_experiment
from excavate.config.experiment import PAPER_BEST_PRIMITIVES, ScoopConfig
from excavate.config.types import parse_angle_expression

REPO = Path(__file__).resolve().parents[2]
SHIPPED = sorted(
    p
    for p in (REPO / "configs").rglob("*.yaml")
    if "terrains" not in p.parts and "reference" not in p.parts
)
runner = CliRunner()


def write(tmp_path, text, name="exp.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: str(p.relative_to(REPO)))
def test_every_shipped_config_validates(path):
    loaded = load_experiment(path)
    assert loaded.experiment.conditions
    assert set(loaded.terrains) == {c.name for c in loaded.experiment.conditions}


def test_paper_defaults():
    e = load_experiment(write(Path(__import__("tempfile").mkdtemp()), "name: x\n")).experiment
    c = e.conditions[0]
    assert c.scoop.depth_m == 0.07 and c.scoop.drag_length_m == 0.25
    assert c.scoop.attack_angle_rad == pytest.approx(5 * math.pi / 6)
    assert c.controller.stiffness_linear_n_m == 750 and c.controller.damping_linear_ns_m == 330
    assert c.limits.force_n == 60 and c.limits.torque_nm == 10


def test_the_shipped_ablation_uses_the_paper_best_primitives_the_bench_and_probe_use():
    """The bench's reference scoop and the stiff-push probe measure the ablation's primitives."""
    e = load_experiment(REPO / "configs" / "paper_ablation.yaml").experiment
    with_primitives = [c for c in e.conditions if c.primitives.swivel_amplitude_rad > 0]
    assert len(with_primitives) == 8  # {impedance, RAIC} x 4 materials
    assert all(c.primitives == PAPER_BEST_PRIMITIVES for c in with_primitives)
    assert all(c.scoop.start_points_m == ScoopConfig().start_points_m for c in e.conditions)


@pytest.mark.parametrize(
    "text,value",
    [
        ("5*pi/6", 5 * math.pi / 6),
        ("pi/16", math.pi / 16),
        ("-pi/6", -math.pi / 6),
        ("0.5", 0.5),
        ("3*(pi/16)", 3 * math.pi / 16),
    ],
)
def test_angle_expressions(text, value):
    assert parse_angle_expression(text) == pytest.approx(value)


@pytest.mark.parametrize("text", ["__import__('os')", "pi**2", "pi/0", "sin(pi)", "x"])
def test_angle_expressions_refuse_anything_else(text):
    with pytest.raises(ValueError):
        parse_angle_expression(text)


def problems_of(tmp_path, text, sets=()):
    with pytest.raises(ConfigError) as info:
        load_experiment(write(tmp_path, text), list(sets))
    return [str(p) for p in info.value.problems]


def test_out_of_range_value_names_the_condition_field_and_line(tmp_path):
    text = "name: x\nconditions:\n  - name: a\n  - name: b\n  - name: c\n    controller:\n      type: raic\n      stiffness_linear_n_m: -1\n"
    assert problems_of(tmp_path, text) == [
        "conditions[2].controller.stiffness_linear_n_m: must be > 0.0, got -1 (line 8)"
    ]


def test_a_guarded_descent_at_or_above_a_conditions_pstop_force_is_refused(tmp_path):
    text = (
        "name: x\nbackend: {type: sim, approach_stop_force_n: 30}\nconditions:\n  - name: a\n"
        "  - name: light\n    limits: {force_n: 30}\n"
    )
    assert problems_of(tmp_path, text) == [
        "backend.approach_stop_force_n: must be below the limits.force_n of condition 'light' "
        "(30.0 N), got 30.0: the descent would trip the protective stop before it stops on "
        "contact (line 2)"
    ]
    load_experiment(
        write(tmp_path, text.replace("limits: {force_n: 30}", "limits: {force_n: 31}")), []
    )


def test_negative_depth(tmp_path):
    assert problems_of(tmp_path, "name: x\nscoop:\n  depth_m: -0.05\n") == [
        "scoop.depth_m: must be > 0.0, got -0.05 (line 3)"
    ]


def test_dive_curve_outside_unit_interval(tmp_path):
    (p,) = problems_of(tmp_path, "name: x\nprimitives: {dive_curve: 1.5}\n")
    assert p.startswith("primitives.dive_curve: must be <= 1.0") and p.endswith("(line 2)")


def test_amplitude_beyond_physically_sensible(tmp_path):
    (p,) = problems_of(tmp_path, "name: x\nprimitives:\n  swivel_amplitude_rad: pi\n")
    assert p.startswith("primitives.swivel_amplitude_rad: must be <= pi/3") and "(line 3)" in p


def test_unknown_key_suggests_the_right_one(tmp_path):
    (p,) = problems_of(tmp_path, "name: x\nscoop:\n  dept_m: 0.05\n")
    assert p == "scoop.dept_m: unknown field (did you mean 'depth_m'?) (line 3)"


def test_wrong_type(tmp_path):
    (p,) = problems_of(tmp_path, "name: x\ntrials: many\n")
    assert p == "trials: must be a whole number, got 'many' (line 2)"


def test_bad_yaml_has_a_line(tmp_path):
    (p,) = problems_of(tmp_path, "name: x\nscoop: [1, 2\n")
    assert p.startswith("invalid YAML") and "line" in p


def test_every_problem_is_reported_at_once(tmp_path):
    text = "name: x\ntrials: 0\nscoop: {depth_m: 0}\nprimitives: {dive_curve: -1}\n"
    assert len(problems_of(tmp_path, text)) == 3


def test_unknown_terrain_preset(tmp_path):
    (p,) = problems_of(tmp_path, "name: x\nterrain: {preset: pebbels}\n")
    assert "unknown terrain preset 'pebbels'" in p and "did you mean 'pebbles'" in p


def test_terrain_override_validated_against_the_preset_model(tmp_path):
    (p,) = problems_of(
        tmp_path,
        "name: x\nterrain:\n  preset: pebbles\n  overrides:\n    particle: {friction: -1}\n",
    )
    assert p.startswith("terrain.overrides.particle.friction: must be >= 0.0")


def test_grid_value_error_points_at_the_grid_entry(tmp_path):
    (p,) = problems_of(tmp_path, "name: x\ngrid:\n  primitives.dive_curve:\n    - 0\n    - 2\n")
    assert p.startswith("grid.primitives.dive_curve[1]: must be <= 1.0") and p.endswith("(line 5)")


def test_set_override_is_validated_like_the_file(tmp_path):
    assert problems_of(tmp_path, "name: x\n", sets=["scoop.depth_m=-1"])[0].startswith(
        "scoop.depth_m: must be > 0.0"
    )
    e = load_experiment(
        write(tmp_path, "name: x\n"), ["scoop.depth_m=0.06", "primitives.swivel_amplitude_rad=pi/8"]
    ).experiment
    assert e.conditions[0].scoop.depth_m == 0.06
    assert e.conditions[0].primitives.swivel_amplitude_rad == pytest.approx(math.pi / 8)


def test_set_backend_type_switch_drops_sim_only_fields(tmp_path):
    e = load_experiment(
        write(tmp_path, "name: x\nbackend: {type: sim, bed_variants: 2}\n"),
        ["backend.type=ur5e", "backend.host=127.0.0.1"],
    ).experiment
    assert e.backend.type == "ur5e" and e.backend.host == "127.0.0.1"


def test_conditions_override_base_and_grid_expands(tmp_path):
    text = (
        "name: x\nprimitives: {swivel_frequency_hz: 1.0}\nconditions:\n  - name: imp\n  - name: raic\n    controller: {type: raic}\n"
        "grid:\n  primitives.swivel_amplitude_rad: [0, pi/16]\n"
    )
    e = load_experiment(write(tmp_path, text)).experiment
    assert [c.name for c in e.conditions] == [
        "imp+swivel_amplitude_rad=0",
        "imp+swivel_amplitude_rad=0.1963",
        "raic+swivel_amplitude_rad=0",
        "raic+swivel_amplitude_rad=0.1963",
    ]
    assert (
        e.conditions[3].controller.type == "raic"
        and e.conditions[3].primitives.swivel_frequency_hz == 1.0
    )
    assert e.conditions[1].grid_point == {
        "primitives.swivel_amplitude_rad": pytest.approx(math.pi / 16)
    }


def test_include_fragment_is_merged_under_the_file(tmp_path):
    write(
        tmp_path,
        "controller: {type: impedance, stiffness_linear_n_m: 900, damping_linear_ns_m: 400}\n",
        "gains.yaml",
    )
    e = load_experiment(
        write(tmp_path, "include: gains.yaml\nname: x\ncontroller: {damping_linear_ns_m: 350}\n")
    ).experiment
    assert e.conditions[0].controller.stiffness_linear_n_m == 900
    assert e.conditions[0].controller.damping_linear_ns_m == 350


def test_yaml_bomb_is_refused(tmp_path):
    bomb = "a: &a [x, x, x, x, x, x, x, x, x, x]\n"
    for i in range(1, 9):
        bomb += (
            f"{chr(97 + i)}: &{chr(97 + i)} ["
            + ", ".join(f"*{chr(96 + i)}" for _ in range(10))
            + "]\n"
        )
    (p,) = problems_of(tmp_path, bomb)
    assert "expands to more than" in p


@pytest.mark.parametrize(
    "content,needle",
    [
        (b"name: x\nscoop: {depth_m: -1}\n", "scoop.depth_m: must be > 0.0"),
        (b"\xff\xfe\x00bad", "not UTF-8"),
        (b"name: x\nscoop: [\n", "invalid YAML"),
        (b"- just\n- a list\n", "must be a mapping"),
    ],
)
def test_cli_validate_exit_2_without_traceback(tmp_path, content, needle):
    p = tmp_path / "bad.yaml"
    p.write_bytes(content)
    result = runner.invoke(app, ["validate", str(p)])
    assert result.exit_code == 2
    assert needle in result.output
    assert "Traceback" not in result.output


def test_cli_run_only_matching_nothing_is_exit_2(tmp_path):
    p = write(tmp_path, "name: x\nconditions:\n  - name: a.pebbles\n")
    result = runner.invoke(app, ["run", str(p), "--only", "*.gravel", "--out", str(tmp_path / "r")])
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert "--only: '*.gravel' matches no condition; the config has: a.pebbles" in result.output
    assert not (tmp_path / "r").exists()


def test_cli_missing_file(tmp_path):
    result = runner.invoke(app, ["validate", str(tmp_path / "nope.yaml")])
    assert result.exit_code == 2 and "no such file" in result.output


def test_cli_schema_is_json_schema_with_the_fields():
    result = runner.invoke(app, ["schema"])
    assert result.exit_code == 0
    schema = json.loads(result.output)
    assert {"scoop", "primitives", "controller", "backend", "conditions", "grid"} <= set(
        schema["properties"]
    )


def test_cli_plan_bad_config_is_exit_2(tmp_path):
    p = write(tmp_path, "name: x\nprimitives: {dive_curve: 3}\n")
    result = runner.invoke(app, ["plan", str(p), "--out", str(tmp_path / "plan.csv")])
    assert result.exit_code == 2 and "primitives.dive_curve" in result.output


def test_first_bed_variant_moves_every_trial_onto_other_beds():
    from excavate.config.sim import SimBackendConfig

    assert [SimBackendConfig().bed_variant(t) for t in range(6)] == [0, 1, 2, 3, 0, 1]
    fresh = SimBackendConfig(bed_variants=4, first_bed_variant=4)
    assert [fresh.bed_variant(t) for t in range(6)] == [4, 5, 6, 7, 4, 5]


def test_docs_configs_is_current():
    from excavate.config.reference import render

    assert (REPO / "docs" / "configs.md").read_text() == render(), (
        "regenerate: python -m excavate.config.reference > docs/configs.md"
    )
