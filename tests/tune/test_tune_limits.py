"""``tune limits``: the paper's RAIC values from 60 N / 10 Nm, a fragment that ``include:`` loads,
and the command line's answers to bad input."""

import numpy as np
import pytest
from typer.testing import CliRunner

from excavate.cli import app
from excavate.config.loader import load_experiment
from excavate.control.raic import RAICParams
from excavate.tune.common import TuneError
from excavate.tune.limits import raic_section

cli = CliRunner()


def test_the_paper_values_for_60_n_and_10_nm():
    s = raic_section(60.0, 10.0)
    assert (s["cutoff_force_n"], s["cutoff_torque_nm"]) == (15.0, 2.5)
    assert s["scale_force_per_n"] == pytest.approx(1 / 30) and s["scale_torque_per_nm"] == 0.2
    assert (s["feedback_cutoff_force_n"], s["feedback_cutoff_torque_nm"]) == (0.0, 0.0)
    assert s["feedback_scale_force_per_n"] == pytest.approx(1 / 15)
    assert s["feedback_scale_torque_per_nm"] == 0.4


def test_cli_writes_a_fragment_that_include_loads(tmp_path):
    result = cli.invoke(
        app,
        [
            "tune",
            "limits",
            "--f-max-n",
            "60",
            "--t-max-nm",
            "10",
            "--fragment",
            str(tmp_path / "raic.yaml"),
        ],
    )
    assert result.exit_code == 0, result.output
    assert "25% of max" in result.output and "15" in result.output
    (tmp_path / "exp.yaml").write_text(
        "include: [raic.yaml]\nname: uses_raic\nconditions: [{name: raic}]\n"
    )
    c = load_experiment(tmp_path / "exp.yaml").experiment.conditions[0]
    assert c.controller.type == "raic" and (c.limits.force_n, c.limits.torque_nm) == (60, 10)
    p = RAICParams.from_config(c.controller)
    expected = RAICParams.from_limits(60.0, 10.0)
    for a, b in zip(
        (p.cutoff, p.scale, p.feedback_cutoff, p.feedback_scale),
        (expected.cutoff, expected.scale, expected.feedback_cutoff, expected.feedback_scale),
        strict=True,
    ):
        np.testing.assert_allclose(a, b, rtol=1e-9)


def test_gains_and_raic_fragments_combine(tmp_path):
    (tmp_path / "gains.yaml").write_text(
        "controller: {type: impedance, stiffness_linear_n_m: 900, damping_linear_ns_m: 40}\n"
    )
    assert (
        cli.invoke(
            app, ["tune", "limits", "--f-max-n", "80", "--fragment", str(tmp_path / "raic.yaml")]
        ).exit_code
        == 0
    )
    (tmp_path / "exp.yaml").write_text(
        "include: [gains.yaml, raic.yaml]\nname: both\n"
        "conditions: [{name: imp, controller: {type: impedance}}, {name: raic}]\n"
    )
    imp, raic = load_experiment(tmp_path / "exp.yaml").experiment.conditions
    assert imp.controller.type == "impedance" and imp.controller.stiffness_linear_n_m == 900
    assert raic.controller.type == "raic" and raic.controller.damping_linear_ns_m == 40
    assert raic.controller.cutoff_force_n == 20.0 and raic.controller.t_max_nm == 10.0


@pytest.mark.parametrize(
    "args, message",
    [
        (["--f-max-n", "-5"], "must be positive"),
        (["--f-max-n", "5000"], "invalid RAIC"),
        (["--from-hardware"], "needs --host"),
        (["--from-hardware", "--host", "127.0.99.1"], "--yes"),
        (["--from-hardware", "--host", "h", "--yes", "--f-max-n", "60"], "not both"),
    ],
)
def test_bad_input_exits_2_with_a_message(tmp_path, args, message):
    result = cli.invoke(app, ["tune", "limits", "--fragment", str(tmp_path / "r.yaml"), *args])
    assert result.exit_code == 2 and message in result.output
    assert "Traceback" not in result.output and not (tmp_path / "r.yaml").exists()


def test_an_existing_fragment_is_kept_unless_forced(tmp_path):
    target = tmp_path / "raic.yaml"
    target.write_text("mine\n")
    result = cli.invoke(app, ["tune", "limits", "--fragment", str(target)])
    assert result.exit_code == 2 and "--force" in result.output and target.read_text() == "mine\n"
    assert cli.invoke(app, ["tune", "limits", "--fragment", str(target), "--force"]).exit_code == 0
    assert "cutoff_force_n: 15.0" in target.read_text()


def test_non_finite_limits_are_refused():
    with pytest.raises(TuneError):
        raic_section(float("nan"), 10.0)
