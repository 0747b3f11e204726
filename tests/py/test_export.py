"""gco export: ROS 2 bag (read back by rosbags' reader), ROS 2 YAML (checked against the
message definitions of rosbags' type store), KUKA KRL (parsed back), CSV; bad input; the KRL
sign convention against KUKA's documented axis conventions."""

import math
import re
import xml.etree.ElementTree as ET
import subprocess
import sys

import numpy as np
import pytest

import gco
from gco.demos import default_bundle, load_demonstrations
from gco.skill import learn, planner_options
from gco.starts import phase2_starts
from gco.planfile import load_plan, plan_record, save_plan
from gco.worksite import load_worksite

from test_cli import ENV

CELL = (2, 5)


@pytest.fixture(scope="module")
def plan_file(tmp_path_factory):
    """An approved GCOT plan file, and the same plan unapproved."""
    ws = load_worksite()
    robot = ws.robot()
    skill = learn(load_demonstrations(default_bundle())[(3, 5)], (3, 5))
    start = phase2_starts(ws, CELL, 1, 0)[0]
    plan = gco.Planner(robot, ws.fcl_scene(robot)).plan(
        skill.aligned, start, ws.cell_target(*CELL)[1], planner_options("GCOT", ws, 0))
    assert plan.status == gco.PlanStatus.Ok
    d = tmp_path_factory.mktemp("plans")
    ok = save_plan(d / "plan.json", plan_record(plan, ws, CELL, start, robot=robot,
                                                extra=dict(approved=True)))
    no = save_plan(d / "unapproved.npz", plan_record(plan, ws, CELL, start, robot=robot))
    return ok, no


def gco_export(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "gco.cli", "export", *map(str, args)], env=ENV,
                          capture_output=True, text=True, timeout=120, cwd=cwd)


def test_bag_read_back_by_rosbags(plan_file, tmp_path):
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    out = tmp_path / "plan_bag"
    r = gco_export(plan_file[0], "--format", "ros2-bag", "--out", out)
    assert r.returncode == 0, r.stderr
    rec = load_plan(plan_file[0])
    ts = get_typestore(Stores.ROS2_HUMBLE)
    with Reader(out) as reader:
        conns = [c for c in reader.connections if c.topic == "/joint_trajectory"]
        assert len(conns) == 1 and conns[0].msgtype == "trajectory_msgs/msg/JointTrajectory"
        msgs = [ts.deserialize_cdr(raw, c.msgtype) for c, _, raw in reader.messages(connections=conns)]
    assert len(msgs) == 1
    msg = msgs[0]
    urdf_names = [j.attrib["name"] for j in ET.parse(load_worksite().urdf).getroot().iter("joint")
                  if j.attrib["type"] == "revolute"]
    assert list(msg.joint_names) == urdf_names
    tr = rec.trajectory
    assert len(msg.points) == len(tr.time)
    pos = np.array([p.positions for p in msg.points])
    t = np.array([p.time_from_start.sec + p.time_from_start.nanosec * 1e-9 for p in msg.points])
    assert np.abs(pos - tr.positions).max() <= 1e-9
    assert np.abs(t - tr.time).max() <= 1e-6
    vel = np.array([p.velocities for p in msg.points])
    assert np.abs(vel - tr.velocities).max() <= 1e-9


def test_yaml_message_and_goal(plan_file, tmp_path):
    from rosbags.typesys import Stores, get_typestore
    from ruamel.yaml import YAML  # rosbags' own YAML library: an independent parser

    out = tmp_path / "traj.yaml"
    r = gco_export(plan_file[0], "--format", "ros2-yaml", "--out", out)
    assert r.returncode == 0, r.stderr
    rec = load_plan(plan_file[0])
    msg = YAML(typ="safe").load(out.read_text())
    goal = YAML(typ="safe").load((tmp_path / "traj.goal.yaml").read_text())
    ts = get_typestore(Stores.ROS2_HUMBLE)
    point_fields = set(ts.types["trajectory_msgs/msg/JointTrajectoryPoint"].__dataclass_fields__)
    for m in (msg, goal["trajectory"]):
        assert set(m) <= set(ts.types["trajectory_msgs/msg/JointTrajectory"].__dataclass_fields__)
        assert set(m["points"][0]) <= point_fields
        assert m["joint_names"] == rec.joint_names
        pos = np.array([p["positions"] for p in m["points"]])
        t = np.array([p["time_from_start"]["sec"] + p["time_from_start"]["nanosec"] * 1e-9
                      for p in m["points"]])
        assert np.abs(pos - rec.trajectory.positions).max() <= 1e-12
        assert np.abs(t - rec.trajectory.time).max() <= 1e-6
    assert set(goal) <= {"trajectory", "multi_dof_trajectory", "path_tolerance",
                         "component_path_tolerance", "goal_tolerance",
                         "component_goal_tolerance", "goal_time_tolerance"}


def test_csv(plan_file, tmp_path):
    out = tmp_path / "traj.csv"
    assert gco_export(plan_file[0], "--format", "csv", "--out", out).returncode == 0
    rec = load_plan(plan_file[0])
    header = out.read_text().splitlines()[0].split(",")
    assert header == ["time"] + rec.joint_names
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    np.testing.assert_array_equal(data[:, 0], rec.trajectory.time)
    np.testing.assert_array_equal(data[:, 1:], rec.trajectory.positions)


AXIS = re.compile(r"DECL E6AXIS (XP\d+)=\{([^}]*)\}")


def parse_krl(src, dat):
    """The .dat's axis declarations and frames, the .src's motions in order with their
    WITH (or preceding) $VEL_AXIS / $ACC_AXIS values."""
    points = {}
    for name, body in AXIS.findall(dat):
        vals = dict(kv.split() for kv in body.split(","))
        points[name] = np.array([float(vals[f"A{i}"]) for i in range(1, 7)])
    frames = {m[0]: dict(kv.split() for kv in m[1].split(","))
              for m in re.findall(r"DECL FRAME (\w+)=\{([^}]*)\}", dat)}
    motions, vel, acc = [], {}, {}
    for line in src.splitlines():
        line = line.split(";")[0].strip()
        for k, v in re.findall(r"\$VEL_AXIS\[(\d)\]=(\d+)", line):
            vel[int(k)] = int(v)
        for k, v in re.findall(r"\$ACC_AXIS\[(\d)\]=(\d+)", line):
            acc[int(k)] = int(v)
        m = re.match(r"(SPTP|PTP) (XP\d+)(.*)", line)
        if m:
            motions.append((m.group(1), m.group(2), dict(vel), dict(acc),
                            "C_SPL" in m.group(3) or "C_PTP" in m.group(3)))
    return points, frames, motions


@pytest.mark.parametrize("motion", ("SPTP", "PTP"))
def test_krl_parsed_back(plan_file, tmp_path, motion):
    out = tmp_path / "tile_2_5.src"
    r = gco_export(plan_file[0], "--format", "krl", "--out", out, "--krl-motion", motion)
    assert r.returncode == 0, r.stderr
    assert "max deviation" in r.stdout
    src, dat = out.read_text(), out.with_suffix(".dat").read_text()
    assert re.search(r"^DEF tile_2_5\( \)", src, re.M) and re.search(r"^DEFDAT tile_2_5", dat, re.M)
    assert src.rstrip().endswith("END") and dat.rstrip().endswith("ENDDAT")
    points, frames, motions = parse_krl(src, dat)
    rec = load_plan(plan_file[0])
    q = np.degrees(rec.trajectory.positions)
    # a PTP to the start, then the path; every motion but the last approximated
    assert motions[0][:2] == ("PTP", "XP1")
    assert all(m[0] == motion for m in motions[1:])
    assert [m[4] for m in motions[1:]] == [True] * (len(motions) - 2) + [False]
    seq = np.array([points[m[1]] for m in motions])
    assert np.abs(seq[0] - q[0]).max() <= 1e-3 and np.abs(seq[-1] - q[-1]).max() <= 1e-3
    ws = load_worksite()
    robot = ws.robot()
    lo, hi = np.degrees(robot.lower_limits), np.degrees(robot.upper_limits)
    assert np.all(seq >= lo) and np.all(seq <= hi)
    # thinned, and every kept point is a waypoint of the plan
    assert 10 < len(seq) < len(q) / 5
    assert all(np.abs(q - p).max(axis=1).min() < 1e-5 for p in seq)
    # the percentages: 1-100, the path's at least as fast as the approach
    for _, _, vel, acc, _ in motions[1:]:
        assert set(vel) == set(acc) == set(range(1, 7))
        assert all(1 <= v <= 100 for v in list(vel.values()) + list(acc.values()))
    # the reported deviation is that of the chord path through the kept points
    dev = float(re.search(r"max deviation ([\d.]+) deg", dat).group(1))
    t = rec.trajectory.time
    kept = [int(np.abs(q - p).max(axis=1).argmin()) for p in seq]
    chord = np.column_stack([np.interp(t, t[kept], q[kept, j]) for j in range(6)])
    assert dev == pytest.approx(np.abs(chord - q).max(), abs=1e-3)
    # the tool: the tcp 200 mm along tool0's z; the machine data are the URDF's, in deg/s
    assert float(frames["GCO_TOOL"]["Z"]) == pytest.approx(200.0)
    assert float(frames["GCO_TOOL"]["X"]) == pytest.approx(0.0, abs=1e-6)
    assert f"{math.degrees(robot.velocity_limits[0]):.3f} deg/s" in dat


def test_krl_percentages_follow_the_timing(plan_file, tmp_path):
    """At half the machine-data maxima the path needs twice the percentages (capped at 100)."""
    from gco.export import write_krl

    rec = load_plan(plan_file[0])
    a = write_krl(rec, tmp_path / "a.src")
    lim = rec.trajectory.limits
    b = write_krl(rec, tmp_path / "b.src", max_velocity=lim.velocity * 2,
                  max_acceleration=lim.acceleration * 2)
    _, _, ma = parse_krl((tmp_path / "a.src").read_text(), (tmp_path / "a.dat").read_text())
    _, _, mb = parse_krl((tmp_path / "b.src").read_text(), (tmp_path / "b.dat").read_text())
    va = np.array([m[2][1] for m in ma[1:]])
    vb = np.array([m[2][1] for m in mb[1:]])
    assert np.all(np.abs(vb - np.ceil(va / 2)) <= 1)
    # the timing runs at a limit somewhere (it is near time-optimal), so some motion needs ~100 %
    aa = np.array([m[3][1] for m in ma[1:]])
    assert max(va.max(), aa.max()) >= 95
    assert a.report["kept"] == b.report["kept"]
    # without the shortest-motion rule the chord keeps within the tolerance, with more points
    c = write_krl(rec, tmp_path / "c.src", tolerance_deg=0.02, min_motion_s=0.0)
    assert c.report["deviation_deg"] <= 0.02 + 1e-9 and c.report["kept"] > a.report["kept"]


def test_kuka_sign_convention_on_the_urdf():
    """A_i = degrees(q_i), no offsets: KUKA's HOME {0, -90, 90, 0, 0, 0} is the upper arm
    vertical and the forearm horizontal, pointing forward (+x of the base), and a positive A1
    turns the arm clockwise seen from above (toward -y)."""
    ws = load_worksite()
    base = gco.Robot.from_urdf_file(str(ws.urdf), "base_link", "link_3")
    wrist = gco.Robot.from_urdf_file(str(ws.urdf), "base_link", "link_5")
    home = np.radians([0, -90, 90, 0, 0, 0])
    elbow = np.asarray(base.forward_kinematics(home[:3]))[:3]
    shoulder = np.array([0.35, 0, 0.675])
    np.testing.assert_allclose(elbow - shoulder, [0, 0, 1.15], atol=1e-12)  # upper arm vertical
    w = np.asarray(wrist.forward_kinematics(home[:5]))[:3]
    assert w[0] > elbow[0] + 0.9 and abs(w[2] - elbow[2]) < 0.05         # forearm forward
    turned = np.asarray(wrist.forward_kinematics(np.radians([10, -90, 90, 0, 0])))[:3]
    assert turned[1] < -0.1 and turned[0] > 0  # +A1: clockwise from above


@pytest.mark.parametrize("args, word", [
    (("--format", "step"), "invalid choice: 'step'"),
    (("--format", "csv"), "not approved"),
])
def test_bad_input_exits_2_with_one_line(plan_file, tmp_path, args, word):
    r = gco_export(plan_file[1], *args, "--out", tmp_path / "x.csv")
    assert r.returncode == 2 and word in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr
    assert not (tmp_path / "x.csv").exists()


def test_forced_export_of_an_unapproved_plan_and_a_plan_without_trajectory(plan_file, tmp_path):
    import json

    r = gco_export(plan_file[1], "--format", "csv", "--out", tmp_path / "x.csv", "--force")
    assert r.returncode == 0 and (tmp_path / "x.csv").is_file()
    rec = json.loads(plan_file[0].read_text())
    del rec["trajectory"]
    old = tmp_path / "old.json"
    old.write_text(json.dumps(rec))
    r = gco_export(old, "--format", "krl", "--out", tmp_path / "x.src")
    assert r.returncode == 2 and "changed after it was approved" in r.stderr
    r = gco_export(old, "--format", "krl", "--out", tmp_path / "x.src", "--force")
    assert r.returncode == 2 and "no trajectory" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
