"""gco.Scene and the placement metric from Python, against truths computed here in numpy: a
separating-axis box test and a Monte Carlo volume."""

import pickle

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import gco

TILE = np.array([0.595, 0.595, 0.015])
IDENTITY = np.array([0.0, 0.0, 0.0, 1.0])


def pose(p, q=IDENTITY):
    return np.concatenate([np.asarray(p, float), np.asarray(q, float)])


def tile_in_tool():
    return gco.OrientedBox("tile", TILE, pose([0, 0, TILE[2] / 2]))


def grid(n=3, flange=0.002, web=0.004, z=2.80, top=2.838):
    """n × n T-grid, cell (r, c) centred at (0.6 c, 0.6 r)."""
    boxes, length, mid = [], n * 0.6 + 0.024, (n - 1) * 0.3
    for k in range(n + 1):
        line = (k - 0.5) * 0.6
        fz, wz, wh = z + flange / 2, (z + flange + top) / 2, top - z - flange
        boxes += [
            gco.OrientedBox(f"flange_x{k}", [0.024, length, flange], pose([line, mid, fz])),
            gco.OrientedBox(f"web_x{k}", [web, length, wh], pose([line, mid, wz])),
            gco.OrientedBox(f"flange_y{k}", [length, 0.024, flange], pose([mid, line, fz])),
            gco.OrientedBox(f"web_y{k}", [length, web, wh], pose([mid, line, wz])),
        ]
    return boxes


def separated(a_centre, a_rot, a_half, b_centre, b_rot, b_half):
    """Separating-axis test for two oriented boxes: the 15 candidate axes. Returns the largest
    separation found along any axis (> 0: disjoint, < 0: overlapping)."""
    cross = np.cross(a_rot.T[:, None, :], b_rot.T[None, :, :]).reshape(9, 3)
    axes = np.vstack([a_rot.T, b_rot.T, cross])
    norms = np.linalg.norm(axes, axis=1)
    axes = axes[norms > 1e-9] / norms[norms > 1e-9, None]
    ra = np.abs(axes @ a_rot) @ a_half
    rb = np.abs(axes @ b_rot) @ b_half
    return float(np.max(np.abs(axes @ (b_centre - a_centre)) - ra - rb))


def test_fcl_agrees_with_separating_axes_on_random_tile_poses():
    boxes = grid()
    frames = [(b.pose[:3], Rotation.from_quat(b.pose[3:]).as_matrix(), b.size / 2) for b in boxes]
    scene = gco.Scene()
    scene.add_obstacles(boxes)
    scene.set_carried(tile_in_tool())
    tol = scene.contact_tolerance
    rng = np.random.default_rng(0)
    disagreements, collisions = 0, 0
    for _ in range(400):
        centre = np.array([0.6, 0.6, 2.80]) + rng.uniform([-0.35, -0.35, -0.25], [0.35, 0.35, 0.25])
        rot = Rotation.random(random_state=rng)
        q = rot.as_quat()  # (x, y, z, w)
        R = rot.as_matrix()
        tool = pose(centre - R @ np.array([0, 0, TILE[2] / 2]), q)
        # The scene tests the tile eroded by the contact tolerance on every face.
        # (boxes whose bounding spheres are apart are separated: skip the 15 axes for them)
        reach = np.linalg.norm(TILE / 2)
        seps = [separated(centre, R, TILE / 2 - tol, c, Rb, h)
                if np.linalg.norm(c - centre) < reach + np.linalg.norm(h) else 1.0
                for c, Rb, h in frames]
        truth = min(seps) < 0
        hit = scene.check_pose(tool)
        collisions += truth
        if (hit is not None) != truth and min(abs(s) for s in seps) > 1e-9:
            disagreements += 1
        if hit is not None:
            assert hit.body == "tile"
            assert seps[[b.name for b in boxes].index(hit.obstacle)] < 1e-9
    assert disagreements == 0
    assert 40 < collisions < 360  # both outcomes well represented


def test_sweep_reports_first_waypoint_obstacle_and_numpy_fields():
    scene = gco.Scene()
    scene.add_obstacle(gco.OrientedBox("pipe", [0.1, 1.0, 0.2], pose([1.0, 0.0, 2.0])))
    scene.set_carried(tile_in_tool())
    path = np.zeros((301, 7))
    path[:, 0] = np.linspace(0.0, 3.0, 301)
    path[:, 2] = 2.0
    path[:, 6] = 1.0
    report = scene.sweep_poses(path, continuous=False)
    assert not report.collision_free and not report
    x = path[:, 0]
    expected = np.flatnonzero(np.abs(x - 1.0) < 0.05 + TILE[0] / 2 - scene.contact_tolerance)
    np.testing.assert_array_equal(report.colliding_waypoints, expected)
    assert report.colliding_waypoints.dtype == np.int64
    assert report.first.waypoint == expected[0] and report.first.obstacle == "pipe"
    assert report.first.fraction == 0.0
    cont = scene.sweep_poses(path)
    assert cont.first.waypoint == expected[0] - 1 and 0 < cont.first.fraction < 1
    clear = scene.sweep_poses(path[:20])
    assert clear.collision_free and clear.first is None
    assert clear.min_distance == pytest.approx(1.0 - 0.05 - (0.19 + TILE[0] / 2), abs=1e-6)


def test_seated_tile_touches_without_colliding_and_distance_is_signed():
    scene = gco.Scene()
    scene.add_obstacles(grid())
    scene.set_carried(tile_in_tool())
    seated = pose([0.6, 0.6, 2.802])
    assert scene.check_pose(seated) is None
    assert scene.distance(seated) == pytest.approx(0.0, abs=1e-6)
    assert scene.distance(pose([0.6, 0.6, 2.70])) == pytest.approx(0.085, abs=1e-6)
    pressed = pose([0.6, 0.6, 2.802 - 0.002])
    assert scene.check_pose(pressed) is not None
    assert scene.distance(pressed) == pytest.approx(-0.002, abs=1e-6)
    scene.contact_tolerance = 0.0
    assert scene.check_pose(pose([0.6, 0.6, 2.802 - 1e-4])) is not None


def test_bad_input_raises_value_error_naming_the_problem():
    with pytest.raises(ValueError, match="size"):
        gco.OrientedBox("b", [1.0, 0.0, 1.0], pose([0, 0, 0]))
    with pytest.raises(ValueError, match="pose"):
        gco.OrientedBox("b", [1.0, 1.0, 1.0], [0, 0, 0, 0, 0, 0, 2.0])
    with pytest.raises(ValueError, match="size"):
        gco.OrientedBox("b", [1.0, 1.0], pose([0, 0, 0]))
    scene = gco.Scene()
    with pytest.raises(RuntimeError, match="carried"):
        scene.check_pose(pose([0, 0, 0]))
    with pytest.raises(RuntimeError, match="robot"):
        scene.check_configuration(np.zeros(6))
    scene.add_obstacle(gco.OrientedBox("a", [1, 1, 1], pose([0, 0, 0])))
    with pytest.raises(ValueError, match="duplicate"):
        scene.add_obstacle(gco.OrientedBox("a", [1, 1, 1], pose([3, 0, 0])))
    scene.set_carried(tile_in_tool())
    bad = np.tile(pose([5, 0, 0]), (3, 1))
    bad[2, 0] = np.nan
    with pytest.raises(ValueError, match="tool_path"):
        scene.sweep_poses(bad)
    with pytest.raises(ValueError, match="tool_path"):
        scene.sweep_poses(np.zeros((3, 6)))
    with pytest.raises(ValueError):
        scene.contact_tolerance = -1.0
    with pytest.raises(ValueError, match="tile_size"):
        gco.volumetric_threshold([0.6, 0.6])


def random_box(rng, name, spread):
    return gco.OrientedBox(name, rng.uniform(0.1, 0.4, 3),
                           np.concatenate([rng.uniform(-spread, spread, 3),
                                           Rotation.random(random_state=rng).as_quat()]))


def monte_carlo_overlap(a, b, n, rng):
    """Volume of a ∩ b: uniform points in a, the fraction inside b."""
    local = (rng.random((n, 3)) - 0.5) * a.size
    world = Rotation.from_quat(a.pose[3:]).apply(local) + a.pose[:3]
    in_b = Rotation.from_quat(b.pose[3:]).inv().apply(world - b.pose[:3])
    fraction = np.mean(np.all(np.abs(in_b) <= b.size / 2, axis=1))
    return fraction * a.volume(), fraction


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_volumetric_difference_matches_numpy_monte_carlo(seed):
    rng = np.random.default_rng(seed)
    checked = 0
    while checked < 4:
        desired, placed = random_box(rng, "desired", 0.0), random_box(rng, "placed", 0.08)
        estimate, fraction = monte_carlo_overlap(desired, placed, 400_000, rng)
        if fraction < 0.15:
            continue
        assert gco.intersection_volume(desired, placed) == pytest.approx(estimate, rel=0.01)
        assert gco.volumetric_difference(desired, placed) == pytest.approx(
            desired.volume() - gco.intersection_volume(desired, placed), abs=1e-15)
        checked += 1


def test_threshold_is_a_five_millimetre_shift():
    desired = gco.OrientedBox("desired", TILE, pose([0.6, 0.6, 2.8095]))
    placed = gco.OrientedBox("placed", TILE, pose([0.605, 0.6, 2.8095]))
    assert gco.volumetric_difference(desired, placed) == pytest.approx(0.595 * 0.015 * 0.005, rel=1e-9)
    assert gco.volumetric_threshold(TILE) == pytest.approx(0.595 * 0.015 * 0.005, rel=1e-12)
    assert gco.volumetric_difference(desired, desired) == pytest.approx(0.0, abs=1e-15)


def test_boxes_pickle_and_scene_lists_them():
    box = gco.OrientedBox("duct", [0.3, 2.0, 0.3], pose([1, 1, 3.2], Rotation.from_euler("z", 0.3).as_quat()))
    again = pickle.loads(pickle.dumps(box))
    assert again.name == "duct"
    np.testing.assert_allclose(again.size, box.size)
    np.testing.assert_allclose(again.pose, box.pose)
    scene = gco.Scene()
    scene.add_obstacles(grid(5))
    assert len(scene.obstacles) == 24
    assert scene.carried is None
    import copy

    other = copy.deepcopy(scene)
    other.add_obstacle(box)
    assert len(scene.obstacles) == 24 and len(other.obstacles) == 25


def _robot_class():
    return getattr(gco, "Robot", None) or getattr(gco._core, "Robot", None)


@pytest.fixture
def kr120():
    Robot = _robot_class()
    if Robot is None or not hasattr(gco.Scene, "set_robot"):
        pytest.skip("gco.Robot is not in this build yet")
    import pathlib

    urdf = pathlib.Path(__file__).resolve().parents[2] / "assets" / "urdf" / "kuka_kr120r2500pro.urdf"
    return Robot.from_urdf_file(str(urdf))


def test_robot_links_collide_and_joint_sweeps_check_between_waypoints(kr120):
    q0 = np.asarray(kr120.nominal_configuration(), float)
    q1 = q0.copy()
    q1[0] += np.pi / 3
    mid = (q0 + q1) / 2
    # A thin radial plate at the elbow's azimuth half-way through a 60° swing of a1.
    elbow = np.asarray(kr120.link_poses(mid))[3][:3]
    azimuth, r = np.arctan2(elbow[1], elbow[0]), np.hypot(elbow[0], elbow[1])
    plate = gco.OrientedBox("plate", [0.4, 0.002, 4.0],
                            pose([r * np.cos(azimuth), r * np.sin(azimuth), 2.0],
                                 Rotation.from_euler("z", azimuth).as_quat()))
    scene = gco.Scene()
    scene.add_obstacle(plate)
    scene.set_robot(kr120)
    assert scene.has_robot
    path = np.vstack([q0, q1])
    assert scene.sweep_joints(path, continuous=False).collision_free
    report = scene.sweep_joints(path)
    assert not report.collision_free
    assert report.first.obstacle == "plate" and report.first.waypoint == 0
    assert report.first.body in list(kr120.collision_links())
    hit = scene.check_configuration(q0 + (q1 - q0) * report.first.fraction)
    assert hit is not None and hit.obstacle == "plate"
    assert scene.distance_configuration(q0) > 0
    with pytest.raises(ValueError, match="joints"):
        scene.check_configuration(q0[:5])
    with pytest.raises(ValueError):
        scene.sweep_joints(np.zeros((3, 7)))


def test_sweeps_run_in_threads_without_the_gil():
    from concurrent.futures import ThreadPoolExecutor

    scene = gco.Scene()
    scene.add_obstacles(grid(5))
    scene.set_carried(tile_in_tool())
    rng = np.random.default_rng(3)
    paths = []
    for _ in range(8):
        p = np.zeros((400, 7))
        p[:, :3] = np.array([1.2, 1.2, 2.5]) + np.cumsum(rng.normal(0, 0.004, (400, 3)), axis=0)
        p[:, 3:] = Rotation.from_rotvec(np.cumsum(rng.normal(0, 0.01, (400, 3)), axis=0)).as_quat()
        paths.append(p)
    serial = [scene.sweep_poses(p) for p in paths]
    with ThreadPoolExecutor(4) as pool:
        parallel = list(pool.map(scene.sweep_poses, paths))
    for a, b in zip(serial, parallel):
        assert a.collision_free == b.collision_free
        np.testing.assert_array_equal(a.colliding_waypoints, b.colliding_waypoints)
        assert a.min_distance == b.min_distance


def test_tile_in_robot_and_self_collision_agree_with_pybullet(kr120):
    """PyBullet's own closest points, on the same URDF, are the independent truth for the robot
    against itself and for the carried tile against the robot: every verdict of the scene is a
    real penetration there, and every penetration there deeper than 2 mm is a verdict here."""
    pb = pytest.importorskip("pybullet")
    import pathlib

    from scipy.spatial.transform import Rotation as R

    urdf = pathlib.Path(__file__).resolve().parents[2] / "assets" / "urdf" / "kuka_kr120r2500pro.urdf"
    cid = pb.connect(pb.DIRECT)
    try:
        rid = pb.loadURDF(str(urdf), useFixedBase=True, physicsClientId=cid)
        index = {"base_link": -1}
        movable = []
        for j in range(pb.getNumJoints(rid, physicsClientId=cid)):
            info = pb.getJointInfo(rid, j, physicsClientId=cid)
            index[info[12].decode()] = j
            if info[2] == pb.JOINT_REVOLUTE:
                movable.append(j)
        half = np.asarray(TILE) / 2
        tile = pb.createMultiBody(0, pb.createCollisionShape(pb.GEOM_BOX, halfExtents=list(half),
                                                              physicsClientId=cid),
                                  physicsClientId=cid)
        scene = gco.Scene()
        scene.set_robot(kr120)
        scene.set_carried(tile_in_tool())
        links = list(kr120.collision_links())
        depth = dict(zip(links, kr120.collision_link_joints()))
        pairs = [(a, b) for i, a in enumerate(links) for b in links[i + 1:] if abs(depth[a] - depth[b]) >= 2]
        held = set(scene.holding_links)
        lo, hi = np.asarray(kr120.lower_limits), np.asarray(kr120.upper_limits)
        rng = np.random.default_rng(7)
        verdicts = {"robot": 0, "self": 0}
        for _ in range(600):
            q = lo + rng.random(6) * (hi - lo)
            for j, v in zip(movable, q):
                pb.resetJointState(rid, j, v, physicsClientId=cid)
            tool = np.asarray(kr120.forward_kinematics(q))
            centre = tool[:3] + R.from_quat(tool[3:]).apply([0, 0, TILE[2] / 2])
            pb.resetBasePositionAndOrientation(tile, list(centre), list(tool[3:]), physicsClientId=cid)

            def gap(a, b):
                if a == "tile":
                    pts = pb.getClosestPoints(tile, rid, 0.01, -1, index[b], physicsClientId=cid)
                else:
                    pts = pb.getClosestPoints(rid, rid, 0.01, index[a], index[b], physicsClientId=cid)
                return min((pt[8] for pt in pts), default=1.0)

            hit = scene.check_configuration(q)
            if hit is not None and hit.kind in verdicts:
                verdicts[hit.kind] += 1
                assert gap(hit.body, hit.obstacle) < 0, (q, hit)
            deep = [("tile", b) for b in links if b not in held and gap("tile", b) < -0.002]
            deep += [(a, b) for a, b in pairs if gap(a, b) < -0.002]
            if deep:
                assert hit is not None, (q, deep)
        assert verdicts["robot"] > 0 and verdicts["self"] > 0
    finally:
        pb.disconnect(cid)
