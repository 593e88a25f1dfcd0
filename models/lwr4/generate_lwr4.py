#!/usr/bin/env python3
"""Generate ``lwr4.sdf``: a 7-DOF arm with KUKA LWR-4 kinematics for Drake.

Run ``python models/lwr4/generate_lwr4.py`` to rewrite ``lwr4.sdf`` next to
this script.  The output is deterministic (fixed number formatting, no
timestamps), so regenerating an unchanged script gives a byte-identical file.
Sources and assumptions behind every number are in ``models/README.md``.

Frame convention: the frame of link i *is* the standard (Craig/Spong
"distal") DH frame i, so A_i(q) = Rz(q) Tz(d) Tx(a) Rx(alpha) is the pose of
link i in link i-1.  Each link is posed relative to its parent with A_i(0), and
joint i sits at the origin of link i-1 with axis +z there (= z_{i-1}).  Drake
then reproduces X_{i-1,i}(q) = Rz(q) A_i(0) = A_i(q) exactly, for any q.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

NAME = "lwr4"

# Standard DH table (a = 0 and theta offsets = 0 for every joint).
DH_D = [0.3105, 0.0, 0.4, 0.0, 0.39, 0.0, 0.078]
DH_ALPHA = [math.pi / 2, -math.pi / 2, -math.pi / 2, math.pi / 2,
            math.pi / 2, -math.pi / 2, 0.0]

# Link masses 1..7 [kg], Gaz, Flacco & De Luca, ICRA 2014.  Link 0 is welded
# to the world, so its mass never enters the dynamics (assumed 2 kg).
BASE_MASS = 2.0
MASSES = [4.0, 4.0, 3.0, 2.7, 1.7, 1.8, 0.3]

# Each link is a solid cylinder along the straight-up (q = 0) arm axis, from
# world height z_lo to z_hi, of the given radius (assumed shapes: the 0.4 m
# upper arm and the 0.39 m forearm are split evenly between the two links that
# share them; link 0 is the 0.11 m base; link 7 the 0.02 m flange).
BASE_SPAN = (0.0, 0.11, 0.07)
SPANS = [  # (z_lo, z_hi, radius) for links 1..7
    (0.11, 0.3105, 0.06),
    (0.3105, 0.5105, 0.06),
    (0.5105, 0.7105, 0.06),
    (0.7105, 0.9055, 0.06),
    (0.9055, 1.1005, 0.06),
    (1.1005, 1.1585, 0.06),
    (1.1585, 1.1785, 0.04),
]

DEG = math.pi / 180.0
POS_LIMIT_DEG = [170, 120, 170, 120, 170, 120, 170]
VEL_LIMIT_DEG = [110, 110, 128, 128, 204, 184, 184]  # KUKA LWR 4+ data sheet
EFFORT_LIMIT = [176, 176, 100, 100, 100, 38, 38]  # N*m
DAMPING = 0.1  # N*m*s/rad, assumed small viscous friction
GEAR_RATIO = 160.0  # assumed harmonic drive ratio, all joints
# Assumed rotor inertias [kg*m^2]; reflected = GEAR_RATIO**2 * value, i.e.
# 0.896 kg*m^2 for joints 1-4 and 0.256 kg*m^2 for joints 5-7.
ROTOR_INERTIA = [3.5e-5] * 4 + [1.0e-5] * 3

COLOR = ["1 0.45 0.05 1", "0.8 0.8 0.8 1"]  # alternating orange / grey


def rot_x(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def fmt(x: float) -> str:
    """Format a number reproducibly, mapping round-off (1e-17, -0.0) to 0.

    15 significant digits keep angles such as pi/2 exact to ~1e-15.
    """
    x = float(x)
    return "0" if abs(x) < 1e-12 else f"{x:.15g}"


def vec(values) -> str:
    return " ".join(fmt(v) for v in values)


def cylinder_inertia(mass: float, length: float, radius: float) -> np.ndarray:
    """Rotational inertia of a solid cylinder about its centroid, axis = z."""
    i_xx = mass * (3.0 * radius**2 + length**2) / 12.0
    return np.diag([i_xx, i_xx, mass * radius**2 / 2.0])


def link_frames_at_zero() -> list[tuple[np.ndarray, np.ndarray]]:
    """World poses (R, p) of DH frames 0..7 at q = 0."""
    frames = [(np.eye(3), np.zeros(3))]
    for d, alpha in zip(DH_D, DH_ALPHA):
        r, p = frames[-1]
        frames.append((r @ rot_x(alpha), p + r @ np.array([0.0, 0.0, d])))
    return frames


def link_xml(index: int, mass: float, span, pose: tuple[np.ndarray, np.ndarray],
             parent_alpha_d) -> str:
    z_lo, z_hi, radius = span
    r_w, p_w = pose
    length = z_hi - z_lo
    # Shape quantities are defined in the world at q = 0; express them in the
    # link frame.  The cylinder axis is world z.
    com = r_w.T @ (np.array([0.0, 0.0, (z_lo + z_hi) / 2.0]) - p_w)
    inertia = r_w.T @ cylinder_inertia(mass, length, radius) @ r_w
    # Geometry frame: origin at the COM, z along world z at q = 0.  r_w is
    # always a rotation about x here, so roll alone describes r_w.T.
    roll = -math.atan2(r_w[2, 1], r_w[1, 1])
    assert np.allclose(rot_x(roll), r_w.T)
    geom_pose = f"{vec(com)} {fmt(roll)} 0 0"
    name = f"{NAME}_link{index}"
    if parent_alpha_d is None:
        pose_xml = "      <pose>0 0 0 0 0 0</pose>\n"
    else:
        alpha, d = parent_alpha_d
        pose_xml = (f'      <pose relative_to="{NAME}_link{index - 1}">'
                    f"0 0 {fmt(d)} {fmt(alpha)} 0 0</pose>\n")
    cylinder = (f"<cylinder><radius>{fmt(radius)}</radius>"
                f"<length>{fmt(length)}</length></cylinder>")
    # Collision cylinders are 5 mm thinner and 10 mm shorter than the visual so
    # the resting arm is free of contact between neighbouring links.
    col_len = max(length - 0.01, 0.005)
    col_cyl = (f"<cylinder><radius>{fmt(radius - 0.005)}</radius>"
               f"<length>{fmt(col_len)}</length></cylinder>")
    return (
        f'    <link name="{name}">\n'
        + pose_xml
        + "      <inertial>\n"
        f"        <pose>{vec(com)} 0 0 0</pose>\n"
        f"        <mass>{fmt(mass)}</mass>\n"
        "        <inertia>\n"
        f"          <ixx>{fmt(inertia[0, 0])}</ixx><ixy>{fmt(inertia[0, 1])}</ixy>"
        f"<ixz>{fmt(inertia[0, 2])}</ixz>\n"
        f"          <iyy>{fmt(inertia[1, 1])}</iyy><iyz>{fmt(inertia[1, 2])}</iyz>"
        f"<izz>{fmt(inertia[2, 2])}</izz>\n"
        "        </inertia>\n"
        "      </inertial>\n"
        f'      <visual name="{name}_visual">\n'
        f"        <pose>{geom_pose}</pose>\n"
        f"        <geometry>{cylinder}</geometry>\n"
        f"        <material><diffuse>{COLOR[index % 2]}</diffuse></material>\n"
        "      </visual>\n"
        f'      <collision name="{name}_collision">\n'
        f"        <pose>{geom_pose}</pose>\n"
        f"        <geometry>{col_cyl}</geometry>\n"
        "      </collision>\n"
        "    </link>\n"
    )


def joint_xml(i: int) -> str:
    """Joint i (1-based) at the origin of link i-1, rotating about its z."""
    lim, vel = POS_LIMIT_DEG[i - 1] * DEG, VEL_LIMIT_DEG[i - 1] * DEG
    return (
        f'    <joint name="{NAME}_joint{i}" type="revolute">\n'
        f"      <parent>{NAME}_link{i - 1}</parent>\n"
        f"      <child>{NAME}_link{i}</child>\n"
        f'      <pose relative_to="{NAME}_link{i - 1}">0 0 0 0 0 0</pose>\n'
        "      <axis>\n"
        "        <xyz>0 0 1</xyz>\n"
        "        <limit>\n"
        f"          <lower>{fmt(-lim)}</lower><upper>{fmt(lim)}</upper>\n"
        f"          <effort>{fmt(EFFORT_LIMIT[i - 1])}</effort>\n"
        f"          <velocity>{fmt(vel)}</velocity>\n"
        "        </limit>\n"
        f"        <dynamics><damping>{fmt(DAMPING)}</damping></dynamics>\n"
        "      </axis>\n"
        # Drake reads these as children of <joint> and stores them on the
        # joint's actuator (which exists because <effort> is > 0).
        f"      <drake:rotor_inertia>{fmt(ROTOR_INERTIA[i - 1])}</drake:rotor_inertia>\n"
        f"      <drake:gear_ratio>{fmt(GEAR_RATIO)}</drake:gear_ratio>\n"
        "    </joint>\n"
    )


def make_sdf() -> str:
    frames = link_frames_at_zero()
    parts = [
        '<?xml version="1.0"?>\n',
        "<!-- Generated by generate_lwr4.py; do not edit by hand. -->\n",
        '<sdf xmlns:drake="http://drake.mit.edu" version="1.9">\n',
        f'  <model name="{NAME}">\n',
        link_xml(0, BASE_MASS, BASE_SPAN, frames[0], None),
    ]
    for i in range(1, 8):
        parts.append(link_xml(i, MASSES[i - 1], SPANS[i - 1], frames[i],
                              (DH_ALPHA[i - 1], DH_D[i - 1])))
        parts.append(joint_xml(i))
    parts += [
        "    <!-- Tool centre point: the flange, i.e. DH frame 7 itself. -->\n",
        f'    <frame name="{NAME}_tcp" attached_to="{NAME}_link7">\n',
        f'      <pose relative_to="{NAME}_link7">0 0 0 0 0 0</pose>\n',
        "    </frame>\n",
        # The compact wrist (links 5-7) folds its cylinders into each other
        # within the joint limits; a real wrist cannot, so skip those pairs.
        '    <drake:collision_filter_group name="wrist">\n',
        *(f"      <drake:member>{NAME}_link{i}</drake:member>\n" for i in (5, 6, 7)),
        "      <drake:ignored_collision_filter_group>wrist"
        "</drake:ignored_collision_filter_group>\n",
        "    </drake:collision_filter_group>\n",
        "  </model>\n",
        "</sdf>\n",
    ]
    return "".join(parts)


def main() -> None:
    out = Path(__file__).resolve().with_name(f"{NAME}.sdf")
    out.write_text(make_sdf())
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
