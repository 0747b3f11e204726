"""The cycle of one cell (gco.cycle): feed, grip, lift, OMPL transfer, skill, release, retract,
transfer back. Truths: a hand computation of $LOAD, a dense brute-force re-check of every
transfer with single configuration checks, the stated distances and stops, the exported files
read back with rosbags and a KRL parser of our own, and PyBullet seating the tile."""

import math
import re

import numpy as np
import pytest

import gco
from gco.cli import main
from gco.cycle import PARTS, payload, retimed
from gco.planfile import load_plan
from gco.timing import limit_violation
from gco.worksite import load_worksite

CELL = (2, 5)


@pytest.fixture(scope="module")
def cycle_plan(tmp_path_factory):
    d = tmp_path_factory.mktemp("cycle")
    out = d / "plan.json"
    assert main(["plan", "--cell", "2,5", "--out", str(out), "--approve", "yes"]) == 0
    return out, load_plan(out)


def test_load_is_the_hand_computation():
    """Tool 8 kg at z 0.10 m, tile 1.6 kg, 0.595 x 0.595 x 0.015 m, its underside on the tcp
    0.2 m out of the flange: the combined mass, centre and parallel-axis moments by hand."""
    ws = load_worksite()
    tcp = np.array([0, 0, 0.2, 0, 0, 0, 1.0])
    m, com, J = payload(ws.tool, ws.tile_size, ws.tile_mass, tcp)
    assert m == pytest.approx(9.6)
    z = (8.0 * 0.10 + 1.6 * (0.2 + 0.0075)) / 9.6
    assert com == pytest.approx([0.0, 0.0, z], abs=1e-12)
    tile_x = 1.6 / 12 * (0.595**2 + 0.015**2)
    tile_z = 1.6 / 12 * (2 * 0.595**2)
    jx = 0.06 + 8.0 * (0.10 - z) ** 2 + tile_x + 1.6 * (0.2075 - z) ** 2
    assert J == pytest.approx([jx, jx, 0.03 + tile_z], rel=1e-12)
    # without the tile: the tool's own
    m0, c0, j0 = payload(ws.tool, ws.tile_size, ws.tile_mass, tcp, with_tile=False)
    assert m0 == 8.0 and list(c0) == [0, 0, 0.1] and list(j0) == [0.06, 0.06, 0.03]


def test_the_cycle_is_its_parts_in_order_and_starts_where_it_ends(cycle_plan):
    path, rec = cycle_plan
    tr = rec.trajectory
    names = [p["name"] for p in tr.part_list]
    assert names == [p for p in PARTS if p not in ("grip", "release")]
    t, q = tr.time, tr.positions
    assert np.all(np.diff(t) > 0) and limit_violation(tr) == ""
    np.testing.assert_array_equal(q[0], q[-1])  # under the feed again: cycles repeat
    ws = load_worksite()
    parts = {p["name"]: p for p in tr.part_list}
    stops = {a["name"]: t[b["first"]] - t[a["last"]] for a, b in zip(tr.part_list, tr.part_list[1:])}
    assert stops["approach"] == pytest.approx(ws.tool.grip)
    assert stops["skill"] == pytest.approx(ws.tool.settle)
    assert rec.cycle["cycle_s"] == pytest.approx(t[-1])
    assert rec.cycle["cycle_s"] <= 25.0  # the aim at the declared limits
    # the skill part is the plan's joint path
    sk = parts["skill"]
    np.testing.assert_allclose(q[sk["first"]], rec.joints[0], atol=0)
    robot = ws.robot()
    # the retract goes down the seat's normal by the stated distance
    r = parts["retract"]
    a, b = robot.forward_kinematics(q[r["first"]]), robot.forward_kinematics(q[r["last"]])
    assert b[2] - a[2] == pytest.approx(-ws.tool.retract, abs=1e-6)
    assert np.hypot(*(b[:2] - a[:2])) < 1e-6
    # the grip is at the feed, in the skill's configuration (signs of a3 and a5)
    grip = robot.forward_kinematics(q[parts["approach"]["last"]])
    np.testing.assert_allclose(grip[:3], ws.feed.grip_pose(ws.base_pose)[:3], atol=1e-6)
    g = q[parts["approach"]["last"]]
    assert np.sign(g[2]) == np.sign(rec.joints[0][2]) and np.sign(g[4]) == np.sign(rec.joints[0][4])


def _dense(q, step):
    out = [q[0]]
    for a, b in zip(q[:-1], q[1:]):
        n = max(1, int(math.ceil(np.abs(b - a).max() / step)))
        out += [a + (b - a) * (k / n) for k in range(1, n + 1)]
    return out


def test_transfers_are_clear_at_every_dense_sample(cycle_plan):
    """The brute force: every configuration 2 mrad apart along each transfer, one check each,
    in the scene of that part (tile on the tool in, the seated tile an obstacle out)."""
    from gco.cycle import cycle_scene

    path, rec = cycle_plan
    ws = load_worksite()
    robot = ws.robot()
    tr = rec.trajectory
    parts = {p["name"]: p for p in tr.part_list}
    seat = ws.cell_target(*CELL)[0]
    scenes = {"transfer_in": cycle_scene(ws, robot, True),
              "transfer_out": cycle_scene(ws, robot, False, seated=seat, feed_tile=True)}
    for name, scene in scenes.items():
        p = parts[name]
        samples = _dense(tr.positions[p["first"]:p["last"] + 1], 0.002)
        assert len(samples) > 100
        hits = [i for i, q in enumerate(samples) if scene.check_configuration(q) is not None]
        assert hits == [], f"{name}: {len(hits)} samples collide"


def test_transfers_are_reproducible_from_the_seed():
    from gco.cycle import cycle_scene

    ws = load_worksite()
    robot = ws.robot()
    scene = cycle_scene(ws, robot, True)
    a = np.array([-2.79, -1.49, 1.74, 0.0, -1.82, 0.0])
    b = np.array([0.6, -1.3, 1.8, 0.0, -2.0, -1.2])
    runs = [np.asarray(gco.plan_transfer(scene, robot, a, b, gco.TransferOptions(seed=s)).path)
            for s in (5, 6, 5)]
    assert runs[0].shape == runs[2].shape and np.array_equal(runs[0], runs[2])


def test_the_speed_scaled_trajectory_takes_1_over_s_and_stays_within_limits(cycle_plan):
    path, rec = cycle_plan
    tr = rec.trajectory
    for s in (0.5, 0.25):
        slow = retimed(tr, tr.limits, s)
        assert slow.duration == pytest.approx(tr.duration / s, rel=1e-9)
        np.testing.assert_array_equal(slow.positions, tr.positions)
        assert limit_violation(slow) == ""
        assert np.abs(slow.velocities).max() == pytest.approx(s * np.abs(tr.velocities).max(), rel=1e-9)


def test_bag_and_krl_of_the_whole_cycle_read_back(cycle_plan, tmp_path):
    from rosbags.highlevel import AnyReader

    path, rec = cycle_plan
    tr = rec.trajectory
    assert main(["export", str(path), "--format", "ros2-bag", "--out", str(tmp_path / "bag")]) == 0
    with AnyReader([tmp_path / "bag"]) as reader:
        (conn,) = reader.connections
        (_, _, raw), = list(reader.messages(connections=[conn]))
        msg = reader.deserialize(raw, conn.msgtype)
    q = np.array([p.positions for p in msg.points])
    t = np.array([p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec for p in msg.points])
    np.testing.assert_array_equal(q, tr.positions)
    np.testing.assert_allclose(t, tr.time, atol=1e-9)
    # KRL: the points and their times, the I/O in the cycle's order
    src = tmp_path / "Tile_2_5.src"
    assert main(["export", str(path), "--format", "krl", "--out", str(src)]) == 0
    text, dat = src.read_text(), src.with_suffix(".dat").read_text()
    points = {int(k): np.array([float(v) for v in re.findall(r"A\d ([-\d.]+)", body)][:6])
              for k, body in re.findall(r"DECL E6AXIS XP(\d+)=\{([^}]*)\}", dat)}
    times = {int(k): float(v) for k, v in re.findall(r"GCO_T\[(\d+)\]=([-\d.]+)", dat)}
    assert len(points) == len(times) > 20
    for k, p in points.items():
        i = int(np.argmin(np.abs(tr.time - times[k])))
        assert abs(tr.time[i] - times[k]) < 1e-6
        np.testing.assert_allclose(p, np.degrees(tr.positions[i]), atol=1e-5)
    order = [m for m in re.findall(r"^(\$OUT\[1\]=\w+|\$LOAD=\w+|; \w+)$", text, re.M)]
    i_on, i_off = order.index("$OUT[1]=TRUE"), order.index("$OUT[1]=FALSE")
    assert order.index("; approach") < i_on < order.index("$LOAD=GCO_LOAD_TILE") \
        < order.index("; lift") < order.index("; skill") < i_off < order.index("; retract")
    assert "DECL LOAD GCO_LOAD_TILE={M 9.6000" in dat


@pytest.mark.slow
def test_pybullet_plays_the_whole_cycle_and_seats_the_tile(cycle_plan, capsys):
    path, rec = cycle_plan
    assert main(["execute", str(path)]) == 0
    out = capsys.readouterr().out
    assert "outcome: success" in out and f"{rec.trajectory.duration:.2f} s" in out


def test_move_to_start_from_a_joint_state(cycle_plan, tmp_path):
    path, rec = cycle_plan
    out = tmp_path / "t.csv"
    assert main(["export", str(path), "--format", "csv", "--out", str(out),
                 "--from-joints", "0,-1.57,1.57,0,0.5,0", "--speed-scale", "0.5"]) == 0
    rows = np.loadtxt(out, delimiter=",", skiprows=1)
    np.testing.assert_allclose(rows[0, 1:], [0, -1.57, 1.57, 0, 0.5, 0], atol=0)
    assert np.all(np.diff(rows[:, 0]) > 0)
    assert rows[-1, 0] > 2 * rec.trajectory.duration
    # the plan's points follow the move, unchanged
    k = len(rows) - len(rec.trajectory.time)
    np.testing.assert_array_equal(rows[k:, 1:], rec.trajectory.positions)
    # a state in collision with the grid is refused with one line
    assert main(["export", str(path), "--format", "csv", "--out", str(out),
                 "--from-joints", "9,0,0,0,0,0"]) == 2
    assert main(["export", str(path), "--format", "krl", "--out", str(tmp_path / "a.src"),
                 "--speed-scale", "0.5"]) == 2


def test_the_feed_turns_with_a_moved_and_turned_base(tmp_path):
    """The feed is declared in the base frame: with the base moved and turned by 30 degrees the
    grip is found in the skill's configuration and the cycle plans (a1 measured from the
    base's x, not the world's)."""
    from gco.cycle import plan_cycle
    from gco.demos import default_bundle, load_demonstrations
    from gco.skill import learn, planner_options
    from gco.starts import phase2_starts
    from gco.worksite import DEFAULT_SCENE

    text = DEFAULT_SCENE.read_text().replace('"../urdf/', f'"{DEFAULT_SCENE.parents[1]}/urdf/')
    text = text.replace("base_position = [0.0, 0.0, 0.60]", "base_position = [0.4, 0.3, 0.60]")
    text = text.replace("base_yaw = 0.0", "base_yaw = 30.0")
    (tmp_path / "turned.toml").write_text(text)
    ws = load_worksite(tmp_path / "turned.toml")
    robot = ws.robot()
    raw = load_demonstrations(default_bundle())
    skill_cell = ws.skill_choice(*CELL).cell
    planner = gco.Planner(robot, ws.fcl_scene(robot))
    start = phase2_starts(ws, CELL, 1, 0, planner=planner)[0]
    plan = planner.plan(learn(raw[skill_cell], skill_cell).aligned, start,
                        ws.cell_target(*CELL)[1], planner_options("GCOT", ws, 0))
    assert plan.status == gco.PlanStatus.Ok
    c = plan_cycle(ws, robot, np.asarray(plan.joints), CELL)
    grip = robot.forward_kinematics(c.parts["approach"][-1])
    np.testing.assert_allclose(grip[:3], ws.feed.grip_pose(ws.base_pose)[:3], atol=1e-6)
    assert all(t.ok() for t in c.transfers.values())
