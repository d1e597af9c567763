"""Settings of the PyBullet simulator backend (``backend: {type: sim, ...}``)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from excavate.config.ur5e import SERVO_GAIN, SERVO_LOOKAHEAD_S, ServoGain, ServoLookahead

CONTROL_PERIOD_S = 0.002  # the UR5e's 500 Hz

#: Torsional stiffness of the UR5e's joint gears, base first: Harmonic Drive's catalogue K2 (between
#: its T1 and T2 torques, ratio above 50) for a size-25 gear in the three 150 Nm joints and a size-14
#: gear in the three 28 Nm wrist joints. The sizes are inferred from the joints' torque ratings;
#: Universal Robots do not publish them (docs/simulator.md).
UR5E_JOINT_STIFFNESS_NM_PER_RAD = (5.0e4, 5.0e4, 5.0e4, 6.1e3, 6.1e3, 6.1e3)
JointStiffness = Annotated[float, Field(gt=0.0, le=1.0e7)]
#: PyBullet's warmstartingFactor: the value every new PyBullet world starts with (its physics server
#: sets 0.1 over btContactSolverInfo's 0.85), at which every bed is poured.
PYBULLET_WARM_STARTING_FACTOR = 0.1


class SimBackendConfig(BaseModel):
    """The particle-bed simulator. Physics settings, not experiment settings."""

    model_config = ConfigDict(extra="forbid")

    type: Literal["sim"] = "sim"
    physics_step_s: float = Field(
        0.002,
        gt=0.0,
        le=0.002,
        description="Physics time step; the 2 ms control period must be a whole multiple of it.",
    )
    gui: bool = Field(False, description="Open the PyBullet viewer (never in tests).")
    bed_variants: int = Field(
        4,
        strict=True,
        ge=1,
        le=64,
        description="Distinct settled beds per terrain (poured from the seed, cached); trial i uses bed i mod n.",
    )
    first_bed_variant: int = Field(
        0,
        strict=True,
        ge=0,
        le=1000,
        description="Index of the first of those beds: trial i uses bed first_bed_variant + (i mod "
        "bed_variants). A confirmation on fresh seeds sets it past the calibration's beds (the "
        "patch is rounded out to bed_grid_m, so moving the start points a little keeps the beds).",
    )
    box_center_xy_m: tuple[float, float] = Field(
        (0.55, 0.0), description="Centre of the 0.9 x 0.6 m box in the world."
    )
    wrench_noise_force_n: float = Field(
        0.0, ge=0.0, le=20.0, description="Std of white noise on the force reading."
    )
    wrench_noise_torque_nm: float = Field(
        0.0, ge=0.0, le=5.0, description="Std of white noise on the torque reading."
    )
    wrench_filter_cutoff_hz: float | None = Field(
        None,
        gt=0.0,
        le=250.0,
        description="First-order low-pass on the F/T reading; null = unfiltered.",
    )
    solver_iterations: int = Field(
        20, strict=True, ge=1, le=200, description="Constraint solver iterations per step."
    )
    bed_solver_iterations: int | None = Field(
        None,
        strict=True,
        ge=1,
        le=200,
        description="Solver iterations the beds are poured (and cached) at; none: "
        "solver_iterations. Set it to scoop at more iterations on the same grains, so that a "
        "comparison of solver settings is paired bed by bed (docs/fidelity.md, session 24).",
    )
    contact_breaking_threshold_m: float = Field(
        0.002, gt=0.0, le=0.02, description="Distance at which Bullet drops a contact point."
    )
    friction_anchors: bool = Field(
        True,
        description="Bullet's friction anchors on every grain contact of a scoop (tuned engine "
        "only): a contact that sticks keeps the point where it began and its tangential drift is "
        "pulled back at friction_erp per step, the tangential history of a DEM contact. Without "
        "them the solver's residue lets a loaded bed creep, and a held blade loses its load in "
        "1-2 s (docs/simulator.md). The beds are poured without them (their cache is unchanged).",
    )
    friction_erp: float = Field(
        0.8,
        gt=0.0,
        le=1.0,
        description="Fraction of an anchored contact's tangential drift corrected per step "
        "(Bullet's frictionERP; its default 0.2).",
    )
    warm_starting_factor: float = Field(
        PYBULLET_WARM_STARTING_FACTOR,
        gt=0.0,
        le=1.0,
        description="Share of its last step's impulse that the solver starts each contact "
        "between rigid bodies from (grain on grain, grain on the box; not the scoop, a "
        "multibody): Bullet's warmstartingFactor, PyBullet's 0.1 by default (tuned engine "
        "only). Below 1 a contact under a steady load loses the rest each step and 20 "
        "iterations must rebuild it, so a loaded bed gives way to a slow blade "
        "(docs/fidelity.md, session 18). Scoops only: the beds are poured at PyBullet's 0.1, "
        "and the bed cache does not depend on it.",
    )
    engine_preset: Literal["tuned", "pybullet_defaults"] = Field(
        "tuned",
        description="tuned: solver_iterations, contact_breaking_threshold_m and the friction "
        "anchors as set here; pybullet_defaults: PyBullet's defaults (50 iterations, 2 cm, no "
        "anchors), for the bench's reference.",
    )
    static_bodies: Literal["rigid", "multibody"] = Field(
        "rigid",
        description="Box, slabs and obstacles as static rigid bodies (as the beds are poured, and "
        "cheaper grain contacts) or as fixed-base multibodies (PyBullet's createMultiBody default: "
        "a bed poured in rigid walls relaxes when restored in them, docs/performance.md).",
    )
    activation_radius_m: float | None = Field(
        0.20,
        gt=0.0,
        le=2.0,
        description="Grains farther than this from the scoop (tip or centre of mass) are frozen "
        "(static, asleep) until the scoop first comes this close; null simulates every grain. "
        "0.20 with the 0.20 m margin: stiff-push loads as with every grain simulated, "
        "1.6x faster (docs/fidelity.md).",
    )
    scoop_wall_height_m: float = Field(
        0.04,
        ge=0.02,
        le=0.1,
        description="Height of the scoop's back wall, and of its side walls at the heel. The "
        "handle stays mounted 0.04 m up the back wall, so the tool frame does not change "
        "(docs/simulator.md, the scoop).",
    )
    scoop_wall_front_height_m: float | None = Field(
        None,
        ge=0.0,
        le=0.1,
        description="Height of the scoop's side walls at the cutting edge, rising linearly to "
        "scoop_wall_height_m at the heel (a tapered wall, built as a staircase of boxes); null: "
        "rectangular walls, scoop_wall_height_m up to the cutting edge (docs/simulator.md, "
        "the scoop).",
    )
    joint_position_gain: float = Field(
        0.3,
        gt=0.0,
        le=1.0,
        description="Position gain of the joint servo (fraction of the error per step).",
    )
    joint_velocity_gain: float = Field(
        1.0, ge=0.0, le=2.0, description="Velocity gain of the joint servo."
    )
    servo_lookahead_s: ServoLookahead | None = Field(
        SERVO_LOOKAHEAD_S,
        description="The arm follows the streamed pose as the UR5e's servoL does with this "
        "lookahead_time (the ur5e backend's default): q'' = servo_gain (q_target - q - lookahead "
        "q'), a ramp trailed by the lookahead (docs/simulator.md); null: an ideal servo that "
        "reaches each command within a period.",
    )
    servo_gain: ServoGain = Field(SERVO_GAIN, description="servoL's gain in that law (1/s^2).")
    joint_stiffness_nm_per_rad: (
        tuple[
            JointStiffness,
            JointStiffness,
            JointStiffness,
            JointStiffness,
            JointStiffness,
            JointStiffness,
        ]
        | None
    ) = Field(
        UR5E_JOINT_STIFFNESS_NM_PER_RAD,
        description="Torsional stiffness of the six joints' gears, base first: the links turn "
        "past the motors by J^T W / K under the load W on the scoop (docs/simulator.md); the "
        "default is Harmonic Drive's catalogue value for the gear sizes the UR5e's torque ratings "
        "imply. null: rigid joints, as before session 8.",
    )
    joint_compliance_response_s: float = Field(
        0.02,
        gt=0.0,
        le=0.1,
        description="Time constant of the joints' deflection following the load (the arm's "
        "inertia, and the loop's stability against near-rigid grain contacts).",
    )
    pstop_debounce_s: float = Field(
        0.01,
        ge=0.0,
        le=0.2,
        description="The load must exceed a P-stop limit this long before the stop trips.",
    )
    pstop_load_time_constant_s: float = Field(
        0.02,
        ge=0.0,
        le=0.25,
        description="The P-stop reads the tool's wrench through a first-order lag of this time "
        "constant: the real safety system watches the joints' torques, which follow the load "
        "through the gears (joint_compliance_response_s). The UR5e's detection time is not "
        "published (the CB3 UR5's worst case is 250 ms; docs/simulator.md). 0 reads the wrench of "
        "the instant, whose period-to-period alternation decides a trip.",
    )
    approach_height_m: float = Field(
        0.03,
        ge=0.0,
        le=0.2,
        description="The tip is placed this far above the start pose and lowered onto it.",
    )
    approach_speed_m_s: float = Field(
        0.1, gt=0.0, le=0.5, description="Speed of that final descent."
    )
    approach_stop_force_n: float | None = Field(
        None,
        gt=0.0,
        le=60.0,
        description="If set, the descent stops early where the tool's load has reached this for "
        "3 periods, a guarded move (as UR's moveUntilContact): a grain standing above the surface "
        "at the start point is touched, not pressed into, and the scoop starts from there, its "
        "controller pulling it on towards the plan. null (the default): lower onto the start "
        "pose whatever stands there, as the ur5e backend's moveL does (docs/simulator.md).",
    )
    restore_relax_s: float = Field(
        0.2,
        ge=0.0,
        le=2.0,
        description="Physics time the restored bed relaxes (scoop above it) before the 'before' "
        "height map: a restored bed has lost its contact history and shifts ~1 mm as it regains it.",
    )
    prepare_hold_s: float = Field(
        0.1,
        ge=0.0,
        le=1.0,
        description="Physics time with the arm held at the start pose before a scoop.",
    )
    withdraw_speed_m_s: float = Field(
        0.05, gt=0.0, le=0.25, description="Vertical speed of the withdrawal."
    )
    withdraw_settle_s: float = Field(0.3, ge=0.0, le=5.0, description="Hold after the withdrawal.")
    bed_margin_m: float = Field(
        0.20,
        ge=0.02,
        le=0.5,
        description="Simulated bed beyond the planned tip path on every side, clipped to the box "
        "(0.20: the loads of a stiff push no longer change with it; at 0.10 the patch walls "
        "doubled slate's penetration load, docs/fidelity.md).",
    )
    bed_grid_m: float = Field(
        0.02,
        gt=0.0,
        le=0.2,
        description="The simulated patch is rounded outwards to this grid (shares cached beds).",
    )
    max_bed_particles: int = Field(
        4000,
        strict=True,
        ge=10,
        le=50000,
        description="Refuse to pour a bed that needs more grains than this.",
    )
    settle_max_s: float = Field(
        4.0, gt=0.0, le=30.0, description="Longest settling time when pouring a bed."
    )
    settle_speed_m_s: float = Field(
        0.01, gt=0.0, le=1.0, description="A bed has settled when no grain moves faster than this."
    )
    heightmap_cell_m: float = Field(
        0.005, ge=0.001, le=0.05, description="Grid of the overhead height map."
    )

    @model_validator(mode="after")
    def _front_no_taller_than_heel(self) -> SimBackendConfig:
        front = self.scoop_wall_front_height_m
        if front is not None and front > self.scoop_wall_height_m:
            raise ValueError(
                f"scoop_wall_front_height_m={front} is taller than the walls at the heel "
                f"(scoop_wall_height_m={self.scoop_wall_height_m}): the walls taper towards the "
                "cutting edge, not the other way"
            )
        return self

    @model_validator(mode="after")
    def _whole_steps_per_period(self) -> SimBackendConfig:
        n = CONTROL_PERIOD_S / self.physics_step_s
        if abs(n - round(n)) > 1e-9:
            raise ValueError(
                f"physics_step_s={self.physics_step_s} does not divide the 0.002 s control period "
                "into a whole number of steps"
            )
        return self

    def bed_variant(self, trial: int) -> int:
        """The settled bed that trial ``trial`` scoops.

        Args:
            trial: the trial index.

        Returns:
            ``first_bed_variant + trial mod bed_variants``.
        """
        return self.first_bed_variant + trial % self.bed_variants
