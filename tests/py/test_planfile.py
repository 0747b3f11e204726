"""Plan files (format 2): poses are FK(joints) for every method, the trajectory, the frames,
the version check, JSON and NPZ alike.

Independent truths: PyBullet's own forward kinematics of the URDF for the poses, the limits
read from the URDF text itself for the trajectory, hand-made files for the version check."""

import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import gco
from gco.demos import default_bundle, load_demonstrations
from gco.skill import learn, planner_options
from gco.starts import phase1_starts, phase2_starts
from gco.planfile import FORMAT, FORMAT_VERSION, load_plan, plan_record, save_plan
from gco.worksite import load_worksite

RAW = load_demonstrations(default_bundle())
SKILL_CELL = (3, 5)
METHODS = ("GC", "GCO", "GCO-1", "GCO-near", "GCO-every", "GCT", "GCOT")


@pytest.fixture(scope="module")
def site():
    ws = load_worksite()
    robot = ws.robot()
    return ws, robot, gco.Planner(robot, ws.fcl_scene(robot)), learn(RAW[SKILL_CELL], SKILL_CELL)


@pytest.fixture(scope="module")
def bullet(site):
    import pybullet as p

    ws = site[0]
    cid = p.connect(p.DIRECT)
    body = p.loadURDF(str(ws.urdf), list(ws.base_pose[:3]), list(ws.base_pose[3:]),
                      useFixedBase=True, physicsClientId=cid)
    joints, tcp = [], None
    for j in range(p.getNumJoints(body, physicsClientId=cid)):
        info = p.getJointInfo(body, j, physicsClientId=cid)
        if info[2] == p.JOINT_REVOLUTE:
            joints.append(j)
        if info[12].decode() == "tcp":
            tcp = j

    def fk(q):
        for j, v in zip(joints, q):
            p.resetJointState(body, j, float(v), physicsClientId=cid)
        st = p.getLinkState(body, tcp, computeForwardKinematics=True, physicsClientId=cid)
        return np.array(list(st[4]) + list(st[5]))

    yield fk
    p.disconnect(cid)


def _plan(site, method, seed=0):
    ws, _, planner, skill = site
    if method.startswith(("GCT", "GCOT")):
        cell = (2, 5)
        start = phase2_starts(ws, cell, 1, seed)[0]
    else:
        cell = SKILL_CELL
        start = phase1_starts(skill, 1, seed)[0]
    _, target = ws.cell_target(*cell)
    aligned = skill.aligned
    return planner.plan(aligned, start, target, planner_options(method, ws, seed)), cell, start


def _angle(a, b):
    """Rotation angle between unit quaternions (rows), sign-invariant."""
    d = np.minimum(np.linalg.norm(a - b, axis=-1), np.linalg.norm(a + b, axis=-1))
    return 4 * np.arcsin(np.clip(d / 2, 0, 1))


@pytest.mark.parametrize("method", METHODS)
def test_poses_are_the_forward_kinematics_of_the_joints(site, bullet, method, tmp_path):
    ws, robot, _, _ = site
    plan, cell, start = _plan(site, method)
    rec = load_plan(save_plan(tmp_path / "p.npz", plan_record(plan, ws, cell, start, robot=robot)))
    assert rec.frame == "tcp" and rec.reference_frame == "world"
    assert len(rec.poses) == len(rec.joints) > 100
    for i in np.linspace(0, len(rec.joints) - 1, 25).astype(int):
        truth = bullet(rec.joints[i])
        np.testing.assert_allclose(rec.poses[i][:3], truth[:3], atol=1e-6)
        q, t = rec.poses[i][3:], truth[3:]
        assert min(np.abs(q - t).max(), np.abs(q + t).max()) < 1e-6


def test_position_only_plans_no_longer_write_the_start_orientation(site):
    """GC's IK targets keep the start orientation, which the robot does not reach (what
    format 1 wrote): the file's poses are where the tool really is."""
    ws, robot, _, _ = site
    plan, cell, start = _plan(site, "GC")
    rec = plan_record(plan, ws, cell, start, robot=robot)
    targets = np.asarray(plan.poses)
    assert np.degrees(_angle(targets[:, 3:], rec.poses[:, 3:])).max() > 10
    np.testing.assert_allclose(targets[:, :3], rec.poses[:, :3], atol=2e-3)  # positions agree


@pytest.mark.parametrize("ext", (".json", ".npz"))
def test_trajectory_round_trip_and_limits_from_the_urdf(site, tmp_path, ext):
    ws, robot, _, _ = site
    plan, cell, start = _plan(site, "GCOT")
    assert plan.status == gco.PlanStatus.Ok
    rec = plan_record(plan, ws, cell, start, robot=robot)
    back = load_plan(save_plan(tmp_path / f"p{ext}", rec))
    tr = back.trajectory
    for k in ("time", "positions", "velocities", "accelerations"):
        np.testing.assert_array_equal(getattr(tr, k), getattr(rec.trajectory, k))
    np.testing.assert_array_equal(tr.positions, back.joints)
    # the limits are the URDF's own numbers (read here with another parser)
    root = ET.parse(ws.urdf).getroot()
    vel = {j.get("name"): float(j.find("limit").get("velocity")) for j in root.iter("joint")
           if j.get("type") == "revolute"}
    acc = {e.get("joint"): float(e.get("acceleration")) for e in root.find("gco")}
    assert tr.limits.joint_names == back.joint_names == list(vel)
    np.testing.assert_allclose(tr.limits.velocity, [vel[n] for n in vel], rtol=1e-12)
    np.testing.assert_allclose(tr.limits.acceleration, [acc[n] for n in vel], rtol=1e-12)
    # within them, at rest at both ends; at each waypoint the velocity lies between those of
    # its two segments (positions over time) and the acceleration is their change
    assert np.all(np.abs(tr.velocities) <= tr.limits.velocity * (1 + 1e-6))
    assert np.all(np.abs(tr.accelerations) <= tr.limits.acceleration * (1 + 1e-6))
    assert not tr.velocities[0].any() and not tr.velocities[-1].any()
    dt = np.diff(tr.time)
    assert np.all(dt > 0)
    seg = np.diff(tr.positions, axis=0) / dt[:, None]
    vl, vr, v = seg[:-1], seg[1:], tr.velocities[1:-1]
    assert np.all(v >= np.minimum(vl, vr) - 1e-9) and np.all(v <= np.maximum(vl, vr) + 1e-9)
    span = (dt[:-1] + dt[1:]) / 2
    np.testing.assert_allclose(tr.accelerations[1:-1], (vr - vl) / span[:, None], atol=1e-6)
    assert back.base_pose == pytest.approx(list(ws.base_pose))


def test_a_plan_that_is_not_clear_has_no_trajectory(site):
    from gco.worksite import DEFAULT_CLEARANCE, SCENES_DIR

    ws = load_worksite(SCENES_DIR / "cable_tray.toml")
    robot = ws.robot()
    planner = gco.Planner(robot, ws.fcl_scene(robot, clearance=DEFAULT_CLEARANCE))
    start = phase2_starts(ws, (2, 5), 1, 0)[0]
    skill = site[3]
    plan = planner.plan(skill.aligned, start, ws.cell_target(2, 5)[1], planner_options("GCOT", ws, 0))
    assert plan.status == gco.PlanStatus.Collision
    assert plan_record(plan, ws, (2, 5), start, robot=robot).trajectory is None


@pytest.mark.parametrize("fmt, word", [("gco-plan-1", "older"), (f"gco-plan-{FORMAT_VERSION + 1}", "newer")])
def test_other_versions_are_refused_with_re_plan(tmp_path, fmt, word, capsys):
    from gco import cli

    path = tmp_path / "old.json"
    path.write_text(json.dumps({"format": fmt, "joints": [[0.0] * 6] * 2,
                                "poses": [[0.0] * 7] * 2, "cell": [2, 5], "scene": "x"}))
    with pytest.raises(ValueError, match=f"{word}.*re-plan"):
        load_plan(path)
    assert cli.main(["execute", str(path), "--force"]) == 2
    err = capsys.readouterr().err
    assert "re-plan" in err and len(err.strip().splitlines()) == 1
    assert FORMAT == f"gco-plan-{FORMAT_VERSION}" and FORMAT_VERSION >= 2


def test_a_malformed_trajectory_is_named(site, tmp_path):
    ws, robot, _, _ = site
    plan, cell, start = _plan(site, "GCOT")
    path = save_plan(tmp_path / "p.json", plan_record(plan, ws, cell, start, robot=robot))
    rec = json.loads(path.read_text())
    rec["trajectory"]["velocities"][3][0] = None
    path.write_text(json.dumps(rec))
    with pytest.raises(ValueError, match="trajectory.velocities"):
        load_plan(path)
