"""Writes assets/urdf/kuka_kr120r2500pro.urdf and kuka_kr6r900sixx.urdf.

Kinematics (joint origins, axes, position and velocity limits) are the ros-industrial
kuka_experimental macros' figures quoted in DESIGN.md ("The worksite"). Frames as ROS-Industrial
names them: ``base`` (the controller's base frame, at base_link), ``flange`` (the a6 mounting
face, x outward), ``tool0`` (the flange with z outward, REP 199) and ``tcp`` (the tool's tip).

Acceleration limits are not part of the URDF specification and the manufacturer publishes none;
they are declared in a ``<gco>`` extension element of the same file (urdfdom and PyBullet skip
elements they do not know), read by :func:`gco.timing.limits_of`:

    <gco><limits joint="joint_a1" acceleration="5.445"/> ...</gco>

one file for the whole robot description, generated from the same table as the velocity
limits. ACCEL_FACTOR x the velocity limit per second: 0.5 s to full speed, a gentle ramp. Geometry is simple boxes
and cylinders roughly enveloping each link; masses follow the arms' published totals split over
the links, inertias are those of a solid box enveloping the link (positive definite, so PyBullet
simulates it). Run: python tools/make_kuka_urdf.py
"""

from __future__ import annotations

import math
from pathlib import Path

DEG = math.pi / 180.0
HALF_PI = math.pi / 2
#: acceleration limit = ACCEL_FACTOR x velocity limit (per second)
ACCEL_FACTOR = 2.0


def fmt(v):
    return " ".join(repr(float(x)) if float(x) != int(x) else str(int(x)) for x in v)


def box_inertia(m, size):
    a, b, c = size
    return (m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12)


def geometry(shape):
    kind = shape[0]
    if kind == "box":
        return f'<box size="{fmt(shape[1])}"/>'
    if kind == "cyl":
        return f'<cylinder radius="{shape[1]:.6g}" length="{shape[2]:.6g}"/>'
    raise ValueError(kind)


def link_xml(name, mass, com, envelope, shapes, color):
    ixx, iyy, izz = box_inertia(mass, envelope)
    out = [f'  <link name="{name}">',
           "    <inertial>",
           f'      <origin xyz="{fmt(com)}" rpy="0 0 0"/>',
           f'      <mass value="{mass:.6g}"/>',
           f'      <inertia ixx="{ixx:.6g}" ixy="0" ixz="0" iyy="{iyy:.6g}" iyz="0" izz="{izz:.6g}"/>',
           "    </inertial>"]
    for shape, xyz, rpy in shapes:
        for tag in ("visual", "collision"):
            out.append(f"    <{tag}>")
            out.append(f'      <origin xyz="{fmt(xyz)}" rpy="{fmt(rpy)}"/>')
            out.append(f"      <geometry>{geometry(shape)}</geometry>")
            if tag == "visual":
                out.append(f'      <material name="{color}"/>')
            out.append(f"    </{tag}>")
    out.append("  </link>")
    return "\n".join(out)


def empty_link(name, mass=0.001):
    # A frame-only link; a tiny inertia keeps PyBullet from assigning its 1 kg default.
    i = 1e-6
    return (f'  <link name="{name}">\n    <inertial>\n      <origin xyz="0 0 0" rpy="0 0 0"/>\n'
            f'      <mass value="{mass:g}"/>\n'
            f'      <inertia ixx="{i:g}" ixy="0" ixz="0" iyy="{i:g}" iyz="0" izz="{i:g}"/>\n'
            "    </inertial>\n  </link>")


def revolute(name, parent, child, xyz, axis, lower, upper, velocity, effort):
    return (f'  <joint name="{name}" type="revolute">\n'
            f'    <origin xyz="{fmt(xyz)}" rpy="0 0 0"/>\n'
            f'    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
            f'    <axis xyz="{fmt(axis)}"/>\n'
            f'    <limit lower="{lower * DEG:.10g}" upper="{upper * DEG:.10g}" '
            f'effort="{effort:g}" velocity="{velocity * DEG:.10g}"/>\n'
            "  </joint>")


def fixed(name, parent, child, xyz, rpy=(0, 0, 0)):
    return (f'  <joint name="{name}" type="fixed">\n'
            f'    <origin xyz="{fmt(xyz)}" rpy="{fmt(rpy)}"/>\n'
            f'    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
            "  </joint>")


MATERIALS = """  <material name="kuka_orange"><color rgba="0.96 0.47 0.0 1"/></material>
  <material name="kuka_black"><color rgba="0.05 0.05 0.05 1"/></material>
  <material name="tool_grey"><color rgba="0.6 0.6 0.65 1"/></material>"""

X_CYL = (0, HALF_PI, 0)  # a URDF cylinder's axis is local z; this turns it onto x


def kr120():
    # Tool: a stem and a suction plate; tcp is on the suction face, tool_length from the flange.
    tool_length = 0.20
    links = [
        empty_link("base"),
        link_xml("base_link", 250, (0, 0, 0.15), (0.75, 0.75, 0.30),
                 [(("box", (0.75, 0.75, 0.30)), (0, 0, 0.15), (0, 0, 0))], "kuka_black"),
        link_xml("link_1", 320, (0.12, 0, -0.15), (0.75, 0.60, 0.40),
                 [(("cyl", 0.32, 0.30), (0, 0, -0.225), (0, 0, 0)),
                  (("box", (0.60, 0.50, 0.34)), (0.20, 0, 0.0), (0, 0, 0))], "kuka_orange"),
        link_xml("link_2", 210, (0.575, 0, 0), (1.35, 0.30, 0.32),
                 [(("box", (1.40, 0.28, 0.30)), (0.575, 0, 0), (0, 0, 0))], "kuka_orange"),
        link_xml("link_3", 170, (0.25, 0, 0), (1.0, 0.34, 0.34),
                 [(("box", (0.42, 0.36, 0.36)), (0.05, 0, 0), (0, 0, 0)),
                  (("cyl", 0.13, 0.55), (0.40, 0, -0.02), X_CYL)], "kuka_orange"),
        # The wrist is a fork: the forearm tube ends short of the a5 axis, and two side plates
        # carry a5 outside the reach of link_5, link_6 and the tool (|y| <= 0.12 m), so the
        # whole A5 range is free of self-collision, as on the real arm.
        link_xml("link_4", 45, (-0.15, 0, 0), (0.30, 0.22, 0.22),
                 [(("cyl", 0.11, 0.09), (-0.285, 0, 0), X_CYL),
                  (("box", (0.35, 0.03, 0.20)), (-0.075, 0.14, 0), (0, 0, 0)),
                  (("box", (0.35, 0.03, 0.20)), (-0.075, -0.14, 0), (0, 0, 0))], "kuka_orange"),
        link_xml("link_5", 25, (0, 0, 0), (0.22, 0.22, 0.22),
                 [(("box", (0.20, 0.22, 0.20)), (0, 0, 0), (0, 0, 0))], "kuka_orange"),
        link_xml("link_6", 4, (0.16, 0, 0), (0.11, 0.18, 0.18),
                 [(("cyl", 0.09, 0.105), (0.1625, 0, 0), X_CYL)], "kuka_black"),
        empty_link("flange"),
        link_xml("tool_body", 8, (0.10, 0, 0), (0.20, 0.24, 0.24),
                 [(("cyl", 0.045, 0.17), (0.085, 0, 0), X_CYL),
                  (("cyl", 0.12, 0.03), (0.185, 0, 0), X_CYL)], "tool_grey"),
        empty_link("tool0"),
        empty_link("tcp"),
    ]
    v1, v4, v6 = 156, 330, 615
    joints = [
        fixed("base_link-base", "base_link", "base", (0, 0, 0)),
        revolute("joint_a1", "base_link", "link_1", (0, 0, 0.675), (0, 0, -1), -185, 185, v1, 9000),
        revolute("joint_a2", "link_1", "link_2", (0.35, 0, 0), (0, 1, 0), -155, 35, v1, 9000),
        revolute("joint_a3", "link_2", "link_3", (1.15, 0, 0), (0, 1, 0), -130, 154, v1, 6000),
        revolute("joint_a4", "link_3", "link_4", (1.0, 0, -0.041), (-1, 0, 0), -350, 350, v4, 900),
        revolute("joint_a5", "link_4", "link_5", (0, 0, 0), (0, 1, 0), -130, 130, v4, 900),
        revolute("joint_a6", "link_5", "link_6", (0, 0, 0), (-1, 0, 0), -350, 350, v6, 450),
        fixed("joint_a6-flange", "link_6", "flange", (0.215, 0, 0)),
        # tool0 z = flange x (ROS-I, REP 199): a +90 deg turn about y.
        fixed("flange-tool0", "flange", "tool0", (0, 0, 0), (0, HALF_PI, 0)),
        fixed("flange-tool_body", "flange", "tool_body", (0, 0, 0)),
        # tcp on the suction face, tool_length along tool0 z (the face's outward normal).
        fixed("tool0-tcp", "tool0", "tcp", (0, 0, tool_length)),
    ]
    header = ("KUKA KR 120 R2500 pro with a suction tool. Kinematics from ros-industrial "
              "kuka_experimental kr120r2500pro_macro.xacro; flange 0.215 m past the wrist centre; "
              "tool0 at the flange with z = flange x (ROS-I); "
              f"tcp on the suction face {tool_length} m along tool0 z (the outward normal of "
              "the face). Simplified box/cylinder geometry. "
              "Generated by tools/make_kuka_urdf.py.")
    return "kuka_kr120r2500pro", header, links, joints


def kr6():
    links = [
        empty_link("base"),
        link_xml("base_link", 12, (0, 0, 0.1), (0.30, 0.30, 0.20),
                 [(("box", (0.30, 0.30, 0.20)), (0, 0, 0.10), (0, 0, 0))], "kuka_black"),
        link_xml("link_1", 10, (0, 0, -0.1), (0.22, 0.22, 0.20),
                 [(("cyl", 0.11, 0.20), (0, 0, -0.10), (0, 0, 0))], "kuka_orange"),
        link_xml("link_2", 8, (0.2275, 0, 0), (0.55, 0.14, 0.14),
                 [(("box", (0.56, 0.13, 0.14)), (0.2275, 0, 0), (0, 0, 0))], "kuka_orange"),
        link_xml("link_3", 5, (0.02, 0, 0.03), (0.16, 0.14, 0.14),
                 [(("box", (0.16, 0.14, 0.14)), (0.02, 0, 0.03), (0, 0, 0))], "kuka_orange"),
        link_xml("link_4", 3, (0.25, 0, 0), (0.38, 0.10, 0.10),  # a fork, as the KR 120's
                 [(("cyl", 0.05, 0.30), (0.18, 0, 0), X_CYL),
                  (("box", (0.14, 0.012, 0.09)), (0.40, 0.057, 0), (0, 0, 0)),
                  (("box", (0.14, 0.012, 0.09)), (0.40, -0.057, 0), (0, 0, 0))], "kuka_orange"),
        link_xml("link_5", 1.5, (0.02, 0, 0), (0.10, 0.10, 0.10),
                 [(("box", (0.10, 0.09, 0.09)), (0.02, 0, 0), (0, 0, 0))], "kuka_orange"),
        link_xml("link_6", 0.3, (-0.01, 0, 0), (0.02, 0.063, 0.063),
                 [(("cyl", 0.0315, 0.02), (-0.01, 0, 0), X_CYL)], "kuka_black"),
        empty_link("flange"),
        empty_link("tool0"),
        empty_link("tcp"),
    ]
    joints = [
        fixed("base_link-base", "base_link", "base", (0, 0, 0)),
        revolute("joint_a1", "base_link", "link_1", (0, 0, 0.4), (0, 0, -1), -170, 170, 360, 300),
        revolute("joint_a2", "link_1", "link_2", (0.025, 0, 0), (0, 1, 0), -190, 45, 300, 300),
        revolute("joint_a3", "link_2", "link_3", (0.455, 0, 0), (0, 1, 0), -120, 156, 360, 200),
        revolute("joint_a4", "link_3", "link_4", (0, 0, 0.035), (-1, 0, 0), -185, 185, 381, 60),
        revolute("joint_a5", "link_4", "link_5", (0.42, 0, 0), (0, 1, 0), -120, 120, 388, 60),
        revolute("joint_a6", "link_5", "link_6", (0.08, 0, 0), (-1, 0, 0), -350, 350, 615, 30),
        fixed("joint_a6-flange", "link_6", "flange", (0, 0, 0)),
        fixed("flange-tool0", "flange", "tool0", (0, 0, 0), (0, HALF_PI, 0)),
        fixed("tool0-tcp", "tool0", "tcp", (0, 0, 0)),  # no tool: the tip is tool0
    ]
    header = ("KUKA KR 6 R900 sixx. Kinematics from ros-industrial kuka_experimental "
              "kr6r900sixx_macro.xacro; the flange is the a6 frame (0.08 m past a5); tool0 at the "
              "flange with z = flange x, tcp = tool0 (no tool). Simplified box/cylinder geometry. "
              "Generated by tools/make_kuka_urdf.py.")
    return "kuka_kr6r900sixx", header, links, joints


def gco_extension(joints):
    """The <gco> element: acceleration limits (rad/s^2) of the movable joints."""
    rows = ["  <gco>",
            f"    <!-- acceleration limits, rad/s^2 (not in the URDF spec; {ACCEL_FACTOR:g} x the "
            "velocity limit per second), read by gco.timing.limits_of -->"]
    for j in joints:
        if 'type="revolute"' not in j:
            continue
        name = j.split('name="')[1].split('"')[0]
        vel = float(j.split('velocity="')[1].split('"')[0])
        rows.append(f'    <limits joint="{name}" acceleration="{ACCEL_FACTOR * vel:.10g}"/>')
    rows.append("  </gco>")
    return "\n".join(rows)


def write(name, header, links, joints, out_dir):
    text = "\n".join([
        '<?xml version="1.0"?>',
        f"<!-- {header} -->",
        f'<robot name="{name}">',
        MATERIALS,
        *links,
        *joints,
        gco_extension(joints),
        "</robot>",
        "",
    ])
    (out_dir / f"{name}.urdf").write_text(text)


if __name__ == "__main__":
    out = Path(__file__).resolve().parent.parent / "assets" / "urdf"
    out.mkdir(parents=True, exist_ok=True)
    for robot in (kr120(), kr6()):
        write(*robot, out)
        print("wrote", out / f"{robot[0]}.urdf")
