"""The room: its description (walls, cut border tiles, fixtures, the platform), the exact set
cover of stations against brute force, and bad room files named in one line."""

import itertools
import math
import random
import textwrap

import numpy as np
import pytest

from gco.room import RoomError, load_room, self_intersection
from gco.stations import candidates, set_cover

BASE = """
scene = "{scene}"
[room]
outline = {outline}
[grid]
datum = {datum}
module = {module}
direction = {direction}
clearance = 0.006
min_cut = 0.10
[platform]
footprint = [0.9, 0.9]
lift = 0.6
margin = 0.1
"""


def write_room(tmp_path, outline, datum=(0.0, 0.0), module=0.6, direction=0.0, extra=""):
    from gco.worksite import DEFAULT_SCENE

    text = BASE.format(scene=DEFAULT_SCENE.as_posix(), outline=[list(p) for p in outline],
                       datum=list(datum), module=module, direction=direction)
    path = tmp_path / "room.toml"
    path.write_text(text + textwrap.dedent(extra))
    return path


# --------------------------------------------------------------------------- set cover
def brute_force(sets, universe):
    for k in range(len(sets) + 1):
        for combo in itertools.combinations(range(len(sets)), k):
            if set().union(*(sets[j] for j in combo)) >= universe:
                return k
    return None


@pytest.mark.parametrize("instance", range(40))
def test_set_cover_is_the_brute_force_optimum(instance):
    rng = random.Random(1000 + instance)
    n_elems, n_sets = rng.randint(3, 9), rng.randint(3, 9)
    universe = set(range(n_elems))
    sets = [set(e for e in universe if rng.random() < rng.uniform(0.15, 0.6))
            for _ in range(n_sets)]
    for e in universe:  # every element coverable
        if not any(e in s for s in sets):
            sets[rng.randrange(n_sets)].add(e)
    chosen, bound, optimal = set_cover(sets, universe)
    assert set().union(*(sets[j] for j in chosen)) >= universe
    assert optimal and len(chosen) == brute_force(sets, universe) == bound


def test_set_cover_names_an_element_no_set_holds():
    with pytest.raises(ValueError, match="in no set"):
        set_cover([{1}, {2}], {1, 2, 3})


# ------------------------------------------------------------------------- cut tiles
def test_cut_tiles_are_the_wall_line_minus_the_clearance(tmp_path):
    # 3.3 x 3.06 m from a datum on the south-west corner: columns 0-4 full and a 0.30 m cut
    # column; rows 0-4 full and a 0.06 m cut row (narrower than min_cut: laid by hand)
    room = load_room(write_room(tmp_path, [(0, 0), (3.3, 0), (3.3, 3.06), (0, 3.06)]))
    full, gap, clear = 0.595, (0.6 - 0.595) / 2, 0.006
    rc = room.cells[(2, 5)]
    lo, hi = 3.0 + gap, 3.3 - clear  # the tee side as a full tile's, the wall side cut
    assert rc.cut == ("+x",)
    assert rc.size[0] == pytest.approx(hi - lo, abs=1e-9)
    assert rc.size[1] == pytest.approx(full, abs=1e-9)
    assert rc.centre[0] == pytest.approx((hi + lo) / 2, abs=1e-9)
    assert room.cells[(2, 3)].cut == () and room.cells[(2, 3)].size[0] == pytest.approx(full)
    corner = room.cells[(5, 5)]
    assert corner.cut == ("+x", "+y") and "min_cut" in corner.skipped
    assert (5, 0) in room.cells and "hand" in room.cells[(5, 0)].skipped
    assert len(room.cells) == 6 * 6
    # the tile rests on the wall angle's leg: its cut edge lies within it
    assert 3.3 - hi < room.leg


def test_a_grid_turned_and_offset_cuts_both_sides(tmp_path):
    # the datum 0.15 m in from the west wall, the grid turned 90 degrees: the grid's x is the
    # room's y. Room 2.4 (x) x 3.0 (y): along the grid's y (the room's -x... see to_room)
    room = load_room(write_room(tmp_path, [(0, 0), (2.4, 0), (2.4, 3.0), (0, 3.0)],
                                datum=(0.15, 0.0), direction=90.0))
    # every cell's tile centre maps back inside the room, and the cut widths add up: the room's
    # x of 2.4 m holds 0.15 + 3 x 0.6 + 0.45 m of cells
    widths = sorted({round(float(rc.size[1]), 4) for rc in room.cells.values()})
    assert widths == pytest.approx(sorted({0.15 - 0.006 - 0.0025, 0.595, 0.45 - 0.006 - 0.0025}),
                                   abs=1e-9)
    for rc in room.cells.values():
        x, y = room.to_room(rc.centre)
        assert 0 < x < 2.4 and 0 < y < 3.0


def test_a_column_leaves_a_cell_that_is_not_a_rectangle(tmp_path):
    path = write_room(tmp_path, [(0, 0), (4.2, 0), (4.2, 4.2), (0, 4.2)], extra="""
        [[room.columns]]
        outline = [[1.9, 1.9], [2.3, 1.9], [2.3, 2.3], [1.9, 2.3]]
        """)
    room = load_room(path)
    skipped = {c for c, rc in room.cells.items() if "not a rectangle" in rc.skipped}
    # every cell the column touches is skipped, and no other
    touched = {(r, c) for r in range(7) for c in range(7)
               if c * 0.6 < 2.3 and (c + 1) * 0.6 > 1.9 and r * 0.6 < 2.3 and (r + 1) * 0.6 > 1.9}
    assert skipped == touched
    assert not room.stands(2.1, 2.1, 0.0)   # on the column
    assert room.stands(0.8, 0.8, 0.0)


def test_fixtures_take_their_cells_and_are_obstacles(tmp_path):
    path = write_room(tmp_path, [(0, 0), (4.2, 0), (4.2, 4.2), (0, 4.2)], extra="""
        [[fixtures]]
        kind = "troffer"
        cell = [2, 3]
        along = "y"
        [[fixtures]]
        kind = "diffuser"
        cell = [5, 1]
        """)
    room = load_room(path)
    assert {c for c, rc in room.cells.items() if "troffer" in rc.skipped} == {(2, 3), (3, 3)}
    assert "diffuser" in room.cells[(5, 1)].skipped
    bodies = {n: (s, p) for n, s, p in room.scene.obstacles if n.startswith("fixture_")}
    size, p = bodies["fixture_0_troffer"]
    assert size[0] < 0.6 < size[1] < 1.2 and p[2] > room.scene.plane_height
    assert p[0] == pytest.approx(2.1) and p[1] == pytest.approx(1.8)


def test_walls_close_the_room_and_the_platform_keeps_its_margin(tmp_path):
    room = load_room(write_room(tmp_path, [(0, 0), (3.6, 0), (3.6, 1.8), (1.8, 1.8),
                                           (1.8, 3.6), (0, 3.6)]))  # an L
    walls = [b for b in room.scene.obstacles if b[0].startswith("wall_") and "angle" not in b[0]]
    assert len(walls) == 6
    # no wall box reaches into the room: a small probe just inside every face, and at the
    # inner corner, is clear of all of them
    from gco import _core

    scene = _core.Scene()
    for n, s, p in walls:
        scene.add_obstacle(_core.OrientedBox(n, s, p))
    scene.set_carried(_core.OrientedBox("probe", np.full(3, 0.02), np.array([0, 0, 0, 0, 0, 0, 1.0])))
    for x, y in [(0.05, 1.0), (1.0, 0.05), (3.55, 0.9), (2.7, 1.75), (1.75, 2.7), (1.0, 3.55),
                 (1.7, 1.7)]:
        assert scene.check_pose(np.array([x, y, 1.0, 0, 0, 0, 1.0])) is None, (x, y)
    # and just outside each face, inside the wall, it is not
    for x, y in [(-0.05, 1.0), (1.0, -0.05), (3.65, 0.9), (2.7, 1.85), (1.85, 2.7), (1.0, 3.65)]:
        assert scene.check_pose(np.array([x, y, 1.0, 0, 0, 0, 1.0])) is not None, (x, y)
    half = 0.45 + 0.1
    assert room.stands(half + 0.01, half + 0.01, 0.0)
    assert not room.stands(half - 0.02, 1.0, 0.0)
    assert not room.stands(2.5, 2.5, 0.0)          # outside the L
    assert not room.stands(1.8 + 0.3, 1.8, 0.0)    # across the inner corner
    assert all(room.stands(*c) for c in candidates(room))


# ------------------------------------------------------------------------- bad rooms
def test_self_intersection_is_found():
    bowtie = np.array([(0, 0), (2, 2), (2, 0), (0, 2)], float)
    assert self_intersection(bowtie) == (0, 2)
    assert self_intersection(np.array([(0, 0), (2, 0), (2, 2), (0, 2)], float)) is None


@pytest.mark.parametrize("outline, extra, message", [
    ([(0, 0), (3, 3), (3, 0), (0, 3)], "", "not a simple polygon"),
    ([(0, 0), (3, 0), (3, 3), (0, 3)], '[[fixtures]]\nkind = "troffer"\ncell = [4, 2]\n',
     "outside the room's grid"),
    ([(0, 0), (3, 0), (3, 3), (0, 3)], '[[fixtures]]\nkind = "lamp"\ncell = [1, 1]\n',
     "kind must be one of"),
    ([(0, 0), (0.6, 0), (0.6, 0.6), (0, 0.6)], '[[fixtures]]\nkind = "diffuser"\ncell = [0, 0]\n',
     "no cell the robot can install"),
    ([(0, 0), (3, 0), (3, 3), (0, 3)], "[grid.extra]\n", "unknown key"),
    ([(0, 0), (3, 0), (3, 3), (0, 3)], "[platfrom]\n", "did you mean 'platform'"),
])
def test_bad_rooms_are_named_in_one_line(tmp_path, outline, extra, message):
    with pytest.raises(RoomError, match=message) as err:
        load_room(write_room(tmp_path, outline, extra=extra))
    assert "\n" not in str(err.value) and "room.toml" in str(err.value)


def test_a_platform_that_fits_nowhere_is_named(tmp_path):
    from gco.stations import coverage

    path = write_room(tmp_path, [(0, 0), (1.2, 0), (1.2, 1.2), (0, 1.2)])
    text = path.read_text().replace("footprint = [0.9, 0.9]", "footprint = [1.5, 1.5]")
    path.write_text(text)
    with pytest.raises(ValueError, match="fits nowhere"):
        coverage(load_room(path))


def test_the_bundled_office_is_what_its_file_says():
    room = load_room()
    kinds = [k for k, _, _ in room.fixtures]
    assert kinds.count("troffer") == 4 and kinds.count("diffuser") == 1
    cut = [rc for rc in room.cells.values() if rc.cut]
    assert {s for rc in cut for s in rc.cut} == {"+x", "+y"}
    assert all(math.isclose(float(np.min(rc.size[:2])), 0.36 - 0.006 - 0.0025, abs_tol=1e-9)
               for rc in cut)
    assert room.columns and any(n == "supply_duct" for n, _, _ in room.scene.obstacles)


@pytest.mark.slow
def test_a_small_rooms_stations_are_the_brute_force_optimum(tmp_path):
    """The lazy cover (solved on a superset of the coverage, refined against the room) ends at
    the optimum: brute force over the same candidates' final coverage (a superset of the truth
    for the stations not chosen, so its optimum bounds the true one from below) needs as many."""
    from gco.stations import choose_stations, coverage

    room = load_room(write_room(tmp_path, [(0, 0), (3.0, 0), (3.0, 2.4), (0, 2.4)]))
    cov, verifier = coverage(room)
    cover, assignment = choose_stations(room, cov, verifier)
    assert assignment, "no cell installable at all"
    universe = set(assignment)
    assert brute_force([s & universe for s in cov.covers], universe) == len(cover.stations)
    assert cover.optimal and cover.lower_bound == len(cover.stations)
    # every cell is installed from a chosen station or named with why no station installs it
    assert set(assignment) | set(cov.reasons) == set(room.installable)
    assert all(r.startswith("no station installs it") for r in cov.reasons.values())


@pytest.mark.parametrize("outline, extra, footprint, message", [
    ([(0, 0), (3, 3), (3, 0), (0, 3)], "", 0.9, "not a simple polygon"),
    ([(0, 0), (3, 0), (3, 3), (0, 3)], '[[fixtures]]\nkind = "diffuser"\ncell = [7, 1]\n', 0.9,
     "outside the room's grid"),
    ([(0, 0), (0.6, 0), (0.6, 0.6), (0, 0.6)], '[[fixtures]]\nkind = "diffuser"\ncell = [0, 0]\n',
     0.9, "no cell the robot can install"),
    ([(0, 0), (1.2, 0), (1.2, 1.2), (0, 1.2)], "", 1.5, "fits nowhere"),
])
def test_gco_room_refuses_bad_rooms_in_one_line(tmp_path, outline, extra, footprint, message):
    import subprocess
    import sys

    path = write_room(tmp_path, outline, extra=extra)
    path.write_text(path.read_text().replace("footprint = [0.9, 0.9]",
                                             f"footprint = [{footprint}, {footprint}]"))
    run = subprocess.run([sys.executable, "-m", "gco.cli", "room", str(path), "--out",
                          str(tmp_path / "out")], capture_output=True, text=True, timeout=120)
    assert run.returncode == 2, run.stderr
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("gco room: ") and message in lines[0], lines
    assert not (tmp_path / "out" / "room.json").exists()


@pytest.mark.parametrize("turns", [0, 1, 2, 3, -1, 5])
def test_a_demonstration_turned_about_the_base_is_the_same_motion_turned(turns):
    """rotated() against poses composed with the turn about the vertical through the base
    (gco._pose.compose, quaternion products of its own), and the turn keeps what a motion is:
    its times and its speeds along the path."""
    from gco import _core
    from gco._pose import compose, inverse, pose, quat_axis_angle
    from gco.roomrun import rotated

    rng = np.random.default_rng(turns + 7)
    n = 30
    P = rng.normal(size=(n, 3)) + [1.0, 0.5, 2.5]
    Q = rng.normal(size=(n, 4))
    Q /= np.linalg.norm(Q, axis=1, keepdims=True)
    demo = _core.Demonstration(np.linspace(0, 3, n), P, Q)
    about = np.array([0.3, -0.2])
    out = rotated(demo, turns, about)
    turn = compose(pose([*about, 0.0]), compose(pose([0, 0, 0], quat_axis_angle((0, 0, 1),
                                                                              turns * np.pi / 2)),
                                                 inverse(pose([*about, 0.0]))))
    for k in range(n):
        want = compose(turn, np.concatenate([P[k], Q[k]]))
        assert np.allclose(out.positions[k], want[:3], atol=1e-12)
        q = np.asarray(out.orientations[k])
        assert np.allclose(q, want[3:], atol=1e-12) or np.allclose(q, -want[3:], atol=1e-12)
    assert np.allclose(np.linalg.norm(np.diff(out.positions, axis=0), axis=1),
                       np.linalg.norm(np.diff(P, axis=0), axis=1))
    assert np.array_equal(out.time, demo.time)


@pytest.mark.slow
def test_a_small_room_runs_end_to_end(tmp_path):
    """gco room on a 3.0 x 2.4 m room: room.json as documented, the map, a plan file per
    validated cell, tiles that stay where they were seated, and every other cell named."""
    import json

    from gco.planfile import load_plan
    from gco.roomrun import run_room

    path = write_room(tmp_path, [(0, 0), (3.0, 0), (3.0, 2.4), (0, 2.4)])
    out = tmp_path / "out"
    rec = run_room(path, out, jobs=1, quiet=True)
    assert rec == json.loads((out / "room.json").read_text())
    assert (out / "room.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    s = rec["summary"]
    cells = rec["cells"]
    assert s["cells"] == len(cells) == len(load_room(path).cells)
    installed = [e for e in cells if e["status"] == "installed"]
    assert s["installed"] == len(installed) > 0
    assert s["success_rate"] == pytest.approx(100 * len(installed) / s["installable"], abs=0.01)
    assert s["stations"] == len(rec["stations"]) == s["stations_lower_bound"]
    orders = sorted(e["order"] for e in cells if e["order"] is not None)
    assert orders == list(range(len(orders)))
    for e in cells:
        assert e["status"] in ("installed", "failed", "skipped")
        if e["status"] != "installed":
            assert e["reason"], e
        if e["plan"] is not None:
            rec_plan = load_plan(out / e["plan"])
            assert list(rec_plan.cell) == e["cell"] and rec_plan.trajectory is not None
        if e["status"] == "installed":
            assert 0 <= e["volumetric_difference_cm3"] < 30 and e["cycle_s"] > 0
    for st in rec["stations"]:
        assert 0 < st["pose"][0] < 3.0 and 0 < st["pose"][1] < 2.4
    assert 0 < s["tiles_per_hour"] and s["human_tiles_per_hour"] == pytest.approx(19.8, abs=0.1)


@pytest.mark.slow
def test_cell_plans_are_bit_identical_on_the_local_pool_and_on_ray(tmp_path):
    pytest.importorskip("ray")
    from gco.executors import run_cases
    from gco.roomrun import CellTask, RoomSettings, plan_cell

    path = write_room(tmp_path, [(0, 0), (3.6, 0), (3.6, 3.0), (0, 3.0)])
    room = load_room(path)
    station = (0.75, 1.5, math.pi)  # its feed clear of the west wall
    assert room.stands(*station)
    tasks = [CellTask(c, station, ()) for c in ((3, 3), (1, 3), (2, 4))]
    settings = RoomSettings(str(path), None, 3)
    local = run_cases(plan_cell, tasks, settings, jobs=1)
    ray = run_cases(plan_cell, tasks, settings, jobs=2, executor="ray")
    assert any(p.ok for p in local)
    for a, b in zip(local, ray):
        assert (a.cell, a.ok, a.reason, a.skill_cell) == (b.cell, b.ok, b.reason, b.skill_cell)
        if a.ok:
            assert np.array_equal(a.record.trajectory.positions, b.record.trajectory.positions)
            assert np.array_equal(a.record.trajectory.time, b.record.trajectory.time)
            assert np.array_equal(a.record.joints, b.record.joints)
