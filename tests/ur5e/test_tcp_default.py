"""The UR5e's default TCP offset is the simulator's scoop, so a rehearsal and the arm agree."""

import numpy as np

from excavate.backends.sim.scoop import ScoopGeometry, flange_to_tip
from excavate.config.ur5e import UR5eBackendConfig
from excavate.geometry import pose_to_xyz_rotvec


def test_default_tcp_offset_is_the_simulated_scoop():
    sim = pose_to_xyz_rotvec(flange_to_tip(ScoopGeometry()))
    default = np.array(UR5eBackendConfig(host="127.0.0.1").tcp_offset_m_rad)
    np.testing.assert_allclose(default, sim, atol=1e-3)
