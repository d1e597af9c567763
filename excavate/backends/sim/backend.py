"""``SimBackend``: the UR5e with its scoop in a PyBullet particle bed (``docs/simulator.md``).

Every scoop starts from a fresh PyBullet world (``resetSimulation``) rebuilt in a fixed order
(arm, box, obstacles, grains from the cached settled bed), so a scoop's result depends only on its
``ScoopSetup``, never on what ran before in the process.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pybullet as p

from excavate.backends.base import (
    GUARD_CONTACT_READINGS,
    Backend,
    BackendError,
    Observation,
    ScoopSetup,
)
from excavate.backends.sim.activation import GrainActivation
from excavate.backends.sim.bed import SettledBed, grain_states, load_or_pour_bed, spawn_grains
from excavate.backends.sim.compliance import JointCompliance
from excavate.backends.sim.kinematics import (
    JOINT_SPEED_LIMIT_RAD_S,
    JOINT_TORQUE_LIMITS_NM,
    forward,
    solve_ik,
)
from excavate.backends.sim.scoop import ScoopGeometry, flange_to_tip
from excavate.backends.sim.sensing import WrenchSensor, tool_wrench
from excavate.backends.sim.servo import ServoResponse
from excavate.backends.sim.ur5e_model import ARM_JOINTS, SCOOP_JOINT, SCOOP_LINK, write_urdf
from excavate.backends.sim.volume import height_map, held_bulk_cm3, held_mask, removed_volume_cm3
from excavate.backends.sim.world import (
    GRAIN_GROUP,
    ROBOT_GROUP,
    Patch,
    anchor_friction,
    box_interior,
    build_container,
    build_obstacles,
    configure_engine,
    patch_for_region,
)
from excavate.config.experiment import PStopLimits
from excavate.config.sim import CONTROL_PERIOD_S, SimBackendConfig
from excavate.config.terrain import TerrainPreset
from excavate.protective_stop import ProtectiveStop

if TYPE_CHECKING:
    from excavate.backends.sim.contacts import GrainContact

#: IK seed for the first pose of a scoop: elbow up, wrist over the box, tool pointing down.
HOME_Q_RAD = (2.9, -1.2, 1.8, -1.5, -1.7, 1.4)
#: The arm straight up, far above the bed (``rest_drift``).
PARKED_Q_RAD = (0.0, -math.pi / 2, 0.0, -math.pi / 2, 0.0, 0.0)
ESCAPE_CHECK_PERIODS = 50
ESCAPE_MARGIN_M = 0.05
INITIAL_IK_ITERATIONS = 200


class SimBackend(Backend):
    """The PyBullet particle-bed simulator behind the :class:`Backend` interface.

    Args:
        config: engine, sensing and bed settings.
        terrain: the material (already merged with the experiment's overrides).
        limits: the loads that trip the emulated protective stop.
        surface_z_m: world height of the settled bed surface.
        cache_dir: where settled beds and the generated URDF are cached (shared by workers).

    Raises:
        ValueError: the terrain asks for something the simulator cannot model (cohesion).
    """

    def __init__(
        self,
        config: SimBackendConfig,
        terrain: TerrainPreset,
        limits: PStopLimits,
        surface_z_m: float,
        cache_dir: Path,
    ) -> None:
        if terrain.bed.cohesion_n > 0:
            raise ValueError(
                f"terrain {terrain.name!r} sets bed.cohesion_n={terrain.bed.cohesion_n}: the PyBullet "
                "backend has no cohesion model (docs/simulator.md); use friction and rolling_friction"
            )
        self.config = config
        self.terrain = terrain
        self.surface_z_m = surface_z_m
        self.cache_dir = Path(cache_dir)
        self.geometry = ScoopGeometry(
            wall_height_m=config.scoop_wall_height_m,
            wall_front_height_m=config.scoop_wall_front_height_m,
        )
        self._T_flange_tip = flange_to_tip(self.geometry)
        self._steps_per_period = int(round(CONTROL_PERIOD_S / config.physics_step_s))
        self._safety = ProtectiveStop(
            limits, config.pstop_load_time_constant_s, config.pstop_debounce_s, CONTROL_PERIOD_S
        )
        self._client: int | None = None
        self._arm = -1
        self._grains: list[int] = []
        self._bed: SettledBed | None = None
        self._activation: GrainActivation | None = None
        #: Physics steps taken since construction (all scoops, approach and withdrawal included).
        self.physics_steps = 0
        self._patch: Patch | None = None
        self._heights_before: np.ndarray | None = None
        self._sensor = WrenchSensor(0.0, 0.0, None, CONTROL_PERIOD_S, 0)
        #: The last IK solution (the next one's warm start), or the joints held.
        self._q_cmd = np.array(HOME_Q_RAD)
        self._servo = (
            ServoResponse(config.servo_gain, config.servo_lookahead_s, CONTROL_PERIOD_S)
            if config.servo_lookahead_s is not None
            else None
        )
        self._compliance = (
            JointCompliance(
                config.joint_stiffness_nm_per_rad,
                config.joint_compliance_response_s,
                CONTROL_PERIOD_S,
            )
            if config.joint_stiffness_nm_per_rad is not None
            else None
        )
        #: The joint servo's (motor side) position and velocity targets; the links are sent these
        #: plus the gears' deflection (``compliance.py``).
        self._motor_q = np.array(HOME_Q_RAD)
        self._motor_qdot = np.zeros(6)
        self._t_s = 0.0
        self._periods = 0
        self._pstop = False
        self._obs = Observation(0.0, np.eye(4), np.zeros(6), False)
        #: The last period's noise-free, unfiltered wrench on the tool (world frame, about the tip):
        #: what the P-stop checks and the gears deflect under, before the sensor's band limit.
        self.raw_wrench = np.zeros(6)
        #: Called with this backend at the end of every control period (diagnostics such as
        #: ``contacts.py``; never set in a run).
        self.period_hook: Callable[[SimBackend], None] | None = None

    # ------------------------------------------------------------------ lifecycle

    def connect(self) -> None:
        """Open PyBullet (DIRECT, or GUI if configured) and build the arm, scoop and empty box."""
        if self._client is not None:
            return
        self._client = p.connect(p.GUI if self.config.gui else p.DIRECT)
        if self._client < 0:
            raise BackendError("PyBullet could not open a physics server")
        self._urdf = write_urdf(self.geometry, self.cache_dir)
        empty = patch_for_region(
            (0.0, 0.0, 0.0, 0.0), self.config, self.surface_z_m, self.terrain.bed.fill_height_m
        )
        self._build_world(
            Patch(
                empty.x_min, empty.x_min, empty.y_min, empty.y_min, empty.floor_z, empty.surface_z
            ),
            None,
        )

    def disconnect(self) -> None:
        """Close PyBullet. Safe to call twice."""
        if self._client is not None:
            p.disconnect(self._client)
            self._client = None

    # ------------------------------------------------------------------ world

    @property
    def grain_count(self) -> int:
        """Grains in the current scoop's bed."""
        return len(self._grains)

    @property
    def frozen_grain_count(self) -> int:
        """Grains still frozen (never approached by the scoop) in the current scoop."""
        return self._activation.frozen_count if self._activation is not None else 0

    @property
    def _cid(self) -> int:
        if self._client is None:
            raise BackendError("the simulator is not connected; call connect() first")
        return self._client

    def _build_world(self, patch: Patch, bed: SettledBed | None) -> None:
        """A fresh world in a fixed order: arm, box, obstacles, grains."""
        cid = self._cid
        p.resetSimulation(physicsClientId=cid)
        configure_engine(self.config, cid)
        self._arm = p.loadURDF(
            str(self._urdf),
            useFixedBase=True,
            flags=p.URDF_USE_INERTIA_FROM_FILE,
            physicsClientId=cid,
        )
        p.enableJointForceTorqueSensor(self._arm, SCOOP_JOINT, True, physicsClientId=cid)
        for link in range(-1, p.getNumJoints(self._arm, physicsClientId=cid)):
            p.setCollisionFilterGroupMask(self._arm, link, ROBOT_GROUP, -1, physicsClientId=cid)
        tool_friction = self.terrain.particle.tool_friction / math.sqrt(
            max(self.terrain.particle.friction, 1e-6)
        )
        p.changeDynamics(self._arm, SCOOP_LINK, lateralFriction=tool_friction, physicsClientId=cid)
        wall_friction = self.terrain.particle.wall_friction / math.sqrt(
            max(self.terrain.particle.friction, 1e-6)
        )
        for body in build_container(patch, self.config, None, cid) + build_obstacles(
            self.terrain, self.config, cid
        ):
            p.changeDynamics(body, -1, lateralFriction=wall_friction, physicsClientId=cid)
        self._grains = []
        if bed is not None:
            self._grains = spawn_grains(
                bed.shapes, bed.shape_index, bed.positions, bed.orientations, self.terrain, cid
            )
            anchor_friction(self._grains, self.config, cid)
        self._patch, self._bed = patch, bed

    def _set_joint_targets(self, q: np.ndarray, qdot: np.ndarray) -> None:
        """The joint servo's targets from the next physics step on (sent by :meth:`_send_targets`)."""
        self._motor_q, self._motor_qdot = q, qdot

    def _send_targets(self) -> None:
        """Send the joint targets to PyBullet, each moved by its gear's deflection under load."""
        q = self._motor_q
        if self._compliance is not None:
            q = q + self._compliance.deflection_rad
        qdot = self._motor_qdot
        for j in ARM_JOINTS:
            p.setJointMotorControl2(
                self._arm,
                j,
                p.POSITION_CONTROL,
                targetPosition=float(q[j]),
                targetVelocity=float(qdot[j]),
                force=JOINT_TORQUE_LIMITS_NM[j],
                maxVelocity=JOINT_SPEED_LIMIT_RAD_S,
                positionGain=self.config.joint_position_gain,
                velocityGain=self.config.joint_velocity_gain,
                physicsClientId=self._cid,
            )

    def _actual_q(self) -> np.ndarray:
        return np.array(
            [s[0] for s in p.getJointStates(self._arm, ARM_JOINTS, physicsClientId=self._cid)]
        )

    def _tip_state(self) -> tuple[np.ndarray, np.ndarray]:
        """The measured tip pose (4x4) and the scoop's centre of mass (3,)."""
        state = p.getLinkState(
            self._arm, SCOOP_LINK, computeForwardKinematics=True, physicsClientId=self._cid
        )
        T = np.eye(4)
        T[:3, :3] = np.array(p.getMatrixFromQuaternion(state[5])).reshape(3, 3)
        T[:3, 3] = state[4]
        return T, np.array(state[0])

    def _tip_pose(self) -> np.ndarray:
        return self._tip_state()[0]

    def _raw_wrench(self, T: np.ndarray, com: np.ndarray) -> np.ndarray:
        return tool_wrench(
            self._cid, self._arm, SCOOP_JOINT, self.geometry.mass_kg, T[:3, :3], T[:3, 3], com
        )

    def _hold_at(self, q: np.ndarray) -> None:
        """Hold the motors at ``q``; a later stream starts its servo from rest there."""
        self._q_cmd = q
        self._set_joint_targets(q, np.zeros(6))
        if self._servo is not None:
            self._servo.reset(q)

    def _hold_here(self) -> None:
        """Hold the motors where they are now: the joints' angles less the gears' deflection, so
        the links stay deflected while the load lasts. (The position servo's own tracking error
        is dropped with it: pressed on a rigid plate, the load dips for one period and is back
        within 10 ms, ``tests/sim/test_compliance.py``. Holding the last motor target instead,
        with zero velocity, let go of the plate for 10 ms.)"""
        q = self._actual_q()
        if self._compliance is not None:
            q = q - self._compliance.deflection_rad
        self._hold_at(q)

    def _track_ideally(self, q: np.ndarray) -> None:
        """Send joint target ``q`` with the feed-forward velocity that reaches it in one period."""
        self._set_joint_targets(q, (q - self._q_cmd) / CONTROL_PERIOD_S)
        self._q_cmd = q

    # ------------------------------------------------------------------ stepping

    def _advance(self, check_pstop: bool) -> None:
        """One control period of physics, then the reading, the P-stop check and divergence checks."""
        cid = self._cid
        self._send_targets()
        for _ in range(self._steps_per_period):
            p.stepSimulation(physicsClientId=cid)
        self.physics_steps += self._steps_per_period
        self._t_s += CONTROL_PERIOD_S
        self._periods += 1
        T, com = self._tip_state()
        if self._activation is not None:
            self._activation.thaw_near(np.stack([T[:3, 3], com]))
        raw = self.raw_wrench = self._raw_wrench(T, com)
        if not (np.all(np.isfinite(T)) and np.all(np.isfinite(raw))):
            raise BackendError(
                f"the simulation diverged at t={self._t_s:.3f} s (non-finite tip pose or wrench)"
            )
        if self._compliance is not None:
            self._compliance.update(self._motor_q, raw, self._T_flange_tip)
        if self._safety.update(raw, check_pstop) and not self._pstop:
            self._pstop = True
            self._hold_here()
        if self._periods % ESCAPE_CHECK_PERIODS == 0:
            self._check_grains()
        self._obs = Observation(self._t_s, T, self._sensor.read(raw), self._pstop)
        if self.period_hook is not None:
            self.period_hook(self)

    def _check_grains(self) -> None:
        """Raise if a grain left the box or a position is not finite (a diverging simulation)."""
        if not self._grains or self._patch is None:
            return
        positions, _ = grain_states(self._grains, self._cid)
        x0, x1, y0, y1 = box_interior(self.config)
        m = ESCAPE_MARGIN_M
        outside = (
            ~np.all(np.isfinite(positions), axis=1)
            | (positions[:, 0] < x0 - m)
            | (positions[:, 0] > x1 + m)
            | (positions[:, 1] < y0 - m)
            | (positions[:, 1] > y1 + m)
            | (positions[:, 2] < self._patch.floor_z - m)
            | (positions[:, 2] > self._patch.surface_z + 1.0)
        )
        if outside.any():
            i = int(np.flatnonzero(outside)[0])
            raise BackendError(
                f"the simulation diverged at t={self._t_s:.3f} s: {int(outside.sum())} grain(s) left the box "
                f"(e.g. grain {i} at {np.round(positions[i], 3).tolist()})"
            )

    # ------------------------------------------------------------------ Backend interface

    def _move_vertically(
        self, dz_m: float, speed_m_s: float, stop_force_n: float | None = None
    ) -> None:
        """Move the tip straight up (or down) by ``dz_m`` keeping its orientation, without P-stop checks.

        With rigid joints the path starts at the measured tip. With the gears' compliance it is
        planned for the motors: it starts where the held motors put the tip, and the deflection
        under load is added to every target as it is sent (:meth:`_send_targets`).

        Args:
            dz_m: the vertical distance (m; negative down).
            speed_m_s: the speed along it.
            stop_force_n: if given, the move ends early, held where it is, once the tool force
                (the wrench of the instant) has been at least this for ``GUARD_CONTACT_READINGS``
                periods in a row.
        """
        if self._compliance is None:
            start = self._tip_pose()
        else:
            start = forward(self._q_cmd, self._T_flange_tip)
        periods = max(1, int(math.ceil(abs(dz_m) / speed_m_s / CONTROL_PERIOD_S)))
        loaded_periods = 0
        for k in range(1, periods + 1):
            target = start.copy()
            target[2, 3] += dz_m * k / periods
            self._track_ideally(solve_ik(target, self._q_cmd, self._T_flange_tip))
            self._advance(check_pstop=False)
            loaded = (
                stop_force_n is not None and np.linalg.norm(self.raw_wrench[:3]) >= stop_force_n
            )
            loaded_periods = loaded_periods + 1 if loaded else 0
            if loaded_periods >= GUARD_CONTACT_READINGS:
                self._hold_here()  # not the last target, a period further into the contact
                return
        self._hold_at(self._q_cmd)

    def prepare_scoop(self, setup: ScoopSetup) -> Observation:
        """Rebuild the world from the cached bed of the trial's variant (``bed_variant``), place the
        tip ``approach_height_m`` above the start pose (joint states set from IK), let the bed relax
        ``restore_relax_s``, take the 'before' height map, lower the tip onto the start pose (stopping
        on contact, ``approach_stop_force_n``), hold briefly.

        Args:
            setup: the scoop's start pose, seed, trial and planned region.

        Returns:
            The first observation (t_s = 0).
        """
        cid = self._cid
        patch, bed = self._restore_bed(setup)
        approach = setup.start_pose.copy()
        approach[2, 3] += self.config.approach_height_m
        q = solve_ik(
            approach, np.array(HOME_Q_RAD), self._T_flange_tip, max_iterations=INITIAL_IK_ITERATIONS
        )
        self._place_arm(q)
        self._step_physics(self.config.restore_relax_s)
        self._activation = None
        if self.config.activation_radius_m is not None and self._grains:
            masses = np.array([s.mass_kg for s in bed.shapes])[bed.shape_index]
            relaxed, _ = grain_states(self._grains, cid)
            self._activation = GrainActivation(
                self._grains, relaxed, masses, self.config.activation_radius_m, cid
            )
            T, com = self._tip_state()
            self._activation.freeze_far(np.stack([T[:3, 3], com]))
        self._heights_before = height_map(cid, patch, self.config.heightmap_cell_m)
        self._sensor = WrenchSensor(
            self.config.wrench_noise_force_n,
            self.config.wrench_noise_torque_nm,
            self.config.wrench_filter_cutoff_hz,
            CONTROL_PERIOD_S,
            setup.seed,
        )
        self._pstop, self._periods, self._t_s = False, 0, 0.0
        self._safety.reset()
        self._move_vertically(
            -self.config.approach_height_m,
            self.config.approach_speed_m_s,
            stop_force_n=self.config.approach_stop_force_n,
        )
        for _ in range(int(round(self.config.prepare_hold_s / CONTROL_PERIOD_S))):
            self._advance(check_pstop=False)
        T = self._tip_pose()
        self._t_s, self._periods = 0.0, 0
        self._obs = Observation(0.0, T, self._obs.wrench, False)
        return self._obs

    def _restore_bed(self, setup: ScoopSetup) -> tuple[Patch, SettledBed]:
        """A fresh world holding the cached bed of the scoop's variant and patch."""
        patch = patch_for_region(
            setup.region_xy_m, self.config, self.surface_z_m, self.terrain.bed.fill_height_m
        )
        variant = self.config.bed_variant(setup.trial)
        bed = load_or_pour_bed(self.terrain, variant, patch, self.config, self.cache_dir)
        self._build_world(patch, bed)
        return patch, bed

    def _place_arm(self, q: np.ndarray) -> None:
        """Set the joints to ``q`` at rest and hold them there (no physics step)."""
        for j in ARM_JOINTS:
            p.resetJointState(self._arm, j, float(q[j]), 0.0, physicsClientId=self._cid)
        if self._compliance is not None:
            self._compliance.reset()
        self._hold_at(q)

    def _step_physics(self, seconds: float) -> None:
        """Physics steps for ``seconds``, nothing else (no reading, no checks)."""
        steps = int(round(seconds / self.config.physics_step_s))
        self._send_targets()
        for _ in range(steps):
            p.stepSimulation(physicsClientId=self._cid)
        self.physics_steps += steps

    def rest_drift(self, setup: ScoopSetup, seconds: float) -> dict[str, float]:
        """How much the scoop's restored bed moves at rest: the noise floor of its volumes.

        The arm is parked straight up, far from the bed; the bed relaxes ``restore_relax_s`` as
        before a scoop, then ``seconds`` more with nothing touching it.

        Args:
            setup: which bed (trial's variant, planned region).
            seconds: physics time at rest.

        Returns:
            ``heightmap_cm3``: height-map volume lost over ``seconds`` (the ``heightmap`` figure a
            scoop of that length would read with no scoop at all); ``median_mm``: median grain
            displacement over ``seconds``.
        """
        cid = self._cid
        patch, _ = self._restore_bed(setup)
        self._place_arm(np.array(PARKED_Q_RAD))
        self._step_physics(self.config.restore_relax_s)
        heights = height_map(cid, patch, self.config.heightmap_cell_m)
        positions, _ = grain_states(self._grains, cid)
        self._step_physics(seconds)
        moved = np.linalg.norm(grain_states(self._grains, cid)[0] - positions, axis=1)
        after = height_map(cid, patch, self.config.heightmap_cell_m)
        return {
            "heightmap_cm3": removed_volume_cm3(heights, after, self.config.heightmap_cell_m),
            "median_mm": float(np.median(moved)) * 1e3 if len(moved) else 0.0,
        }

    def loads_by_part(self) -> dict[str, np.ndarray]:
        """The normal forces of the contacts on the scoop now, summed per part of the scoop (world
        frame, N; ``contacts.py``)."""
        # Imported here: ``python -m excavate.backends.sim.contacts`` would otherwise find its own
        # module already imported by the package (runpy's warning).
        from excavate.backends.sim.contacts import loads_by_part

        return loads_by_part(self._cid, self._arm, SCOOP_LINK, self._obs.pose, self.geometry)

    def grain_contacts(self) -> list[GrainContact]:
        """Every contact on the scoop now, each with what its grain rests on (``contacts.py``'s
        :class:`GrainContact`)."""
        from excavate.backends.sim.contacts import grain_contacts

        return grain_contacts(
            self._cid, self._arm, SCOOP_LINK, self._obs.pose, self.geometry, set(self._grains)
        )

    def grain_sizes_m(self) -> dict[int, float]:
        """Body id -> largest extent (m) of every grain in the current scoop's bed."""
        if self._bed is None:
            return {}
        sizes = [self._bed.shapes[k].max_dimension_m for k in self._bed.shape_index]
        return dict(zip(self._grains, sizes, strict=True))

    def read(self) -> Observation:
        """The latest observation (simulated time, FK tip pose, wrench, P-stop flag)."""
        return self._obs

    def command(self, pose: np.ndarray) -> None:
        """Stream one tip pose for one control period (ignored, arm held, during a P-stop).

        The joints follow the pose's IK through the arm's servoL response (``servo.py``), or reach
        it within the period with ``servo_lookahead_s: null``.

        Args:
            pose: 4x4 tip target (world).

        Raises:
            UnreachablePoseError: no IK solution within the joint limits.
            BackendError: the simulation diverged.
        """
        if not self._pstop:
            q = solve_ik(pose, self._q_cmd, self._T_flange_tip)
            if self._servo is None:
                self._track_ideally(q)
            else:
                q_reference, qdot_reference = self._servo.step(q)
                self._set_joint_targets(q_reference, qdot_reference)
                self._q_cmd = q
        self._advance(check_pstop=True)

    def halt(self) -> None:
        """Hold the motors where they are now (:meth:`_hold_here`)."""
        self._hold_here()

    def withdraw(self, lift_m: float) -> None:
        """Clear the P-stop (as an operator would) and raise the tip vertically by ``lift_m`` at
        ``withdraw_speed_m_s`` keeping its orientation, then hold for ``withdraw_settle_s``.

        The P-stop emulation is off during the withdrawal (the operator jogs the arm out).

        Args:
            lift_m: vertical lift of the tip.
        """
        self._pstop = False
        self._safety.clear()
        self._hold_here()
        self._move_vertically(lift_m, self.config.withdraw_speed_m_s)
        for _ in range(int(round(self.config.withdraw_settle_s / CONTROL_PERIOD_S))):
            self._advance(check_pstop=False)

    def measure_volume(self) -> dict[str, float | None]:
        """``held_bulk``: bulk cm^3 held in the bowl; ``heightmap``: cm^3 removed from the bed as an
        overhead camera sees it (robot, scoop and the grains it holds are invisible to the rays)."""
        if self._bed is None or self._patch is None or self._heights_before is None:
            raise BackendError("measure_volume() needs a prepared scoop")
        cid = self._cid
        positions, _ = grain_states(self._grains, cid)
        held = held_mask(
            positions, self._tip_pose(), self.geometry, self.terrain.particle.size_max_m / 2
        )
        held_ids = np.array(self._grains)[held].tolist()
        for body in held_ids:  # the camera sees the bed, not the scoop's contents
            p.setCollisionFilterGroupMask(body, -1, ROBOT_GROUP, -1, physicsClientId=cid)
        after = height_map(cid, self._patch, self.config.heightmap_cell_m)
        for body in held_ids:
            p.setCollisionFilterGroupMask(body, -1, GRAIN_GROUP, -1, physicsClientId=cid)
        removed = removed_volume_cm3(self._heights_before, after, self.config.heightmap_cell_m)
        return {
            "held_bulk": held_bulk_cm3(held, self._bed.volumes_m3, self._bed.packing_fraction),
            "heightmap": removed,
        }
