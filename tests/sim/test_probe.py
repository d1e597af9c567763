"""The stiff-push probe (``excavate.backends.sim.probe``) on a small bed."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError

from excavate.backends.base import Observation
from excavate.backends.sim.probe import (
    NO_PSTOP,
    PAPER_SCOOP,
    _creep_swings,
    _parser,
    _pushes,
    _scaled,
    _scaled_primitives,
    backend_settings,
    creep_push,
    load_by_depth,
    main,
    penetrate_and_hold,
    probe_scoop,
    stiff_push,
)
from excavate.config.experiment import (
    PAPER_BEST_PRIMITIVES,
    PrimitivesConfig,
    PStopLimits,
    ScoopConfig,
)
from excavate.config.sim import SimBackendConfig
from excavate.protective_stop import ProtectiveStop
from excavate.trajectory import plan_scoop

SHORT = ScoopConfig(
    start_points_m=[(0.42, 0.0)], depth_m=0.03, drag_length_m=0.03, attack_angle_rad=5 * math.pi / 6
)


def test_a_push_reads_the_loads_of_both_phases(make_backend):
    backend = make_backend(
        "gravel", NO_PSTOP, servo_lookahead_s=None, joint_stiffness_nm_per_rad=None
    )
    result = stiff_push(backend, trial=0, plan=PrimitivesConfig(), scoop=SHORT)
    assert result.grains == backend.grain_count > 0
    assert result.penetrate_median_n is not None and result.drag_median_n is not None
    # Pushing 3 cm into blocks loads the blade; it is no free-air reading.
    assert result.drag_median_n > 5.0
    assert result.penetrate_peak_n >= result.penetrate_median_n
    # The stiff push takes the tip down to the plan's 3 cm, bin by bin.
    depths = [depth for depth, _ in result.penetrate_by_depth_n]
    assert depths == pytest.approx([0.01, 0.02, 0.03])
    assert result.simulated_s > 0.6  # penetrate 0.035 m at 0.04 m/s, then 0.03 m at 0.05 m/s


def test_a_scaled_push_covers_the_same_path_at_the_scaled_speeds():
    half = _scaled(SHORT, 0.5)
    assert half.penetrate_speed_m_s == pytest.approx(SHORT.penetrate_speed_m_s / 2)
    assert half.drag_speed_m_s == pytest.approx(SHORT.drag_speed_m_s / 2)
    full_plan, half_plan = (
        plan_scoop(scoop, PrimitivesConfig(), scoop.start_points_m[0]).phase_start_s
        for scoop in (SHORT, half)
    )
    for phase, following in (("penetrate", "drag"), ("drag", "scoop")):
        full_s = full_plan[following] - full_plan[phase]
        assert half_plan[following] - half_plan[phase] == pytest.approx(2 * full_s, rel=1e-6)
    with pytest.raises(ValidationError):
        _scaled(SHORT, 10.0)  # 0.4 m/s: above the config's 0.25 m/s


def test_pds_and_the_primitives_are_pushed_at_every_speed():
    assert _pushes(pds_only=True, scales=[1.0, 0.25]) == [(False, 1.0), (False, 0.25)]
    assert _pushes(pds_only=False, scales=[1.0, 0.5]) == [
        (False, 1.0),
        (False, 0.5),
        (True, 1.0),
        (True, 0.5),
    ]


def test_a_scaled_primitives_push_takes_the_same_poses_at_the_same_places_later():
    plan = PAPER_BEST_PRIMITIVES
    full = plan_scoop(SHORT, plan, SHORT.start_points_m[0])
    half = plan_scoop(_scaled(SHORT, 0.5), _scaled_primitives(plan, 0.5), SHORT.start_points_m[0])
    assert _scaled_primitives(plan, 0.5).swivel_frequency_hz == pytest.approx(0.25)
    # Through the penetration and the drag (the phases a push covers), sample i of the
    # full-speed plan is sample 2i of the half-speed one: the same pose.
    n = int(round(full.phase_start_s["scoop"] / 0.002))
    assert half.phase_start_s["scoop"] == pytest.approx(2 * full.phase_start_s["scoop"])
    for i in (n // 3, n // 2, n):
        np.testing.assert_allclose(half.poses[2 * i], full.poses[i], atol=1e-9)
    np.testing.assert_allclose(half.rpy_rad[: 2 * n + 1 : 2], full.rpy_rad[: n + 1], atol=1e-9)


def test_a_hold_reads_the_load_at_the_stop_and_in_each_window_it_covers(make_backend):
    backend = make_backend(
        "gravel", NO_PSTOP, servo_lookahead_s=None, joint_stiffness_nm_per_rad=None
    )
    hold = penetrate_and_hold(backend, trial=0, hold_s=0.5, scoop=SHORT)
    assert hold.stop_n > 5.0  # 3 cm into blocks
    assert [(a, b) for a, b, _ in hold.held_n] == [(0.0, 0.1), (0.1, 0.5)]
    assert all(n >= 0.0 for _, _, n in hold.held_n)
    # Rigid joints: the held tip stays within a few mm of where it stopped (the joint motors give
    # about 1 mm under 100 N), so what the hold shows is the bed's load, not the arm's.
    assert hold.tip_drift_mm < 3.0


def test_the_penetration_load_is_binned_by_the_tips_depth():
    depths = np.array([-0.004, 0.0, 0.002, 0.008, 0.010, 0.013, 0.019, 0.0345, 0.07])
    forces = np.array([50.0, 60.0, 1.0, 2.0, 9.0, 10.0, 20.0, 40.0, 70.0])
    # At or above the surface is left out; (0, 1] cm: 1, 2, 9 N (median 2, not the mean 4);
    # (1, 2] cm: 10, 20 N; (3, 4] cm: 40 N; 7 cm exactly stays in (6, 7] cm.
    assert load_by_depth(forces, depths) == (
        (0.01, 2.0),
        (0.02, 15.0),
        (0.04, 40.0),
        (0.07, 70.0),
    )


class _WallBed:
    """A stand-in for the ``SimBackend`` methods that ``creep_push`` uses (``prepare_scoop``,
    ``command``, ``read``, ``raw_wrench``, ``surface_z_m``): the tip moves exactly as commanded,
    and below ``wall_depth_m`` the bed pushes it back up with a spring of ``stiffness_n_per_m``.
    The sensor reads ``sensor_gain`` times that raw wrench (1: the same)."""

    surface_z_m = 0.0

    def __init__(
        self, wall_depth_m: float, stiffness_n_per_m: float, sensor_gain: float = 1.0
    ) -> None:
        self.wall_depth_m, self.stiffness = wall_depth_m, stiffness_n_per_m
        self.sensor_gain = sensor_gain
        self.pose = np.eye(4)
        self.commanded: list[np.ndarray] = []

    def prepare_scoop(self, setup) -> Observation:
        self.pose = setup.start_pose.copy()
        return self.read()

    def command(self, pose: np.ndarray) -> None:
        self.pose = pose.copy()
        self.commanded.append(self.pose)

    def read(self) -> Observation:
        return Observation(0.0, self.pose.copy(), self.sensor_gain * self.raw_wrench, False)

    @property
    def raw_wrench(self) -> np.ndarray:
        depth = self.surface_z_m - self.pose[2, 3]
        push_up = self.stiffness * max(0.0, depth - self.wall_depth_m)
        return np.array([0, 0, push_up, 0, 0, 0.0])


def test_a_creep_push_comes_to_rest_where_the_bed_holds_the_push():
    bed = _WallBed(wall_depth_m=0.01, stiffness_n_per_m=5000.0)
    creep = creep_push(bed, trial=0, force_n=20.0, duration_s=2.0, scoop=SHORT)
    # The push along the line (60 degrees down) is held when the wall's push up, resolved on the
    # line, equals it: 5000 N/m x overlap x sin 60 = 20 N.
    overlap_m = 20.0 / (5000.0 * math.sin(math.pi / 3))
    assert creep.depth_m == pytest.approx(0.01 + overlap_m, rel=1e-3)
    assert creep.load_n == pytest.approx(20.0, rel=1e-3)
    assert abs(creep.speed_mm_s) < 0.01
    assert not creep.reached_line_end
    # Twice the push goes twice as far into the wall.
    harder = creep_push(bed, trial=0, force_n=40.0, duration_s=2.0, scoop=SHORT)
    assert harder.depth_m == pytest.approx(0.01 + 2 * overlap_m, rel=1e-3)


def test_a_swinging_creep_push_turns_the_blade_about_its_tip_as_the_swivel_does():
    swivel = PAPER_BEST_PRIMITIVES  # 3 pi/16 at 0.5 Hz
    straight_bed, swinging_bed = (_WallBed(0.01, 5000.0) for _ in range(2))
    straight = creep_push(straight_bed, trial=0, force_n=20.0, duration_s=2.0, scoop=SHORT)
    swinging = creep_push(
        swinging_bed, trial=0, force_n=20.0, duration_s=2.0, scoop=SHORT, swivel=swivel
    )
    # This wall does not care how the blade is turned: the same push comes to rest as deep.
    assert swinging.depth_m == pytest.approx(straight.depth_m, rel=1e-9)
    assert swinging.norm_median_n == pytest.approx(20.0 / math.sin(math.pi / 3), rel=1e-3)
    # The commanded tip follows the straight push's exactly; only its heading swings, by eq. 2:
    # yaw = heading + A sin(2 pi f t), the start's pitch kept.
    start = plan_scoop(SHORT, PrimitivesConfig(), SHORT.start_points_m[0]).poses[0]
    for k, (a, b) in enumerate(
        zip(straight_bed.commanded, swinging_bed.commanded, strict=True), start=1
    ):
        np.testing.assert_allclose(b[:3, 3], a[:3, 3], atol=1e-12)
        yaw = swivel.swivel_amplitude_rad * math.sin(
            2 * math.pi * swivel.swivel_frequency_hz * k * 0.002
        )
        c, s = math.cos(yaw), math.sin(yaw)
        turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        np.testing.assert_allclose(b[:3, :3], turn @ start[:3, :3], atol=1e-12)
    quarter_swing = swinging_bed.commanded[249]  # t = 0.5 s: the swing at its amplitude
    heading = math.atan2(quarter_swing[1, 0], quarter_swing[0, 0])
    assert heading == pytest.approx(SHORT.heading_rad + 3 * math.pi / 16, abs=1e-9)


def test_a_creep_push_records_when_a_runs_protective_stop_would_trip_and_pushes_on():
    unwatched = creep_push(
        _WallBed(0.01, 5000.0), trial=0, force_n=20.0, duration_s=2.0, scoop=SHORT
    )
    # The wall holds the 20 N push with 23.1 N straight up (20 / sin 60): over a 15 N limit, not
    # over the paper's 60 N.
    low, paper = (
        ProtectiveStop(PStopLimits(force_n=limit), 0.0, 0.010, 0.002) for limit in (15.0, 60.0)
    )
    tripped = creep_push(
        _WallBed(0.01, 5000.0), trial=0, force_n=20.0, duration_s=2.0, scoop=SHORT, pstop=low
    )
    held = creep_push(
        _WallBed(0.01, 5000.0), trial=0, force_n=20.0, duration_s=2.0, scoop=SHORT, pstop=paper
    )
    assert unwatched.pstop_s is None and held.pstop_s is None
    assert tripped.pstop_s is not None and 0.0 < tripped.pstop_s < 1.0
    assert tripped.depth_m == pytest.approx(unwatched.depth_m, rel=1e-12)  # it only watches
    # Reset at each push: a second push on the same stop trips again, at the same time.
    again = creep_push(
        _WallBed(0.01, 5000.0), trial=0, force_n=20.0, duration_s=2.0, scoop=SHORT, pstop=low
    )
    assert again.pstop_s == tripped.pstop_s


def test_a_creep_pushs_watched_stop_reads_the_raw_load_on_the_tool_not_the_sensor():
    # The push comes to rest where the sensor reads 20 N along the line, 23.1 N in norm (20 / sin
    # 60). A sensor reading twice the raw load rests the blade under 11.5 N of raw load, one
    # reading half under 46.2 N: a stop that reads the raw load (as the run's does) trips on the
    # second only, at 15 N and at 30 N alike.
    for limit in (15.0, 30.0):
        stops = [ProtectiveStop(PStopLimits(force_n=limit), 0.0, 0.010, 0.002) for _ in range(2)]
        over, under = (
            creep_push(
                _WallBed(0.01, 5000.0, sensor_gain=gain),
                trial=0,
                force_n=20.0,
                duration_s=2.0,
                scoop=SHORT,
                pstop=stop,
            )
            for gain, stop in zip((2.0, 0.5), stops, strict=True)
        )
        assert over.norm_median_n == pytest.approx(under.norm_median_n, rel=1e-2)
        assert over.pstop_s is None
        assert under.pstop_s is not None


def test_a_creep_push_into_a_bed_that_gives_way_goes_at_the_capped_speed_to_the_plans_depth():
    bed = _WallBed(wall_depth_m=1.0, stiffness_n_per_m=5000.0)  # nothing within reach
    slow = SHORT.model_copy(update={"penetrate_speed_m_s": 0.02})
    creep = creep_push(bed, trial=0, force_n=60.0, duration_s=4.0, scoop=slow)
    assert creep.reached_line_end
    assert creep.speed_mm_s == pytest.approx(20.0, rel=1e-6)  # the scoop's speed, not the paper's
    assert creep.depth_m == pytest.approx(slow.depth_m, abs=1e-4)
    with pytest.raises(ValueError, match="under 4 control periods"):
        creep_push(bed, trial=0, force_n=60.0, duration_s=0.004, scoop=slow)


class _PlaneBed(_WallBed):
    """A stand-in bed whose only resistance is a wall across the drag: once the tip is past
    ``wall_x_m`` the wall pushes it back along -x with a spring of ``stiffness_n_per_m``."""

    def __init__(self, wall_x_m: float, stiffness_n_per_m: float) -> None:
        super().__init__(wall_depth_m=1.0, stiffness_n_per_m=stiffness_n_per_m)
        self.wall_x_m = wall_x_m

    @property
    def raw_wrench(self) -> np.ndarray:
        push_back = self.stiffness * max(0.0, self.pose[0, 3] - self.wall_x_m)
        return np.array([-push_back, 0, 0, 0, 0, 0.0])


def test_a_creep_push_along_the_drag_first_penetrates_as_planned_then_rests_against_the_wall():
    plan = plan_scoop(SHORT, PrimitivesConfig(), SHORT.start_points_m[0])
    drag = np.flatnonzero(plan.phase_index == 1)  # PHASES: penetrate, drag, scoop, lift
    start_x = plan.poses[drag[0] - 1][0, 3]
    bed = _PlaneBed(wall_x_m=start_x + 0.01, stiffness_n_per_m=5000.0)
    creep = creep_push(bed, trial=0, force_n=20.0, duration_s=2.0, scoop=SHORT, along="drag")
    # The penetration is the plan's, pose by pose, before the push begins.
    for commanded, planned in zip(bed.commanded[: drag[0]], plan.poses[: drag[0]], strict=True):
        np.testing.assert_array_equal(commanded, planned)
    # Then the blade goes level at the plan's depth, keeping the penetration's last orientation,
    # until the wall's spring holds the 20 N push: 1 cm + 20 N / 5000 N/m along the drag.
    pushed = np.array(bed.commanded[drag[0] :])
    np.testing.assert_allclose(pushed[:, 2, 3], plan.poses[drag[0] - 1][2, 3], atol=1e-5)
    np.testing.assert_allclose(
        pushed[:, :3, :3],
        np.broadcast_to(plan.poses[drag[0] - 1][:3, :3], (len(pushed), 3, 3)),
        atol=1e-12,
    )
    assert pushed[-1, 0, 3] == pytest.approx(start_x + 0.01 + 20.0 / 5000.0, abs=1e-5)
    assert creep.load_n == pytest.approx(20.0, rel=1e-3)
    assert abs(creep.speed_mm_s) < 0.01
    assert creep.depth_m == pytest.approx(SHORT.depth_m, abs=1e-5)
    assert not creep.reached_line_end


def test_a_creep_push_along_the_drag_backs_off_a_blade_the_penetration_left_loaded_past_it():
    plan = plan_scoop(SHORT, PrimitivesConfig(), SHORT.start_points_m[0])
    start_x = plan.poses[np.flatnonzero(plan.phase_index == 1)[0] - 1][0, 3]
    # The wall is 5 mm behind the drag's start: the penetrated blade meets 25 N, over the 10 N push.
    bed = _PlaneBed(wall_x_m=start_x - 0.005, stiffness_n_per_m=5000.0)
    creep = creep_push(bed, trial=0, force_n=10.0, duration_s=2.0, scoop=SHORT, along="drag")
    # It backs off until the wall holds 10 N: 2 mm into it, 3 mm behind the drag's start.
    assert bed.commanded[-1][0, 3] == pytest.approx(start_x - 0.003, abs=1e-5)
    assert creep.load_n == pytest.approx(10.0, rel=1e-3)
    assert abs(creep.speed_mm_s) < 0.01


def test_a_run_in_drives_the_blade_past_where_the_push_would_rest_and_then_never_backs_off():
    plan = plan_scoop(SHORT, PrimitivesConfig(), SHORT.start_points_m[0])
    start_x = plan.poses[np.flatnonzero(plan.phase_index == 1)[0] - 1][0, 3]
    # A wall 1 cm into the drag would hold a 20 N push 4 mm into it; the 2 cm run-in drives the
    # blade 1 cm into it (50 N), and the push, which may slow the blade but not turn it back,
    # leaves it there.
    bed = _PlaneBed(wall_x_m=start_x + 0.01, stiffness_n_per_m=5000.0)
    creep = creep_push(
        bed, trial=0, force_n=20.0, duration_s=2.0, scoop=SHORT, along="drag", run_in_m=0.02
    )
    # (to within the one step at the drag's speed that crosses the run-in's end: 0.1 mm)
    assert bed.commanded[-1][0, 3] == pytest.approx(start_x + 0.02, abs=1.1e-4)
    assert creep.load_n == pytest.approx(50.0, abs=0.6)
    assert abs(creep.speed_mm_s) < 0.01


def test_a_creep_push_along_a_drag_that_gives_way_goes_at_the_drag_speed_to_its_end():
    slow = SHORT.model_copy(update={"drag_speed_m_s": 0.02})
    creep = creep_push(
        _PlaneBed(wall_x_m=1.0, stiffness_n_per_m=5000.0),
        trial=0,
        force_n=60.0,
        duration_s=4.0,
        scoop=slow,
        along="drag",
    )
    assert creep.reached_line_end
    assert creep.speed_mm_s == pytest.approx(20.0, rel=1e-6)  # the drag's speed, not the paper's
    assert creep.depth_m == pytest.approx(slow.depth_m, abs=1e-5)


def test_a_push_then_drag_drags_from_where_the_push_rested_the_blade_at_its_depth():
    # The bed holds the penetration's 20 N push 1 cm + 4.6 mm down (as in the first creep test),
    # and nothing resists a level drag: the drag then goes at the drag's speed, at that depth.
    bed = _WallBed(wall_depth_m=0.01, stiffness_n_per_m=5000.0)
    creep = creep_push(
        bed, trial=0, force_n=20.0, duration_s=2.0, scoop=SHORT, along="penetrate_then_drag"
    )
    rested_m = 0.01 + 20.0 / (5000.0 * math.sin(math.pi / 3))
    assert creep.depth_m == pytest.approx(rested_m, rel=1e-3)
    assert creep.reached_line_end and creep.speed_mm_s == pytest.approx(50.0, rel=1e-6)
    # The drag goes the plan's drag length, level, from the rested tip (not the plan's depth).
    # The push along the penetration commands its 1000 periods (2 s), the drag the rest.
    rested, drag = bed.commanded[999][:3, 3], np.array([c[:3, 3] for c in bed.commanded[1000:]])
    # (to within the one 0.1 mm step that would reach the line's end, which ends the push)
    assert drag[-1, 0] - rested[0] == pytest.approx(SHORT.drag_length_m, abs=1.5e-4)
    np.testing.assert_allclose(drag[:, 1:], np.broadcast_to(rested[1:], (len(drag), 2)), atol=2e-6)


def test_a_drag_pressed_down_sinks_until_the_bed_pushes_up_with_the_press():
    # As above, the push along the penetration rests 1 cm + 4.6 mm down; pressed down with
    # 30 N along the drag, the blade sinks on until the floor's spring pushes up with 30 N.
    bed = _WallBed(wall_depth_m=0.01, stiffness_n_per_m=5000.0)
    creep = creep_push(
        bed,
        trial=0,
        force_n=20.0,
        duration_s=2.0,
        scoop=SHORT,
        along="penetrate_then_drag",
        press_n=30.0,
    )
    assert creep.depth_m == pytest.approx(0.01 + 30.0 / 5000.0, rel=1e-4)
    # Nothing resists the drag itself: it still goes at the drag's speed to its end.
    assert creep.reached_line_end and creep.speed_mm_s == pytest.approx(50.0, rel=1e-6)
    # Held level (no press), the same drag keeps the rested depth.
    level = creep_push(
        _WallBed(0.01, 5000.0),
        trial=0,
        force_n=20.0,
        duration_s=2.0,
        scoop=SHORT,
        along="penetrate_then_drag",
    )
    assert level.depth_m == pytest.approx(0.01 + 20.0 / (5000.0 * math.sin(math.pi / 3)), rel=1e-3)
    with pytest.raises(
        ValueError, match="presses the blade down or runs it in only along the drag"
    ):
        creep_push(bed, trial=0, force_n=20.0, duration_s=1.0, scoop=SHORT, press_n=30.0)


def test_a_creep_push_needs_a_line_of_the_plan_and_a_drag_to_push_along():
    bed = _PlaneBed(wall_x_m=1.0, stiffness_n_per_m=5000.0)
    with pytest.raises(ValueError, match="one of .*, not 'scoop'"):
        creep_push(bed, trial=0, force_n=20.0, duration_s=1.0, scoop=SHORT, along="scoop")
    no_drag = SHORT.model_copy(update={"drag_length_m": 0.0})
    with pytest.raises(ValueError, match="needs a plan with a drag"):
        creep_push(bed, trial=0, force_n=20.0, duration_s=1.0, scoop=no_drag, along="drag")


def test_in_gravel_a_harder_creep_push_goes_in_farther(make_backend):
    backend = make_backend(
        "gravel", NO_PSTOP, servo_lookahead_s=None, joint_stiffness_nm_per_rad=None
    )
    soft, hard = (
        creep_push(backend, trial=0, force_n=force, duration_s=0.6, scoop=SHORT)
        for force in (5.0, 40.0)
    )
    # In free air 5 N would take the blade 8 mm in within 0.6 s (5 N / 330 N s/m); the bed
    # holds it at the surface (about 0.1 mm), and it resists 40 N with most of it.
    assert soft.depth_m < 0.003
    assert hard.load_n > 20.0
    assert hard.depth_m > soft.depth_m + 0.005
    # The bed's load never exceeds the push by much: the blade is not driven past it.
    assert soft.load_n < 5.0 + 3.0 and hard.load_n < 40.0 + 10.0


def test_the_engine_options_set_the_backends_fields_and_leave_the_rest_at_its_defaults():
    given = backend_settings(
        _parser().parse_args(
            [
                "gravel",
                "--friction-erp",
                "1.0",
                "--solver-iterations",
                "50",
                "--warm-starting-factor",
                "0.95",
            ]
        )
    )
    # Without --arm the probe's arm is the ideal servo with rigid joints: the tip keeps to the
    # command.
    ideal = {"servo_lookahead_s": None, "joint_stiffness_nm_per_rad": None}
    assert given == {
        "friction_erp": 1.0,
        "solver_iterations": 50,
        "warm_starting_factor": 0.95,
        **ideal,
    }
    paired = backend_settings(
        _parser().parse_args(
            [
                "gravel",
                "--solver-iterations",
                "100",
                "--bed-solver-iterations",
                "50",
                "--pstop-load-time-constant-s",
                "0.2",
            ]
        )
    )
    assert paired == {
        "solver_iterations": 100,
        "bed_solver_iterations": 50,
        "pstop_load_time_constant_s": 0.2,
        **ideal,
    }
    assert backend_settings(_parser().parse_args(["gravel"])) == ideal
    off = backend_settings(
        _parser().parse_args(
            ["gravel", "--no-friction-anchors", "--scoop-wall-front-height-m", "0"]
        )
    )
    assert off == {"friction_anchors": False, "scoop_wall_front_height_m": 0.0, **ideal}
    # --arm keeps a run's servoL model and compliant joints, at the backend's settings or these.
    assert backend_settings(_parser().parse_args(["gravel", "--arm"])) == {}
    run_arm = backend_settings(
        _parser().parse_args(
            ["gravel", "--arm", "--servo-lookahead-s", "0.03", "--servo-gain", "2000"]
            + ["--approach-stop-force-n", "5"]
        )
    )
    assert run_arm == {
        "servo_lookahead_s": 0.03,
        "servo_gain": 2000.0,
        "approach_stop_force_n": 5.0,
    }
    arm = SimBackendConfig(**run_arm)
    assert arm.joint_stiffness_nm_per_rad == SimBackendConfig().joint_stiffness_nm_per_rad
    config = SimBackendConfig(**given)
    assert (config.friction_erp, config.solver_iterations, config.warm_starting_factor) == (
        1.0,
        50,
        0.95,
    )
    with pytest.raises(ValidationError, match="friction_erp"):
        SimBackendConfig(
            **backend_settings(_parser().parse_args(["gravel", "--friction-erp", "1.5"]))
        )


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--creep-swivel"], "--creep-swivel swings the creep pushes: give --creep-n too"),
        (
            ["--creep-along", "drag"],
            "--creep-along sets the creep pushes' line: give --creep-n too",
        ),
        (
            ["--creep-n", "20", "--creep-press-n", "30"],
            "--creep-press-n and --creep-run-in-m act along the drag",
        ),
        (
            ["--servo-gain", "2000"],
            "--servo-lookahead-s and --servo-gain set a run's arm: give --arm too",
        ),
    ],
)
def test_an_option_without_what_it_needs_is_refused_before_any_bed_is_poured(argv, message, capsys):
    with pytest.raises(SystemExit) as stopped:
        main(["gravel", *argv])
    assert stopped.value.code == 2
    assert message in capsys.readouterr().err


def test_the_creep_swings_are_straight_then_the_papers_swivel_at_each_frequency_asked_for():
    def parsed(*extra: str):
        return _parser().parse_args(["gravel", "--creep-n", "20", *extra]).creep_swivel

    assert _creep_swings(parsed()) == (None,)
    assert _creep_swings(parsed("--creep-swivel")) == (None, PAPER_BEST_PRIMITIVES)
    straight, slow, fast = _creep_swings(parsed("--creep-swivel", "0.25", "1"))
    assert straight is None
    assert (slow.swivel_frequency_hz, fast.swivel_frequency_hz) == (0.25, 1.0)
    for swing in (slow, fast):
        assert swing.swivel_amplitude_rad == PAPER_BEST_PRIMITIVES.swivel_amplitude_rad
    with pytest.raises(SystemExit):
        parsed("--creep-swivel", "0")


def test_the_depth_option_sets_the_plans_depth_and_refuses_one_out_of_the_configs_range(capsys):
    assert probe_scoop(_parser().parse_args(["gravel"])) == PAPER_SCOOP
    shallow = probe_scoop(_parser().parse_args(["gravel", "--depth-m", "0.03"]))
    assert shallow.depth_m == 0.03
    assert shallow.model_dump() == {**PAPER_SCOOP.model_dump(), "depth_m": 0.03}
    with pytest.raises(SystemExit) as stopped:
        main(["gravel", "--depth-m", "0.5"])
    assert stopped.value.code == 2
    assert "--depth-m: Input should be less than or equal to 0.18" in capsys.readouterr().err
