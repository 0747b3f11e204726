"""Rectangular cells and tiles: the 2 x 4 ft imperial scene loads, builds both engines and seats
its tile; the expert's geometry for rectangles; square scenes read as before."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import gco
from gco._pose import pose
from gco.outcome import SUCCESS, classify_outcome
from gco.worksite import DEFAULT_SCENE, SCENES_DIR, load_worksite

pb = pytest.importorskip("pybullet")
SCENE = SCENES_DIR / "ceiling_2x4_imperial.toml"
INCH = 0.0254


@pytest.fixture(scope="module")
def ws():
    return load_worksite(SCENE)


@pytest.fixture(scope="module")
def world(ws):
    from gco.sim import World

    w = World(ws)
    yield w
    w.close()


def _copy(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "scene.toml"
    path.write_text(text.replace('"../urdf/', f'"{SCENES_DIR.parent}/urdf/'))
    return path


def test_a_square_module_reads_as_one_number_or_two(tmp_path):
    a = load_worksite(DEFAULT_SCENE)
    text = DEFAULT_SCENE.read_text()
    assert "module = 0.600" in text
    b = load_worksite(_copy(tmp_path, text.replace("module = 0.600", "module = [0.600, 0.600]")))
    assert np.array_equal(a.module, [0.6, 0.6]) and a.square
    for (na, sa, pa), (nb, sb, pb_) in zip(a.boxes(), b.boxes(), strict=True):
        assert na == nb and np.array_equal(sa, sb) and np.array_equal(pa, pb_)


@pytest.mark.parametrize("old,new,match", [
    ("module = [0.6096, 1.2192]", "module = [0.6096, 1.2192, 1.0]", "grid.module"),
    ("module = [0.6096, 1.2192]", "module = [0.6096, -1.2192]", "grid.module"),
    # the tile turned 90 degrees does not match its cell
    ("size = [0.60325, 1.21285, 0.015875]", "size = [1.21285, 0.60325, 0.015875]", r"tile.size.*\(x\)"),
    # a 1200 tile in a 1219 module would fall through along y
    ("size = [0.60325, 1.21285, 0.015875]", "size = [0.60325, 1.19, 0.015875]", r"tile.size.*\(y\)"),
])
def test_bad_rectangles_name_the_key(tmp_path, old, new, match):
    text = SCENE.read_text()
    assert old in text
    with pytest.raises(ValueError, match=match):
        load_worksite(_copy(tmp_path, text.replace(old, new)))


def test_the_imperial_scene_round_trips(ws):
    assert np.allclose(ws.module, [24 * INCH, 48 * INCH], atol=1e-12)
    assert np.allclose(ws.tile_size, [23.75 * INCH, 47.75 * INCH, 0.625 * INCH], atol=1e-12)
    assert not ws.square
    # 15/16 in tees: a 23 1/16 x 47 1/16 in opening, the tile bears 11/32 in on each flange
    assert np.allclose(ws.opening, [23.0625 * INCH, 47.0625 * INCH], atol=1e-12)
    assert np.allclose(ws.bearing, 11 / 32 * INCH, atol=1e-12)
    boxes = {n: (s, p) for n, s, p in ws.boxes()}
    lo, hi = ws.extent
    for k in range(ws.rows + 1):  # main tees along x, one per 48 in
        s, p = boxes[f"main_tee_{k}_flange"]
        assert p[1] == pytest.approx(lo[1] + k * 48 * INCH) and s[0] > hi[0] - lo[0]
    for k in range(ws.cols + 1):  # cross tees along y, one per 24 in
        s, p = boxes[f"cross_tee_{k}_web"]
        assert p[0] == pytest.approx(lo[0] + k * 24 * INCH) and s[1] > hi[1] - lo[1]
    for row in range(ws.rows):
        for col in range(ws.cols):
            c = ws.cell_center(row, col)
            assert ws.cell_of(c[0], c[1]) == (row, col)
            # 1 mm inside each corner of the cell is still the cell
            for sx in (-1, 1):
                for sy in (-1, 1):
                    x = c[0] + sx * (ws.module[0] / 2 - 1e-3)
                    y = c[1] + sy * (ws.module[1] / 2 - 1e-3)
                    assert ws.cell_of(x, y) == (row, col)


def test_both_engines_seat_the_rectangular_tile(ws, world):
    scene = ws.fcl_scene()  # the tile carried at the tcp: sweep tool poses
    for cell in ws.demonstration_cells + ws.target_cells:
        tile, tool = ws.cell_target(*cell)
        contacts = dict(world.tile_contacts(tile, tolerance=0.01))
        flanges = [d for n, d in contacts.items() if n.endswith("_flange")]
        webs = sorted(d for n, d in contacts.items() if n.endswith("_web"))
        assert len(flanges) == 4 and max(abs(d) for d in flanges) < 1e-6  # on all four
        gap = (ws.module - ws.web_thickness - ws.tile_size[:2]) / 2  # per axis, 2.2 mm
        assert len(webs) == 4 and webs == pytest.approx(sorted([gap[0]] * 2 + [gap[1]] * 2), abs=1e-6)
        for dz, hit in ((-0.001, True), (0.001, False)):  # 1 mm lower: inside the flanges
            probe = pose(tile[:3] + [0, 0, dz])
            assert world.tile_collides(probe) == hit
            swept = scene.sweep_poses(np.array([ws.tool_pose_for_tile(probe)] * 2), True, False)
            assert swept.collision_free != hit
        # the tile turned by 90 degrees collides with the webs in both engines
        turned = pose(tile[:3] + [0, 0, 0.001], [0, 0, math.sin(math.pi / 4), math.cos(math.pi / 4)])
        assert world.tile_collides(turned)
        swept = scene.sweep_poses(np.array([ws.tool_pose_for_tile(turned)] * 2), True, False)
        assert not swept.collision_free


def test_a_rectangular_tile_settled_in_its_cell_passes_the_metric(ws, world):
    p = world.p
    cell = ws.target_cells[0]
    target, _ = ws.cell_target(*cell)
    world.place_probe(pose(target[:3] + [0.0, 0.0, 0.004]))  # dropped from 4 mm
    for _ in range(480):
        world._call(p.stepSimulation)
    final = world.tile_pose()
    assert abs(final[2] - target[2]) < 2e-4  # resting on the flanges
    out = classify_outcome([], final, target, ws.tile_size, ws.plane_height)
    assert out.status == SUCCESS, out.message
    assert out.volumetric_difference < 0.1 * out.threshold
    # the threshold is a 5 mm shift across the long side: L t 5 mm
    length, thickness = float(ws.tile_size[1]), float(ws.tile_size[2])
    assert out.threshold == pytest.approx(length * thickness * 0.005, rel=1e-12)
    for shift, ok in ((0.0045, True), (0.0055, False)):
        placed = pose(target[:3] + [shift, 0, 0])
        o = classify_outcome([], placed, target, ws.tile_size, ws.plane_height)
        assert o.volumetric_difference == pytest.approx(shift * length * thickness, rel=1e-9)
        assert (o.status == SUCCESS) == ok


def test_the_expert_rolls_a_tile_slid_lengthwise_and_passes_the_opening(ws):
    from gco.expert import Expert, expert_rng

    ex = Expert(ws)
    scene = ws.fcl_scene()
    for cell in ws.demonstration_cells:
        _, _, beta_t = ex.cell_axes(cell, 0.0)
        chord, length, o_u, o_n = ex.sides(beta_t)
        assert (chord, length) == (ws.tile_size[0], ws.tile_size[1])  # robot along y of the cell
        assert ex.rolls(cell)
        least = gco.minimum_roll(chord, float(ws.tile_size[2]), o_u)
        for seed in range(3):
            prm = ex.draw(expert_rng(seed, cell), cell)
            # rolled about its length beyond the least roll, not twisted
            lo, hi = (math.radians(v) for v in ex.ROLL_MARGIN)
            assert prm.psi == 0.0 and least + lo <= abs(prm.roll) <= least + hi
            _, P = ex.nominal_path(cell, prm, noise=False)
            rep = scene.sweep_poses(P, True, False)
            assert rep.collision_free, (cell, seed, rep.first.obstacle, rep.first.waypoint)
            # the tool crosses the grid plane inside the cell's opening
            c = ws.cell_center(*cell)
            k = int(np.argmax(P[:, 2] >= ws.plane_height))
            assert np.all(np.abs(P[k, :2] - c[:2]) < ws.opening / 2)
            # and the tile's top stays under the slab
            corners = [gco.OrientedBox("t", ws.tile_size, ws.tile_pose_for_tool(q)) for q in P[::10]]
            assert max(_top(b) for b in corners) < ws.slab_height


def _top(box) -> float:
    from gco._pose import quat_rotate

    h = np.asarray(box.size) / 2
    p = np.asarray(box.pose)
    return max(float(p[2] + quat_rotate(p[3:], h * [sx, sy, sz])[2])
               for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1))


def test_the_expert_refuses_a_cell_its_long_side_cannot_cross(ws):
    from gco.expert import Expert, expert_rng

    ex = Expert(ws)
    cell = (2, 5)  # along +x of the robot: the 1.213 m side would be the chord
    _, _, beta_t = ex.cell_axes(cell, 0.0)
    assert ex.sides(beta_t)[0] == ws.tile_size[1]
    with pytest.raises(ValueError, match=r"cell \(2, 5\).*1\.212. m side"):
        ex.draw(expert_rng(0, cell), cell)


def test_check_scene_names_a_cell_the_tile_cannot_cross_from_the_robot(ws):
    from gco.scenecheck import SceneChecker

    checker = SceneChecker(ws)
    assert checker.check(ws.target_cells[0]).ok
    bad = checker.check((2, 5))  # along +x of the robot
    assert not bad.ok and any("cannot pass" in p for p in bad.problems), bad.problems
    assert str(bad).startswith("target cell (2, 5): the tile's 1.212")


def test_band_shift_is_zero_for_square_tiles(worksite):
    from gco.expert import Expert

    ex = Expert(worksite)
    for beta in (0.0, math.pi / 2, math.pi, -math.pi / 2):
        assert ex.band_shift(beta, math.radians(22.0), math.radians(40.0)) == 0.0
        assert not ex.rolls(worksite.demonstration_cells[0])


def test_the_geometry_functions_from_python(worksite, ws):
    # the near-plane rule's half diagonal, as the planner options computed it before
    for site in (worksite, ws):
        assert gco.component_half_diagonal(site.tile_size) == np.linalg.norm(site.tile_size) / 2
    # the imperial tile at the expert's least twist and tilt passes; untwisted it cannot
    chord, length, thickness = (float(v) for v in ws.tile_size)
    w = gco.slice_width(thickness, math.radians(42.0), ws.tee_depth)
    assert w == pytest.approx(thickness / math.sin(math.radians(42)) + ws.tee_depth / math.tan(math.radians(42)))
    assert gco.slice_fits(chord, w, math.radians(36.0), ws.opening)
    with pytest.raises(RuntimeError, match="does not fit"):
        gco.opening_passage([chord, length, thickness], ws.opening, ws.tee_depth, 0.0)
    p = gco.opening_passage([chord, length, thickness], ws.opening, ws.tee_depth, math.radians(40))
    assert 0 < p.minimum_tilt < math.radians(42.0)
    assert ws.plane_height + p.height < ws.slab_height
    with pytest.raises(ValueError):
        gco.slice_width(thickness, 0.0, ws.tee_depth)


def test_the_kr120_reaches_every_seat_of_the_imperial_scene(ws):
    """IK at each seat and at a tilted pose under it, away from singularities, and no link in
    the grid at the seat (FCL, tile carried)."""
    from test_worksite import reached_cells

    robot = ws.robot()
    scene = ws.fcl_scene(robot)
    for cell, dz, q in reached_cells(ws, robot):
        if dz == 0.0:
            rep = scene.sweep_joints(np.array([q, q]), True, False)
            assert rep.collision_free, (cell, rep.first.body, rep.first.obstacle)
