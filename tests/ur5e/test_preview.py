"""The pre-run preview: limits on every sample, reachability, confirmation."""

from __future__ import annotations

from rich.console import Console

from excavate.backends.ur5e.preview import confirm_run, preview_experiment, print_preview

from .conftest import experiment_dict, load

SLOW = {"max_tip_speed_m_s": 0.08, "approach_speed_m_s": 0.05, "descend_speed_m_s": 0.05}


def _experiment(tmp_path, **backend):
    return load(tmp_path / "exp.yaml", experiment_dict("10.0.0.2", trials=2, **backend)).experiment


def test_a_reachable_plan_passes_and_prints(tmp_path):
    experiment = _experiment(tmp_path)
    previews = preview_experiment(experiment, experiment.backend)
    assert [p.ok for p in previews] == [True, True], [p.problems for p in previews]
    assert all(0.0 < p.max_joint_speed_rad_s < 3.14 for p in previews)
    console = Console(record=True, width=160)
    print_preview(previews, experiment.backend, console)
    text = console.export_text()
    assert "every scoop is within the limits and reachable" in text


def test_workspace_and_speed_problems_are_reported(tmp_path):
    experiment = _experiment(tmp_path, workspace_min_m=[0.05, -0.5, 0.0], **SLOW)
    (first, _) = preview_experiment(experiment, experiment.backend)
    text = " ".join(first.problems)
    assert "outside the workspace" in text  # the tip goes 20 mm below z = 0
    assert "step or speed" in text  # 0.1 m/s planned against 0.08


def test_an_identity_tcp_offset_is_flagged(tmp_path):
    # The config default [0, 0, 0.2, 0, 0, 0] puts the flange under the tip's frame.
    experiment = _experiment(tmp_path, tcp_offset_m_rad=[0, 0, 0.2, 0, 0, 0])
    previews = preview_experiment(experiment, experiment.backend)
    assert not any(p.ok for p in previews)


def test_confirmation(tmp_path):
    experiment = _experiment(tmp_path)
    quiet = Console(file=open("/dev/null", "w"))  # noqa: SIM115
    assert confirm_run(experiment, experiment.backend, True, quiet) is None
    refusal = confirm_run(experiment, experiment.backend, False, quiet, interactive=False)
    assert "--yes" in refusal
    bad = _experiment(tmp_path, **SLOW)
    assert "nothing moved" in confirm_run(bad, bad.backend, True, quiet)
