"""A UR5e with the scoop, as a URDF generated from the DH table (``kinematics``).

Each link frame is the DH frame right after its joint's rotation, so a URDF joint's origin is the
previous link's fixed DH offset Tz(d) Tx(a) Rx(alpha). Collision geometry is one cylinder per
link along its DH offset (enough to notice an arm link reaching into the bed); inertia is a solid
cylinder of the published link mass. The scoop is a fixed child of the flange whose link frame is
the tip (TCP) frame, so the simulator's link pose is the measured tip pose.
"""

from __future__ import annotations

import hashlib
import math
import os
from pathlib import Path

import numpy as np

from excavate.backends.sim.kinematics import (
    DH_A_M,
    DH_ALPHA_RAD,
    DH_D_M,
    JOINT_LIMITS_RAD,
    JOINT_SPEED_LIMIT_RAD_S,
    JOINT_TORQUE_LIMITS_NM,
    LINK_MASSES_KG,
)
from excavate.backends.sim.scoop import ScoopGeometry, flange_to_tip, scoop_parts
from excavate.geometry import matrix_to_rpy

#: Link index (PyBullet) of the scoop link, whose frame is the tip. Joints 0-5 are the arm's,
#: 6 is the fixed flange, 7 the fixed scoop.
SCOOP_LINK = 7
#: The fixed joint carrying the scoop (its force/torque sensor is the wrist sensor).
SCOOP_JOINT = 7
ARM_JOINTS = (0, 1, 2, 3, 4, 5)
LINK_RADII_M = (0.06, 0.054, 0.045, 0.04, 0.04, 0.035)
BASE_MASS_KG = 4.0


def _fmt(v: tuple[float, ...] | np.ndarray) -> str:
    return " ".join(f"{float(x):.9g}" for x in v)


def _cylinder_inertial(
    mass: float, radius: float, length: float, xyz: np.ndarray, rpy: tuple
) -> str:
    ixx = mass * (3 * radius**2 + length**2) / 12.0
    izz = mass * radius**2 / 2.0
    return (
        f'<inertial><origin xyz="{_fmt(xyz)}" rpy="{_fmt(rpy)}"/><mass value="{mass}"/>'
        f'<inertia ixx="{ixx:.9g}" iyy="{ixx:.9g}" izz="{izz:.9g}" ixy="0" ixz="0" iyz="0"/></inertial>'
    )


def _link_xml(i: int) -> str:
    """Link i+1 (0-based i): a cylinder from its origin to the next joint's origin."""
    offset = np.array([DH_A_M[i], 0.0, DH_D_M[i]])
    length = float(np.linalg.norm(offset))
    rpy = (0.0, math.pi / 2, 0.0) if abs(DH_A_M[i]) > 0 else (0.0, 0.0, 0.0)
    mid = offset / 2
    r = LINK_RADII_M[i]
    return (
        f'<link name="link{i + 1}">'
        + _cylinder_inertial(LINK_MASSES_KG[i], r, length, mid, rpy)
        + f'<collision><origin xyz="{_fmt(mid)}" rpy="{_fmt(rpy)}"/>'
        f'<geometry><cylinder radius="{r}" length="{length:.6g}"/></geometry></collision></link>'
    )


def _scoop_link_xml(g: ScoopGeometry) -> str:
    boxes = "".join(
        f'<collision><origin xyz="{_fmt(b.center)}" rpy="{_fmt(b.rpy)}"/>'
        f'<geometry><box size="{_fmt(tuple(2 * h for h in b.half_extents))}"/></geometry></collision>'
        for b in scoop_parts(g)
    )
    # Nominal mass properties (the mass is not computed from the sheet either): the centre of the
    # bowl below the handle's mount, so that taller walls change the bowl's shape only.
    com = np.array([-g.length_m / 2, 0.0, g.handle_mount_height_m / 2])
    inertia = g.mass_kg * (g.length_m**2 + g.width_m**2) / 12.0
    return (
        f'<link name="scoop"><inertial><origin xyz="{_fmt(com)}" rpy="0 0 0"/>'
        f'<mass value="{g.mass_kg}"/><inertia ixx="{inertia:.9g}" iyy="{inertia:.9g}" '
        f'izz="{inertia:.9g}" ixy="0" ixz="0" iyz="0"/></inertial>{boxes}</link>'
    )


def ur5e_scoop_urdf(g: ScoopGeometry) -> str:
    """The URDF text of the UR5e carrying the scoop.

    Args:
        g: the scoop geometry.

    Returns:
        URDF XML.
    """
    parts = [
        '<?xml version="1.0"?><robot name="ur5e_scoop">',
        '<link name="base_link">'
        + _cylinder_inertial(BASE_MASS_KG, 0.075, 0.1, np.array([0, 0, 0.05]), (0, 0, 0))
        + "</link>",
    ]
    parent = "base_link"
    origin_xyz, origin_rpy = np.zeros(3), (0.0, 0.0, 0.0)
    for i in range(6):
        lo, hi = JOINT_LIMITS_RAD[i]
        parts.append(_link_xml(i))
        parts.append(
            f'<joint name="joint{i + 1}" type="revolute"><parent link="{parent}"/>'
            f'<child link="link{i + 1}"/><origin xyz="{_fmt(origin_xyz)}" rpy="{_fmt(origin_rpy)}"/>'
            f'<axis xyz="0 0 1"/><limit lower="{lo:.9g}" upper="{hi:.9g}" '
            f'effort="{JOINT_TORQUE_LIMITS_NM[i]}" velocity="{JOINT_SPEED_LIMIT_RAD_S:.9g}"/></joint>'
        )
        parent = f"link{i + 1}"
        origin_xyz, origin_rpy = np.array([DH_A_M[i], 0.0, DH_D_M[i]]), (DH_ALPHA_RAD[i], 0.0, 0.0)
    parts.append(
        '<link name="flange"><inertial><mass value="0.001"/>'
        '<inertia ixx="1e-7" iyy="1e-7" izz="1e-7" ixy="0" ixz="0" iyz="0"/></inertial></link>'
        f'<joint name="flange_fixed" type="fixed"><parent link="link6"/><child link="flange"/>'
        f'<origin xyz="{_fmt(origin_xyz)}" rpy="{_fmt(origin_rpy)}"/></joint>'
    )
    T = flange_to_tip(g)
    parts.append(_scoop_link_xml(g))
    parts.append(
        f'<joint name="scoop_fixed" type="fixed"><parent link="flange"/><child link="scoop"/>'
        f'<origin xyz="{_fmt(T[:3, 3])}" rpy="{_fmt(matrix_to_rpy(T[:3, :3]))}"/></joint>'
    )
    parts.append("</robot>")
    return "".join(parts)


def write_urdf(g: ScoopGeometry, cache_dir: Path) -> Path:
    """Write the URDF into ``cache_dir/urdf`` (named by its content hash) and return its path.

    Written atomically, so parallel workers sharing the cache directory never read half a file.

    Args:
        g: the scoop geometry.
        cache_dir: the backend's cache directory.

    Returns:
        Path of the URDF file.
    """
    text = ur5e_scoop_urdf(g)
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    path = cache_dir / "urdf" / f"ur5e_scoop_{digest}.urdf"
    if not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(text)
        os.replace(tmp, path)
    return path
