"""A kinematic fake bed for the tuner tests: known answers, no physics engine.

The tip follows the commanded pose exactly. Below the surface the bed pushes the tool up with
``contact_load_n + bed_stiffness_n_m * depth`` (a step on contact, then a spring), so the
admittance's quasi-static depth is ``(K d - F0) / (K + k_bed)``: a soft controller stays shallow,
and the first stiffness of a schedule that reaches 90% of the planned depth is known in advance.
The load step rings an under-damped admittance, and more damping settles it.

Volume grows with the depth reached and the largest swivel (yaw) excursion; a twist (roll)
excursion beyond ``pstop_roll_rad`` latches a protective stop, so large twists are infeasible.
``pstop_at_s`` latches one at a fixed time of every scoop.
"""

from __future__ import annotations

import math

import numpy as np

from excavate.backends.base import Backend, Observation, ScoopSetup


def quasi_static_fraction(k, depth_m=0.07, contact_load_n=20.0, bed_stiffness_n_m=400.0):
    """Depth reached / planned depth of a stiffness ``k`` in steady state."""
    return (k * depth_m - contact_load_n) / (k + bed_stiffness_n_m) / depth_m


def _yaw_roll(pose):
    """Yaw and roll of R = Rz(yaw) Ry(pitch) Rx(roll) (method.md's orientation)."""
    r = pose[:3, :3]
    return math.atan2(r[1, 0], r[0, 0]), math.atan2(r[2, 1], r[2, 2])


class FakeBed(Backend):
    def __init__(
        self,
        bed_stiffness_n_m=400.0,
        contact_load_n=20.0,
        force_limit_n=60.0,
        torque_limit_nm=10.0,
        pstop_roll_rad=np.inf,
        pstop_at_s=np.inf,
    ):
        self.bed_stiffness_n_m = bed_stiffness_n_m
        self.contact_load_n = contact_load_n
        self.force_limit_n = force_limit_n
        self.torque_limit_nm = torque_limit_nm
        self.pstop_roll_rad = pstop_roll_rad
        self.pstop_at_s = pstop_at_s

    def connect(self):
        pass

    def disconnect(self):
        pass

    def prepare_scoop(self, setup: ScoopSetup):
        self.t = 0.0
        self.pose = np.array(setup.start_pose)
        self.surface_z = setup.start_pose[2, 3]
        self.yaw0, self.roll0 = _yaw_roll(self.pose)
        self.wrench = np.zeros(6)
        self.pstop = False
        self.max_depth = 0.0
        self.max_yaw = 0.0
        return self.read()

    def read(self):
        return Observation(self.t, self.pose.copy(), self.wrench.copy(), self.pstop)

    def command(self, pose):
        if self.pstop:
            return
        self.pose = np.array(pose)
        self.t += self.control_period_s
        depth = self.surface_z - self.pose[2, 3]
        self.wrench = np.zeros(6)
        if depth > 0.0:
            self.max_depth = max(self.max_depth, depth)
            self.wrench[2] = self.contact_load_n + self.bed_stiffness_n_m * depth
        yaw, roll = _yaw_roll(self.pose)
        self.max_yaw = max(self.max_yaw, abs(yaw - self.yaw0))
        if abs(roll - self.roll0) > self.pstop_roll_rad:
            self.wrench[3] = 2.0 * self.torque_limit_nm
        if self.t >= self.pstop_at_s:  # a buried rock, say
            self.pstop = True
        if (
            np.linalg.norm(self.wrench[:3]) > self.force_limit_n
            or np.linalg.norm(self.wrench[3:]) > self.torque_limit_nm
        ):
            self.pstop = True

    def halt(self):
        pass

    def withdraw(self, lift_m):
        self.pstop = False
        self.pose[2, 3] += lift_m

    def measure_volume(self):
        return {"held_bulk": 1e3 * self.max_depth + 50.0 * self.max_yaw, "heightmap": None}


def factory(**by_terrain):
    """A backend factory: FakeBed keyword arguments per terrain preset name (default: none)."""

    def make(config, terrain, limits, surface_z_m, cache_dir):
        return FakeBed(**by_terrain.get(terrain.name, {}))

    return make
