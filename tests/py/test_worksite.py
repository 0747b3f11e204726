"""The worksite: strict TOML validation (one line naming the file, the line and the key), bounded
resources, real geometry, and FCL / PyBullet agreement."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from gco._pose import pose, quat_axis_angle, quat_mul
from gco.sim import World
from gco.worksite import DEFAULT_SCENE, load_worksite

pb = pytest.importorskip("pybullet")


@pytest.fixture(scope="module")
def ws(worksite):
    return worksite


@pytest.fixture(scope="module")
def world(ws):
    w = World(ws)
    yield w
    w.close()


# --- validation ---------------------------------------------------------------------------
def _variant(tmp_path: Path, old: str, new: str) -> Path:
    text = DEFAULT_SCENE.read_text()
    assert re.search(old, text, flags=re.M), old
    text = re.sub(old, lambda _: new, text, count=1, flags=re.M)  # `new` verbatim
    path = tmp_path / "scene.toml"
    path.write_text(text.replace('"../urdf/', f'"{DEFAULT_SCENE.parent.parent}/urdf/'))
    return path


@pytest.mark.parametrize("old,new,key", [
    (r"^rows = 7", "rows = 7\nspacing = 1", "grid.spacing"),
    (r"^\[slab\]", "[slabs]", "slabs"),
    (r"^size = \[0.595, 0.595, 0.015\]", "size = [0.595, -0.595, 0.015]", "tile.size"),
    (r"^size = \[0.595, 0.595, 0.015\]", "size = [0.605, 0.605, 0.015]", "tile.size"),
    (r"^size = \[0.595, 0.595, 0.015\]", "size = [0.570, 0.570, 0.015]", "tile.size"),
    (r"^size = \[0.595, 0.595, 0.015\]", "size = [0.5985, 0.5985, 0.015]", "tile.size"),
    (r"^rows = 7", "rows = 4", "grid.rows"),
    (r"^cols = 7", "cols = 3", "grid.cols"),
    (r"^module = 0.600", "module = 0.0", "grid.module"),
    (r"^tee_width = 0.024", "tee_width = -0.024", "grid.tee_width"),
    (r"^height = 3.60", "height = 2.9", "slab.height"),
    (r"^size = \[0.40, 4.2, 0.30\]", "size = [0.0, 4.2, 0.30]", "obstacles[0].size"),
    (r"^rpy = \[0.0, 0.0, 0.0\]", "rpy = [0.0, 0.0, 0.0]\ncolour = 1", "obstacles[0].colour"),
    (r"^name = \"duct_col0\"", "", "obstacles[0].name"),
    (r"^targets = \[\[2, 5\]", "targets = [[3, 5], [2, 5]", "cells.targets"),
    (r"^demonstration = \[\[3, 5\]", "demonstration = [[3, 9]", "cells.demonstration"),
    (r"^base_position = \[0.0, 0.0, 0.60\]", "base_position = [0.0, 0.0, 'x']", "robot.base_position"),
    (r"^plane_height = 2.80", "", "grid.plane_height"),
])
def test_bad_scene_names_the_key(tmp_path, old, new, key):
    path = _variant(tmp_path, old, new)
    with pytest.raises(ValueError) as info:
        load_worksite(path)
    assert key in str(info.value), str(info.value)


def test_not_toml_and_missing_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[grid\nmodule = ")
    with pytest.raises(ValueError, match="TOML"):
        load_worksite(bad)
    with pytest.raises(ValueError, match="not found"):
        load_worksite(tmp_path / "nope.toml")


def _one_line_error(path: Path) -> str:
    """load_worksite's ValueError for `path`: one line that names the file."""
    with pytest.raises(ValueError) as info:
        load_worksite(path)
    msg = str(info.value)
    assert len(msg.splitlines()) == 1 and "\n" not in msg, msg
    assert str(path) in msg, msg
    return msg


def _line(path: Path, pattern: str) -> int:
    """The 1-based line of the first line of `path` matching `pattern`."""
    return next(n for n, line in enumerate(path.read_text().splitlines(), 1)
                if re.search(pattern, line))


@pytest.mark.parametrize("old,new,table,wrong,near", [
    (r"^plane_height = 2.80", "plane_hieght = 2.80", "grid", "plane_hieght", "plane_height"),
    (r"^thickness = 0.20", "thicknes = 0.20", "slab", "thicknes", "thickness"),
    (r"^base_yaw = 0.0", "base_yw = 0.0", "robot", "base_yw", "base_yaw"),
    (r"^targets = ", "target = ", "cells", "target", "targets"),
    (r"^seed = 0", "sead = 0", "tolerance", "sead", "seed"),
    (r"^rpy = \[0.0, 0.0, 0.0\]", "rpi = [0.0, 0.0, 0.0]", "obstacles", "rpi", "rpy"),
])
def test_an_unknown_key_names_the_file_the_line_and_the_nearest_key(tmp_path, old, new, table,
                                                                   wrong, near):
    path = _variant(tmp_path, old, new)
    msg = _one_line_error(path)
    dotted = f"obstacles[0].{wrong}" if table == "obstacles" else f"{table}.{wrong}"
    assert msg == (f"{path}:{_line(path, '^' + wrong + ' =')}: unknown key '{dotted}' in "
                   f"[{table}]; did you mean '{near}'?"), msg


def test_an_unknown_table_is_named_with_its_line(tmp_path):
    path = _variant(tmp_path, r"^\[slab\]", "[slabs]")
    line = _line(path, r"^\[slabs\]")
    assert _one_line_error(path) == (f"{path}:{line}: unknown key 'slabs' at the top level; "
                                     "did you mean 'slab'?")
    # a key of a table written before any table: where it belongs
    path = _variant(tmp_path, r"^\[grid\]", "rows = 7\n[grid]")
    msg = _one_line_error(path)
    assert f"{path}:{_line(path, '^rows = 7')}: unknown key 'rows' at the top level; it is " \
           "a key of [grid]" in msg


@pytest.mark.parametrize("old,new,key", [
    (r"^plane_height = 2.80", "plane_height = true", "grid.plane_height"),
    (r"^plane_height = 2.80", 'plane_height = "2.80"', "grid.plane_height"),
    (r"^plane_height = 2.80", "plane_height = inf", "grid.plane_height"),
    (r"^plane_height = 2.80", "plane_height = nan", "grid.plane_height"),
    (r"^plane_height = 2.80", "plane_height = 1e300", "grid.plane_height"),
    (r"^plane_height = 2.80", "plane_height = 0x" + "f" * 300, "grid.plane_height"),
    (r"^plane_height = 2.80", "plane_height = -2.80", "grid.plane_height"),
    (r"^origin = .*", "origin = [-2.1, -inf]", "grid.origin"),
    (r"^origin = .*", "origin = [-2.1, false]", "grid.origin"),
    (r"^module = 0.600", "module = [0.6, 0.6, 0.6]", "grid.module"),
    (r"^module = 0.600", "module = 600.0", "grid.module"),
    (r"^rows = 7", "rows = 7.0", "grid.rows"),
    (r"^rows = 7", "rows = 99999999999999999999999999", "grid.rows"),
    (r"^thickness = 0.20", "thickness = 0", "slab.thickness"),
    (r"^thickness = 0.20", "thickness = -0.2", "slab.thickness"),
    (r"^thickness = 0.20", "thickness = 5e-324", "slab.thickness"),
    (r"^mass = 1.6", "mass = false", "tile.mass"),
    (r"^mass = 1.6", "mass = 1979-05-27", "tile.mass"),
    (r"^mass = 1.6", "mass = 1e9", "tile.mass"),
    (r"^base_yaw = 0.0", "base_yaw = 1e9", "robot.base_yaw"),
    (r"^tip_link = .*", 'tip_link = "tcp\\nx"', "robot.tip_link"),
    (r"^tip_link = .*", 'tip_link = ""', "robot.tip_link"),
    (r"^targets = \[\[2, 5\]", "targets = [[2.0, 5]", "cells.targets"),
    (r"^targets = \[\[2, 5\]", "targets = [[2, 5], [2, 5]", "cells.targets"),
    (r"^targets = \[\[2, 5\]", "targets = [[true, 5]", "cells.targets"),
    (r"^rpy = \[0.0, 0.0, 0.0\]", "rpy = [0.0, 0.0, 720.0]", "obstacles[0].rpy"),
    (r"^name = \"duct_col0\"", 'name = "duct\\u2028col0"', "obstacles[0].name"),
    (r"^name = \"duct_col0\"", 'name = "tile"', "obstacles[0].name"),
    (r"^seed = 0", "seed = -1", "tolerance.seed"),
    (r"^tee_offset = .*", "tee_offset = 5.0", "tolerance.tee_offset"),
    (r"^tee_twist = .*", "tee_twist = nan", "tolerance.tee_twist"),
])
def test_strict_types_and_bounds_name_the_key_and_its_line(tmp_path, old, new, key):
    path = _variant(tmp_path, old, new)
    msg = _one_line_error(path)
    assert re.match(rf"{re.escape(str(path))}:\d+: {re.escape(key)}: ", msg), msg
    first = new.split("\n")[-1].split(" =")[0]
    assert msg.startswith(f"{path}:{_line(path, '^' + re.escape(first) + ' =')}: "), msg


def test_bounded_resources_before_parsing(tmp_path):
    from gco.worksite import MAX_SCENE_BYTES

    text = _variant(tmp_path, r"^\[grid\]", "[grid]").read_text()
    path = tmp_path / "big.toml"
    path.write_text(text + "#" * MAX_SCENE_BYTES)
    assert "larger than 1048576 bytes" in _one_line_error(path)
    path.write_text(text + "#" * (MAX_SCENE_BYTES - len(text) - 1) + "\n")  # at the limit
    assert load_worksite(path).rows == 7
    for deep in ("x = " + "[" * 5000 + "]" * 5000, "x = " + "{a = " * 3000 + "1" + "}" * 3000):
        path.write_text(deep + "\n" + text)
        assert "nested too deeply" in _one_line_error(path)
    path.write_bytes(text.encode() + b"# caf\xe9\n")
    assert f"{path}: line {text.count(chr(10)) + 1}: not UTF-8 (byte 0xe9" in _one_line_error(path)
    path.write_text("rows = " + "1" * 5000 + "\n" + text)
    assert "rows: not valid TOML: a number of more than 126 characters" in _one_line_error(path)
    path.write_text("rows = " + "1" * 30 + "\n" + text)
    assert "rows: not valid TOML: an integer of more than 64 bits" in _one_line_error(path)
    path.write_text(text.replace("rows = 7", "rows = 7\x00", 1))
    assert f"{path}:{_line(path, '^rows = 7')}: grid.rows: not valid TOML" in _one_line_error(path)
    # a directory and a device are no scene files
    assert "not a regular file" in _one_line_error(tmp_path)
    with pytest.raises(ValueError, match="not a regular file"):
        load_worksite("/dev/null")


def test_the_urdf_must_be_a_readable_urdf_file(tmp_path):
    (tmp_path / "a_dir").mkdir()
    (tmp_path / "notes.txt").write_text("not xml")
    (tmp_path / "loop.urdf").symlink_to(tmp_path / "loop.urdf")
    for value, says in [('"missing.urdf"', "file not found"), ('"a_dir"', "is a directory"),
                        ('"/dev/zero"', "not a regular file"), ('"notes.txt"', "not a URDF"),
                        ('"loop.urdf"', "robot.urdf"), ('"a\\u0000b"', "expected a file path"),
                        ('"' + "x" * 3000 + '"', "cannot read"), ("3", "expected a file path"),
                        ('""', "expected a file path")]:
        path = _variant(tmp_path, r"^urdf = .*$", f"urdf = {value}")
        msg = _one_line_error(path)
        assert f"{path}:{_line(path, '^urdf =')}: robot.urdf: " in msg and says in msg, msg


def test_a_malformed_urdf_is_one_error_and_nothing_on_stderr(tmp_path, capfd):
    from gco.worksite import DEFAULT_SCENE

    urdf = (DEFAULT_SCENE.parent.parent / "urdf" / "kuka_kr120r2500pro.urdf").read_text()
    bad = tmp_path / "bad.urdf"
    bad.write_text(urdf[: len(urdf) // 2])
    ws = load_worksite(_variant(tmp_path, r"^urdf = .*$", f'urdf = "{bad}"'))
    capfd.readouterr()
    with pytest.raises(ValueError) as info:
        ws.robot()
    msg = str(info.value)
    assert "malformed URDF" in msg and str(bad) in msg and "\n" not in msg
    assert capfd.readouterr().err == ""  # urdfdom's own words are in the line, if anywhere


def test_a_warning_while_validating_is_a_clean_error(tmp_path, monkeypatch):
    import gco.worksite as worksite

    def noisy_pose(*args, **kwargs):
        np.float64(1e308) * 10.0  # numpy warns: overflow
        return pose(*args, **kwargs)

    monkeypatch.setattr(worksite, "pose", noisy_pose)
    path = _variant(tmp_path, r"^rows = 7", "rows = 7")
    with _no_warning_escapes():
        msg = _one_line_error(path)
    assert "RuntimeWarning while validating the scene: overflow" in msg, msg


class _no_warning_escapes:
    """Fails when a warning leaves the block (as a printed second line would)."""

    def __enter__(self):
        import warnings

        self._cm = warnings.catch_warnings(record=True)
        self._log = self._cm.__enter__()
        warnings.simplefilter("always")

    def __exit__(self, *exc):
        self._cm.__exit__(*exc)
        assert not self._log, [str(w.message) for w in self._log]


def test_what_loads_is_what_the_file_says(tmp_path):
    """Valid TOML the bundled files do not use (CRLF line ends, integers for floats, inline
    tables, dotted and quoted keys, a large seed) loads to exactly its values."""
    text = _variant(tmp_path, r"^plane_height = 2.80", "plane_height = 3").read_text()
    text = text.replace("[slab]\nheight = 3.60", "[slab]\n\"height\" = 3.60")
    # TOML's integers are 64-bit signed: the largest seed a TOML file can hold
    text = re.sub(r"^seed = 0", "seed = 9223372036854775807", text, flags=re.M)
    text = text.replace("mass = 1.6 ", "mass = 2 ", 1)
    path = tmp_path / "crlf.toml"
    path.write_bytes(text.replace("\n", "\r\n").encode())
    ws = load_worksite(path)
    assert ws.plane_height == 3.0 and isinstance(ws.plane_height, float)
    assert ws.slab_height == 3.6 and ws.tile_mass == 2.0
    assert ws.tolerance.seed == 2**63 - 1
    assert ws.rows == 7 and ws.target_cells[0] == (2, 5)


# --- geometry -----------------------------------------------------------------------------
def test_dimensions_as_t24(ws):
    assert ws.opening == pytest.approx(0.576)
    assert ws.bearing == pytest.approx(0.0095)
    assert ws.rows >= 5 and ws.cols >= 5
    names = [b[0] for b in ws.boxes()]
    assert len(names) == len(set(names))
    # the tees' flanges and webs, the slab, the obstacles, and the feed's post and three rails
    assert len(names) == 2 * (ws.rows + 1) + 2 * (ws.cols + 1) + 1 + len(ws.obstacles) + 4


def test_seated_tile_rests_on_flanges_between_webs(ws, world):
    for cell in ws.demonstration_cells + ws.target_cells:
        tile, tool = ws.cell_target(*cell)
        contacts = dict(world.tile_contacts(tile, tolerance=0.01))
        flanges = [d for n, d in contacts.items() if n.endswith("_flange")]
        webs = [d for n, d in contacts.items() if n.endswith("_web")]
        assert len(flanges) == 4 and max(abs(d) for d in flanges) < 1e-6  # touching all four
        assert len(webs) == 4 and min(webs) == pytest.approx((0.598 - 0.595) / 2, abs=1e-6)
        # dropped 1 mm lower it would be inside the flanges, 1 mm higher it floats
        assert world.tile_collides(pose(tile[:3] - [0, 0, 0.001]))
        assert not world.tile_collides(pose(tile[:3] + [0, 0, 0.001]))
        # the tool pose holds the tile's underside centre
        assert np.allclose(ws.tile_pose_for_tool(tool), tile)


def _vertical_push(world, ws, cell, orientation, offset=(0.0, 0.0)):
    """Tile poses moving straight up through the cell; True when any collides."""
    c = ws.cell_center(*cell)
    for z in np.arange(ws.plane_height - 0.35, ws.plane_height + 0.40, 0.003):
        if world.tile_collides(pose([c[0] + offset[0], c[1] + offset[1], z], orientation)):
            return True
    return False


@pytest.mark.parametrize("yaw_deg", [0.0, 10.0, 25.0, 45.0])
def test_level_tile_pushed_straight_up_collides(ws, world, yaw_deg):
    q = quat_axis_angle((0, 0, 1), math.radians(yaw_deg))
    for cell in ws.demonstration_cells[:2]:
        for off in [(0.0, 0.0), (0.004, -0.003), (-0.006, 0.005)]:
            assert _vertical_push(world, ws, cell, q, off)


@pytest.mark.parametrize("axis", [(1, 0, 0), (0, 1, 0)])
def test_tilt_about_a_tee_parallel_axis_collides_at_every_angle(ws, world, axis):
    # a tile tilted about a tee-parallel axis keeps a full 595 mm chord along the tee: it can
    # never fit the 576 mm opening, whatever the tilt and the path offset
    rng = np.random.default_rng(7)
    cell = ws.demonstration_cells[0]
    for theta in np.arange(0.0, 91.0, 7.5):
        q = quat_axis_angle(axis, math.radians(theta))
        for off in rng.uniform(-0.1, 0.1, (3, 2)):
            assert _vertical_push(world, ws, cell, q, off), (theta, off)


def test_tilted_and_twisted_tile_can_pass(ws, world):
    # the negative tests above are not vacuous: tilted ~45 degrees about an axis twisted ~40
    # degrees off the tees, sliding along its own plane, the tile crosses the grid plane
    from gco.expert import Expert, expert_rng

    ex = Expert(ws)
    cell = ws.demonstration_cells[0]
    prm = ex.draw(expert_rng(1, cell), cell)
    T, P = ex.nominal_path(cell, prm, noise=False)
    tiles = [ws.tile_pose_for_tool(p) for p in P[:-30]]
    assert min(t[2] for t in tiles) < ws.plane_height - 0.2
    assert max(t[2] for t in tiles) > ws.web_top
    assert not any(world.tile_collides(t) for t in tiles[::3])


# --- FCL and PyBullet agree ---------------------------------------------------------------
def _random_tile_poses(ws, n, rng):
    cells = ws.demonstration_cells + ws.target_cells
    out = []
    for i in range(n):
        c = ws.cell_center(*cells[i % len(cells)])
        p = c + np.array([*rng.uniform(-0.35, 0.35, 2), rng.uniform(-0.30, 0.35)])
        tilt = rng.uniform(0, math.radians(70))
        axis_dir = rng.uniform(0, 2 * math.pi)
        q = quat_mul(quat_axis_angle((math.cos(axis_dir), math.sin(axis_dir), 0), tilt),
                     quat_axis_angle((0, 0, 1), rng.uniform(-math.pi, math.pi)))
        out.append(pose(p, q))
    return out


def test_fcl_and_pybullet_agree_on_1000_tile_poses(ws, world):
    """Tolerance band: PyBullet's signed distance d decides; poses with -1.5 mm < d < 1.5 mm
    (touching, within FCL's 0.5 mm contact erosion, or within PyBullet's up to 0.8 mm
    over-estimate of clearances, see the next test) are not compared.
    Everything else must agree, and the band may hold at most 5 % of the poses."""
    scene = ws.fcl_scene()
    rng = np.random.default_rng(20261213)
    poses = _random_tile_poses(ws, 1000, rng)
    compared = collided = 0
    mismatches = []
    for tp in poses:
        near = world.tile_contacts(tp, tolerance=0.002)
        d = min((dd for _, dd in near), default=1.0)
        tool = ws.tool_pose_for_tile(tp)
        fcl_hit = scene.check_pose(tool) is not None
        if -0.0015 < d < 0.0015:
            continue
        compared += 1
        collided += d < 0
        if fcl_hit != (d < 0):
            mismatches.append((tp, d, fcl_hit))
    assert not mismatches, mismatches[:3]
    assert compared >= 950
    assert 100 < collided < compared - 100  # both classes well represented


def _exact_box_distance(s1, p1, s2, p2):
    """Reference: min |x - y| over two boxes, a bounded convex QP (scipy L-BFGS-B, restarts)."""
    from scipy.optimize import minimize

    from gco._pose import quat_rotate

    def rot(q):
        return np.column_stack([quat_rotate(q, e) for e in np.eye(3)])

    R1, R2 = rot(p1[3:]), rot(p2[3:])
    h = np.concatenate([np.asarray(s1) / 2, np.asarray(s2) / 2])

    def f(x):
        d = p1[:3] + R1 @ x[:3] - p2[:3] - R2 @ x[3:]
        return d @ d, np.concatenate([2 * R1.T @ d, -2 * R2.T @ d])

    rng = np.random.default_rng(0)
    best = math.inf
    for x0 in [np.zeros(6)] + [rng.uniform(-h, h) for _ in range(2)]:
        r = minimize(f, x0, jac=True, bounds=list(zip(-h, h)), method="L-BFGS-B",
                     options=dict(ftol=1e-15, gtol=1e-12, maxiter=1000))
        best = min(best, math.sqrt(max(r.fun, 0.0)))
    return best


@pytest.mark.slow
def test_fcl_and_pybullet_distances_against_exact_reference(ws, world):
    """FCL's distance is exact (1e-5 m of the QP reference); PyBullet's getClosestPoints
    over-estimates box-box clearances by up to ~0.8 mm, which is why the agreement test above
    leaves a band of 1.5 mm on each side."""
    scene = ws.fcl_scene()
    boxes = {n: (s, p) for n, s, p in ws.boxes()}
    rng = np.random.default_rng(5)
    checked = 0
    for tp in _random_tile_poses(ws, 100, rng):
        near = world.tile_contacts(tp, tolerance=0.05)
        if not near or min(d for _, d in near) < 0:
            continue
        d_pb = min(d for _, d in near)
        # PyBullet over-estimates by < 1 mm, so the truly closest body is among these
        cands = [n for n, d in near if d < d_pb + 0.0015]
        exact = min(_exact_box_distance(ws.tile_size, tp, *boxes[n]) for n in cands)
        d_fcl = scene.distance(ws.tool_pose_for_tile(tp))
        assert d_fcl == pytest.approx(exact, abs=1e-5)
        assert -1e-5 < d_pb - exact < 1.0e-3
        checked += 1
    assert checked >= 8


# --- the robot reaches every cell used ----------------------------------------------------
def _manipulability(robot, q, h=1e-6):
    """Yoshikawa's measure from a finite-difference Jacobian (position + rotation rows)."""
    from gco._pose import quat_conj

    p0 = np.asarray(robot.forward_kinematics(q))
    J = np.zeros((6, len(q)))
    for j in range(len(q)):
        dq = np.array(q, float)
        dq[j] += h
        p1 = np.asarray(robot.forward_kinematics(dq))
        J[:3, j] = (p1[:3] - p0[:3]) / h
        dr = quat_mul(p1[3:], quat_conj(p0[3:]))
        J[3:, j] = 2 * dr[:3] * np.sign(dr[3]) / h
    return math.sqrt(max(0.0, np.linalg.det(J @ J.T)))


def reached_cells(ws, robot):
    """Every cell's seat and a pose 0.25 m below it tilted 45 deg, each reached by IK with
    manipulability: yields (cell, dz, q)."""
    from gco.sim import seed_configuration

    for cell in ws.demonstration_cells + ws.target_cells:
        _, tool = ws.cell_target(*cell)
        for dz, tilt in [(0.0, 0.0), (-0.25, 45.0)]:
            target = tool.copy()
            target[2] += dz
            target[3:] = quat_axis_angle((1, 1, 0), math.radians(tilt))
            q = seed_configuration(robot, ws, target)
            assert np.allclose(np.asarray(robot.forward_kinematics(q))[:3], target[:3], atol=1e-5)
            assert _manipulability(robot, q) > 0.05, (cell, dz, tilt)
            yield cell, dz, q


def test_robot_reaches_every_cell_with_manipulability(ws):
    for _ in reached_cells(ws, ws.robot()):
        pass


def test_every_target_adapts_its_groups_demonstration_cell(ws):
    """The scene's groups (its [cells] comment): +x of the robot demo (3, 5), +y (5, 3), -y (1, 3)."""
    groups = {(3, 5): [(2, 5), (4, 5), (3, 6), (2, 6)], (5, 3): [(5, 2), (5, 4), (6, 3)],
              (1, 3): [(1, 2), (1, 4), (0, 3)]}
    for demo, targets in groups.items():
        for t in targets:
            choice = ws.skill_choice(*t)
            assert choice.cell == demo, t
            assert abs(choice.bearing_difference) < 45.0
    with pytest.raises(ValueError, match="no demonstration cell"):
        ws.skill_choice(3, 6, cells=[])


def test_a_moved_and_turned_base_chooses_by_bearing_and_reach(tmp_path):
    """Issue 13's case: base at (0.4, 0.3), yaw 30 degrees, the default cells. By the quarter
    turn of the bearing, (5, 2) (138 degrees from the base) had no demonstration cell and
    (2, 5) (-61 degrees) got (1, 3)'s skill (-105 degrees) instead of (3, 5)'s (-31)."""
    path = _variant(tmp_path, r"^base_position = .*$", "base_position = [0.4, 0.3, 0.60]")
    path.write_text(re.sub(r"^base_yaw = .*$", "base_yaw = 30.0", path.read_text(), flags=re.M))
    moved = load_worksite(path)
    assert moved.skill_choice(2, 5).cell == (3, 5)
    c = moved.skill_choice(5, 2)
    assert c.cell == (5, 3)
    theta, r = moved.bearing_and_reach(5, 2)
    theta_d, r_d = moved.bearing_and_reach(5, 3)
    assert c.bearing_difference == pytest.approx(math.degrees(theta - theta_d))
    assert c.reach_difference == pytest.approx(r - r_d)
    assert "(5, 3)" in str(c) and "deg in bearing" in str(c)
    # the base's own yaw changes no bearing difference: the same choice at yaw 0
    unturned = load_worksite(_variant(tmp_path, r"^base_position = .*$",
                                      "base_position = [0.4, 0.3, 0.60]"))
    cells = [(r, c) for r in range(moved.rows) for c in range(moved.cols)]
    assert [moved.skill_choice(*t) for t in cells] == [unturned.skill_choice(*t) for t in cells]


def _ranked(base, target, cands):
    from gco.worksite import nearest_in_bearing_and_reach

    costs = [nearest_in_bearing_and_reach(base, target, [c])[3] for c in cands]
    return nearest_in_bearing_and_reach(base, target, cands), sorted(costs)


@given(st.integers(0, 2**32 - 1), st.floats(-math.pi, math.pi), st.integers(1, 6))
@settings(max_examples=300, deadline=None)
def test_the_skill_choice_is_invariant_when_base_and_cells_rotate_together(seed, angle, n):
    """A property over random bases, cells and rotations about the base (and translations of
    the whole): only relative bearings and reaches count. Near ties (where rounding may pick
    either) are left out."""
    rng = np.random.default_rng(seed)
    base = rng.uniform(-3, 3, 2)
    target = base + rng.uniform(-3, 3, 2)
    cands = [base + rng.uniform(-3, 3, 2) for _ in range(n)]
    (k, dth, dr, cost), costs = _ranked(base, target, cands)
    assume(n == 1 or costs[1] - costs[0] > 1e-9 * (1 + costs[1]))
    R = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    shift = rng.uniform(-5, 5, 2)
    moved = lambda p: base + shift + R @ (np.asarray(p) - base)  # noqa: E731
    k2, dth2, dr2, cost2 = _ranked(moved(base), moved(target), [moved(c) for c in cands])[0]
    assert k2 == k
    assert dth2 == pytest.approx(dth, abs=1e-9)
    assert dr2 == pytest.approx(dr, abs=1e-9)
    assert cost2 == pytest.approx(cost, abs=1e-9)
    # and against the definition: the polar distance to the chosen one is the least
    rt = np.linalg.norm(target - base)
    polar = []
    for c in cands:
        rc = np.linalg.norm(c - base)
        d = math.atan2(*(target - base)[::-1]) - math.atan2(*(c - base)[::-1])
        d = (d + math.pi) % (2 * math.pi) - math.pi
        polar.append(math.hypot(rt - rc, (rt + rc) / 2 * d))
    assert polar[k] == pytest.approx(min(polar), abs=1e-9)


def test_bundled_demonstrations_transfer_to_their_targets(ws):
    """Each target: a demonstration of its side's cell, translated to it, has a converged IK
    path and is collision free for tile and robot in FCL (what trajectory adaptation needs)."""
    from gco import demos

    # The ideal set: the typical one is recorded with tracker noise, which is no physical path
    # (the cylinder, not a raw recording, is what the planner follows).
    b = demos.load_bundle(Path(__file__).resolve().parents[2] / "data" / "demos_ideal" / "demos.npz")
    robot = ws.robot()
    scene = ws.fcl_scene(robot)
    for k, t in enumerate(ws.target_cells):
        src = ws.demonstration_cell_for(*t)
        d = b.for_cell(src)[k % 4]
        P = np.column_stack([d.positions, d.orientations])
        P[:, :3] += ws.cell_center(*t) - ws.cell_center(*src)
        q0 = np.asarray(robot.nominal_configuration(), float).copy()
        dxy = P[0, :2] - ws.base_pose[:2]
        q0[0] = -math.atan2(dxy[1], dxy[0])
        seed = robot.inverse_kinematics(P[0], q0)
        assert seed.ok(), t
        ik = robot.inverse_kinematics_path(P, np.asarray(seed.q))
        assert ik.ok(), (t, ik.first_failure)
        assert scene.sweep_joints(np.asarray(ik.q), True, False).collision_free, t


@pytest.mark.parametrize("clearance", [0.0, 0.005, 0.02])
def test_the_fcl_scene_grows_building_services_by_the_clearance_and_nothing_else(clearance):
    """One scene builder: every box of boxes(), the obstacles (not the tees, not the slab) grown
    by the clearance on each side, in place; a clearance that is no margin is refused."""
    from gco.worksite import SCENES_DIR, is_structure

    ws = load_worksite(SCENES_DIR / "cable_tray.toml")
    boxes = ws.boxes()
    scene = ws.fcl_scene(clearance=clearance)
    assert [b.name for b in scene.obstacles] == [n for n, _, _ in boxes]
    grown = 0
    for (name, size, at), box in zip(boxes, scene.obstacles):
        extra = 0.0 if is_structure(name) else 2 * clearance
        grown += not is_structure(name)
        np.testing.assert_allclose(box.size, np.asarray(size) + extra, rtol=0, atol=1e-12)
        np.testing.assert_allclose(box.pose, at, rtol=0, atol=1e-12)
    assert grown == len(ws.obstacles) >= 2  # the default duct and the tray
    for bad in (-0.001, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="clearance"):
            ws.fcl_scene(clearance=bad)


def test_a_scene_extends_another_with_only_the_changed_keys(tmp_path):
    """`extends` (one level): the base's values, the changed keys replaced, the base's relative
    URDF still found from the base's directory; a cycle is one line naming the file's line."""
    base = load_worksite(DEFAULT_SCENE)
    path = tmp_path / "moved.toml"
    path.write_text('extends = "gco:ceiling_t24.toml"\n[robot]\nbase_position = [0.3, 0.0, 0.60]\n')
    ws = load_worksite(path)
    assert np.array_equal(ws.base_pose, pose([0.3, 0.0, 0.60])) and ws.urdf == base.urdf
    for name in ("rows", "cols", "plane_height", "target_cells", "demonstration_cells", "tool",
                 "tolerance"):
        assert repr(getattr(ws, name)) == repr(getattr(base, name)), name
    assert ws.boxes()[0][0] == base.boxes()[0][0] and len(ws.boxes()) == len(base.boxes())
    (tmp_path / "a.toml").write_text('extends = "b.toml"\n')
    (tmp_path / "b.toml").write_text('# b\nextends = "a.toml"\n')
    msg = _one_line_error(tmp_path / "a.toml")
    assert f"{tmp_path / 'b.toml'}:2: extends: a cycle: {tmp_path / 'a.toml'} -> " in msg, msg


def test_a_copied_scene_keeps_its_robot_through_a_gco_name(tmp_path):
    text = DEFAULT_SCENE.read_text()
    (tmp_path / "relative.toml").write_text(text)
    assert "robot.urdf: file not found" in _one_line_error(tmp_path / "relative.toml")
    path = tmp_path / "copy.toml"
    path.write_text(text.replace('"../urdf/', '"gco:'))
    assert load_worksite(path).urdf == load_worksite(DEFAULT_SCENE).urdf
    path.write_text(text.replace('"../urdf/kuka_kr120r2500pro', '"gco:kuka_kr999'))
    assert "robot.urdf: 'gco:kuka_kr999.urdf' is not a file of the package's assets" in \
        _one_line_error(path)
