"""gco.Robot against PyBullet's own forward kinematics of the same URDF, and its input checks."""

from __future__ import annotations

import copy
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pybullet as p
import pytest

import gco

ROOT = Path(__file__).resolve().parents[2]
URDF_DIR = ROOT / "assets" / "urdf"
ROBOTS = ["kuka_kr120r2500pro.urdf", "kuka_kr6r900sixx.urdf"]


def quat_angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Rotation angle between unit quaternions (x, y, z, w), sign-invariant, row-wise.

    From the chord |a - b| = 2 sin(theta / 4): accurate for small angles, unlike arccos.
    """
    a, b = np.atleast_2d(a), np.atleast_2d(b)
    chord = np.minimum(np.linalg.norm(a - b, axis=1), np.linalg.norm(a + b, axis=1))
    return 4.0 * np.arcsin(np.clip(chord / 2.0, 0.0, 1.0))


@pytest.fixture(scope="module")
def bullet():
    client = p.connect(p.DIRECT)
    yield client
    p.disconnect(client)


class Loaded:
    def __init__(self, urdf: str, client: int):
        self.path = str(URDF_DIR / urdf)
        self.robot = gco.Robot.from_urdf_file(self.path)
        self.client = client
        self.body = p.loadURDF(self.path, useFixedBase=True, physicsClientId=client)
        # URDF joint names -> PyBullet joint indices; link index i is the child of joint i.
        self.joint_index = {}
        self.link_index = {}
        for i in range(p.getNumJoints(self.body, physicsClientId=client)):
            info = p.getJointInfo(self.body, i, physicsClientId=client)
            self.joint_index[info[1].decode()] = i
            self.link_index[info[12].decode()] = i

    def bullet_link_pose(self, q: np.ndarray, link: str) -> np.ndarray:
        for name, value in zip(self.robot.joint_names, q):
            p.resetJointState(self.body, self.joint_index[name], float(value),
                              physicsClientId=self.client)
        state = p.getLinkState(self.body, self.link_index[link], computeForwardKinematics=True,
                               physicsClientId=self.client)
        return np.array([*state[4], *state[5]])  # URDF link frame, not the inertial frame


@pytest.fixture(scope="module", params=ROBOTS)
def loaded(request, bullet):
    return Loaded(request.param, bullet)


def random_configurations(robot: gco.Robot, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(robot.lower_limits, robot.upper_limits, size=(n, robot.dof))


def test_fk_matches_pybullet_on_1000_configurations(loaded):
    qs = random_configurations(loaded.robot, 1000, seed=1)
    ours = loaded.robot.forward_kinematics(qs)
    assert ours.shape == (1000, 7)
    theirs = np.array([loaded.bullet_link_pose(q, "tcp") for q in qs])
    assert np.max(np.linalg.norm(ours[:, :3] - theirs[:, :3], axis=1)) <= 1e-6
    assert np.max(quat_angle(ours[:, 3:], theirs[:, 3:])) <= 1e-6


def test_link_poses_match_pybullet(loaded):
    links = loaded.robot.collision_links()
    for q in random_configurations(loaded.robot, 50, seed=2):
        poses = loaded.robot.link_poses(q)
        assert poses.shape == (len(links), 7)
        for link, pose in zip(links, poses):
            if link == "base_link":
                np.testing.assert_allclose(pose, [0, 0, 0, 0, 0, 0, 1], atol=1e-15)
                continue
            theirs = loaded.bullet_link_pose(q, link)
            assert np.linalg.norm(pose[:3] - theirs[:3]) <= 1e-6, link
            assert quat_angle(pose[3:], theirs[3:])[0] <= 1e-6, link


def test_base_pose_matches_pybullet_base(loaded, bullet):
    pose = np.array([0.5, -1.0, 0.3, *p.getQuaternionFromEuler([0.1, -0.2, 0.7])])
    robot = copy.copy(loaded.robot)
    robot.base_pose = pose
    np.testing.assert_allclose(loaded.robot.base_pose, [0, 0, 0, 0, 0, 0, 1])  # copy is separate
    np.testing.assert_allclose(robot.base_pose, pose, atol=1e-12)
    # PyBullet places the base by its inertial frame (the COM), not by the URDF link frame.
    initial = p.getBasePositionAndOrientation(loaded.body, physicsClientId=bullet)
    dyn = p.getDynamicsInfo(loaded.body, -1, physicsClientId=bullet)
    com_pos, com_orn = p.multiplyTransforms(pose[:3], pose[3:], dyn[3], dyn[4])
    p.resetBasePositionAndOrientation(loaded.body, com_pos, com_orn, physicsClientId=bullet)
    try:
        for q in random_configurations(robot, 100, seed=3):
            ours = robot.forward_kinematics(q)
            theirs = loaded.bullet_link_pose(q, "tcp")
            assert np.linalg.norm(ours[:3] - theirs[:3]) <= 1e-6
            assert quat_angle(ours[3:], theirs[3:])[0] <= 1e-6
    finally:
        p.resetBasePositionAndOrientation(loaded.body, *initial, physicsClientId=bullet)


def test_ik_round_trip_checked_by_pybullet(loaded):
    robot = loaded.robot
    qs = random_configurations(robot, 200, seed=4)
    targets = robot.forward_kinematics(qs)
    solved = 0
    for target in targets:
        r = robot.inverse_kinematics(target)
        assert np.all(r.q >= robot.lower_limits) and np.all(r.q <= robot.upper_limits)
        if not r.ok():
            assert r.status != gco.IkStatus.Converged
            continue
        solved += 1
        reached = loaded.bullet_link_pose(r.q, "tcp")
        assert np.linalg.norm(reached[:3] - target[:3]) <= 1e-6
        assert quat_angle(reached[3:], target[3:])[0] <= 1e-5
    assert solved >= 198


def test_position_only_ignores_orientation(loaded):
    robot = loaded.robot
    rng = np.random.default_rng(5)
    for q in random_configurations(robot, 30, seed=6):
        target = robot.forward_kinematics(q)
        other = target.copy()
        quat = rng.normal(size=4)
        other[3:] = quat / np.linalg.norm(quat)
        a = robot.inverse_kinematics(target, options=gco.IkOptions(orientation_weight=0.0))
        b = robot.inverse_kinematics(other, options=gco.IkOptions(orientation_weight=0.0))
        assert a.ok() and b.ok()
        np.testing.assert_array_equal(a.q, b.q)
        assert np.linalg.norm(robot.forward_kinematics(a.q)[:3] - target[:3]) <= 1e-6


def test_path_ik_returns_arrays(loaded):
    robot = loaded.robot
    s = np.linspace(0.0, 1.0, 200)[:, None]
    q0 = robot.nominal_configuration()
    q0[4] = 0.8  # keep the wrist off its a4/a6 singularity, where the branch is ambiguous
    qs = q0 + 0.3 * np.sin(2 * np.pi * s) * np.array([1, 0.5, -0.5, 0.3, 0.2, 0.4])
    waypoints = robot.forward_kinematics(qs)
    r = robot.inverse_kinematics_path(waypoints, qs[0])
    assert r.ok() and r.first_failure == -1 and len(r) == 200
    assert r.q.shape == (200, robot.dof)
    assert r.position_error.shape == (200,) and r.orientation_error.shape == (200,)
    assert r.converged.dtype == bool and r.converged.all()
    assert all(st == gco.IkStatus.Converged for st in r.status)
    assert np.max(np.abs(r.q - qs)) < 1e-4
    # A bound below the real step size is reported, not hidden.
    tight = robot.inverse_kinematics_path(waypoints, qs[0],
                                          options=gco.IkOptions(max_joint_step=1e-6))
    assert not tight.ok() and tight.first_failure == 1
    assert tight.status[1] == gco.IkStatus.Discontinuity


def test_unreachable_is_reported(loaded):
    r = loaded.robot.inverse_kinematics([20.0, 0.0, 0.0, 0, 0, 0, 1])
    assert r.status == gco.IkStatus.Unreachable and not r.ok() and not r


def test_collision_shapes(loaded):
    shapes = loaded.robot.collision_shapes()
    links = loaded.robot.collision_links()
    assert shapes and links[0] == "base_link"
    assert {s["link"] for s in shapes} == set(links)
    for s in shapes:
        assert s["kind"] in ("box", "cylinder", "sphere")
        assert s["size"].shape == (3,) and s["size"][0] > 0
        assert s["origin"].shape == (7,)


def test_time_parameterize_respects_limits(loaded):
    robot = loaded.robot
    qs = random_configurations(robot, 2, seed=7)
    path = np.linspace(qs[0], qs[1], 500)
    vmax, amax = robot.velocity_limits, 2.0 * robot.velocity_limits
    t = gco.time_parameterize(path, vmax, amax)
    assert t.shape == (500,) and t[0] == 0.0 and np.all(np.diff(t) > 0)
    v = np.diff(path, axis=0) / np.diff(t)[:, None]
    assert np.all(np.abs(v) <= vmax * (1 + 1e-6))
    slow = gco.time_parameterize(path, vmax, amax, velocity_scale=0.5)
    assert slow[-1] == pytest.approx(2 * t[-1], rel=1e-6)


@pytest.mark.parametrize(
    "call, fragment",
    [
        (lambda r: r.forward_kinematics(np.full(6, np.nan)), "non-finite"),
        (lambda r: r.forward_kinematics(np.zeros(5)), "length 6"),
        (lambda r: r.forward_kinematics(np.zeros((4, 5))), "(N, 6)"),
        (lambda r: r.forward_kinematics("abc"), "q"),
        (lambda r: r.inverse_kinematics([1, 0, 1, 0, 0, 0, 2.0]), "non-unit"),
        (lambda r: r.inverse_kinematics([1, 0, 1, 0, 0, 0]), "7 numbers"),
        (lambda r: r.inverse_kinematics([np.nan, 0, 1, 0, 0, 0, 1]), "non-finite"),
        (lambda r: r.inverse_kinematics([1, 0, 1, 0, 0, 0, 1], np.zeros(3)), "seed"),
        (lambda r: r.inverse_kinematics([1, 0, 1, 0, 0, 0, 1],
                                        options=gco.IkOptions(max_iterations=0)), "max_iterations"),
        (lambda r: r.inverse_kinematics_path(np.zeros((3, 6))), "waypoints"),
        (lambda r: r.inverse_kinematics_path([[1, 0, 1, 0, 0, 0, 3]]), "non-unit"),
        (lambda r: r.link_poses(np.zeros(7)), "length 6"),
        (lambda r: setattr(r, "base_pose", [0, 0, 0, 0, 0, 0, 5]), "non-unit"),
        (lambda r: gco.time_parameterize(np.zeros((3, 6)), np.ones(5), np.ones(6)), "velocity_limits"),
        (lambda r: gco.time_parameterize(np.zeros((3, 2)), [1, 0], [1, 1]), "velocity limit"),
    ],
)
def test_bad_inputs_raise_value_error(loaded, call, fragment):
    robot = copy.copy(loaded.robot)
    with pytest.raises(ValueError, match=None) as info:
        call(robot)
    assert fragment in str(info.value), str(info.value)


def test_bad_urdf_raise_value_error(loaded):
    with pytest.raises(ValueError, match="not found"):
        gco.Robot.from_urdf_file("/no/such/robot.urdf")
    with pytest.raises(ValueError, match="malformed"):
        gco.Robot.from_urdf_string("<robot name='broken'><link name='a'>")
    with pytest.raises(ValueError, match="no_such_link"):
        gco.Robot.from_urdf_file(loaded.path, "no_such_link")
    with pytest.raises(ValueError, match="missing_tip"):
        gco.Robot.from_urdf_file(loaded.path, "base_link", "missing_tip")
    with pytest.raises(ValueError, match="no movable joints"):
        gco.Robot.from_urdf_file(loaded.path, "flange", "tool0")


# urdfdom rejects it, and says why only through console_bridge (on stderr, by default).
NO_LIMITS_URDF = ("<robot name='x'><link name='base_link'/><link name='tcp'/>"
                  "<joint name='elbow' type='revolute'><parent link='base_link'/>"
                  "<child link='tcp'/><axis xyz='0 0 1'/></joint></robot>")
NO_LIMITS_REASON = "Joint [elbow] is of type REVOLUTE but it does not specify limits"


def test_a_malformed_urdf_carries_urdfdoms_reason_and_prints_nothing(tmp_path, capfd):
    path = tmp_path / "broken.urdf"
    path.write_text(NO_LIMITS_URDF)
    with pytest.raises(ValueError) as from_file:
        gco.Robot.from_urdf_file(str(path))
    with pytest.raises(ValueError) as from_string:
        gco.Robot.from_urdf_string(NO_LIMITS_URDF)
    with pytest.raises(ValueError, match="malformed URDF: urdfdom: ") as not_xml:
        gco.Robot.from_urdf_string("<robot name='x'><link")
    out, err = capfd.readouterr()
    assert (out, err) == ("", ""), "urdfdom printed instead of the exception"
    for info in (from_file, from_string):
        assert NO_LIMITS_REASON in str(info.value)
    assert str(path) in str(from_file.value)
    for info in (from_file, from_string, not_xml):
        assert "\n" not in str(info.value)


def test_check_scene_on_a_broken_urdf_is_one_line_and_exit_2(tmp_path):
    """The default scene copied next to a broken URDF (the scene's urdf key is relative to it)."""
    text, n = re.subn(r"^urdf = .*$", 'urdf = "broken.urdf"',
                      (ROOT / "assets" / "scenes" / "ceiling_t24.toml").read_text(),
                      count=1, flags=re.M)
    assert n == 1
    (tmp_path / "broken.urdf").write_text(NO_LIMITS_URDF)
    (tmp_path / "scene.toml").write_text(text)
    env = dict(os.environ, PYTHONPATH=str(ROOT / "python"))
    env.pop("GCO_TRACEBACK", None)
    r = subprocess.run([sys.executable, "-m", "gco.cli", "check-scene", str(tmp_path / "scene.toml")],
                       env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.splitlines()
    assert len(lines) == 1, r.stderr
    assert NO_LIMITS_REASON in lines[0] and "broken.urdf" in lines[0], lines[0]
    assert "Traceback" not in r.stderr


def test_facts(loaded):
    robot = loaded.robot
    assert robot.dof == 6
    assert robot.joint_names == [f"joint_a{i}" for i in range(1, 7)]
    assert np.all(robot.lower_limits < robot.upper_limits)
    assert np.all(robot.velocity_limits > 0)
    q = robot.nominal_configuration()
    assert np.all(q >= robot.lower_limits) and np.all(q <= robot.upper_limits)
    # PyBullet reads the same limits from the file.
    for name, lo, hi, v in zip(robot.joint_names, robot.lower_limits, robot.upper_limits,
                               robot.velocity_limits):
        info = p.getJointInfo(loaded.body, loaded.joint_index[name], physicsClientId=loaded.client)
        assert info[8] == pytest.approx(lo) and info[9] == pytest.approx(hi)
        assert info[11] == pytest.approx(v)


def test_ik_options_are_a_class_and_the_flat_keywords_deprecated_aliases(loaded):
    robot = loaded.robot
    q0 = np.asarray(robot.nominal_configuration(), float)
    target = robot.forward_kinematics(q0 + 0.15)
    o = gco.IkOptions(restarts=3, rng_seed=9)
    assert (o.restarts, o.rng_seed, o.max_iterations) == (3, 9, gco.IkOptions().max_iterations)
    o.orientation_weight = 0.5
    assert o.orientation_weight == 0.5
    # no options is IkOptions(): the defaults live in the C++ struct only
    plain = robot.inverse_kinematics(target, q0)
    np.testing.assert_array_equal(plain.q, robot.inverse_kinematics(target, q0,
                                                                  options=gco.IkOptions()).q)
    with pytest.warns(DeprecationWarning, match="IkOptions"):
        flat = robot.inverse_kinematics_path(target[None, :], q0, restarts=3, rng_seed=9,
                                             orientation_weight=0.5)
    classed = robot.inverse_kinematics_path(target[None, :], q0, options=o)
    np.testing.assert_array_equal(flat.q, classed.q)
    with pytest.raises(TypeError, match="bogus"):
        robot.inverse_kinematics(target, q0, bogus=1)
    with pytest.raises(ValueError, match="no option 'bogus'"):
        gco.IkOptions(bogus=1)
    with pytest.raises(TypeError):
        robot.inverse_kinematics(target, q0, options={"restarts": 3})


def test_jacobian_is_the_derivative_of_fk_in_the_world_and_manipulability_yoshikawas(loaded):
    """Against independent truths: central differences of FK (a moved and turned base, random
    configurations), and sqrt(det(J J^T)) by numpy with the linear rows over the length."""
    from gco._pose import quat_conj, quat_mul

    robot = copy.copy(loaded.robot)
    robot.base_pose = np.array([0.5, -1.0, 0.3, *p.getQuaternionFromEuler([0.1, -0.2, 0.7])])
    h = 1e-6
    for q in random_configurations(robot, 20, seed=4):
        J = np.zeros((6, robot.dof))
        for j in range(robot.dof):
            a, b = q.copy(), q.copy()
            a[j] -= h
            b[j] += h
            pa, pb = robot.forward_kinematics(a), robot.forward_kinematics(b)
            J[:3, j] = (pb[:3] - pa[:3]) / (2 * h)
            dr = quat_mul(pb[3:], quat_conj(pa[3:]))
            J[3:, j] = 2 * dr[:3] * np.sign(dr[3]) / (2 * h)
        np.testing.assert_allclose(robot.jacobian(q), J, atol=1e-7)
        Js = robot.jacobian(q)
        Js[:3] /= robot.reach
        assert robot.manipulability(q, robot.reach) == pytest.approx(
            np.sqrt(max(np.linalg.det(Js @ Js.T), 0.0)), rel=1e-9, abs=1e-15)
    singular = np.asarray(robot.nominal_configuration(), float)  # straight wrist: a4 || a6
    # sqrt of a determinant that rounds to ~1e-17 instead of 0
    best = max(robot.manipulability(q) for q in random_configurations(robot, 20, seed=4))
    assert robot.manipulability(singular) < 1e-6 < 1e-3 < best
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="length"):
            robot.manipulability(q, bad)
    with pytest.raises(ValueError):
        robot.jacobian(np.zeros(robot.dof + 1))
