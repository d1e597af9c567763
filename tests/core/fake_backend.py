"""A kinematic backend for testing the loop and the runner without a physics engine.

The tip follows the commanded pose exactly. Below the surface the terrain pushes back on the tool
like a viscous bed, ``f = -c * depth * v`` (a stand-in, not physics), and an optional rigid wall
at ``x = wall_x_m`` pushes with a stiff spring. Loads beyond the limits latch a protective stop.
"""

from __future__ import annotations

import numpy as np

from excavate.backends.base import Backend, Observation, ScoopSetup


class FakeBackend(Backend):
    def __init__(
        self,
        force_limit_n=60.0,
        torque_limit_nm=10.0,
        wall_x_m=None,
        drag_coeff=4000.0,
        nan_at=None,
    ):
        self.force_limit_n = force_limit_n
        self.torque_limit_nm = torque_limit_nm
        self.wall_x_m = wall_x_m
        self.drag_coeff = drag_coeff
        self.nan_at = nan_at
        self.connected = False
        self.log: list[str] = []

    def connect(self):
        self.connected = True

    def disconnect(self):
        self.connected = False

    def prepare_scoop(self, setup: ScoopSetup):
        self.t = 0.0
        self.steps = 0
        self.pose = np.array(setup.start_pose)
        self.surface_z = setup.start_pose[2, 3]
        self.wrench = np.zeros(6)
        self.pstop = False
        self.rng = np.random.default_rng(setup.seed)
        self.max_depth = 0.0
        self.log.append(f"prepare {setup.condition} {setup.trial}")
        return self.read()

    def read(self):
        return Observation(self.t, self.pose.copy(), self.wrench.copy(), self.pstop)

    def command(self, pose):
        if self.pstop:
            return
        v = (pose[:3, 3] - self.pose[:3, 3]) / self.control_period_s
        self.pose = np.array(pose)
        self.t += self.control_period_s
        self.steps += 1
        depth = max(0.0, self.surface_z - self.pose[2, 3])
        self.max_depth = max(self.max_depth, depth)
        f = -self.drag_coeff * depth * v
        if self.wall_x_m is not None and self.pose[0, 3] > self.wall_x_m and depth > 0:
            f[0] -= 20000.0 * (self.pose[0, 3] - self.wall_x_m)
        self.wrench = np.concatenate([f, np.cross(np.array([0, 0, 0.05]), f)])
        self.wrench[:3] += self.rng.normal(0.0, 0.1, 3)
        if self.nan_at is not None and self.steps >= self.nan_at:
            self.wrench[0] = np.nan
        if (
            np.linalg.norm(self.wrench[:3]) > self.force_limit_n
            or np.linalg.norm(self.wrench[3:]) > self.torque_limit_nm
        ):
            self.pstop = True

    def halt(self):
        self.log.append("halt")

    def withdraw(self, lift_m):
        self.log.append(f"withdraw {lift_m:.3f}")
        self.pstop = False
        self.pose[2, 3] += lift_m

    def measure_volume(self):
        return {"held_bulk": round(1000.0 * self.max_depth, 6), "heightmap": None}
