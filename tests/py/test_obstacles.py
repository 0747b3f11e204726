"""Generated obstacle scenes (gco.obstacles): seeded, loadable, and their obstacle really breaks
the unrefined plan.

Independent truth: the plans are made again here with the planner (base scene: validated;
generated scene: refused on the generated obstacle), not read from the generator's record."""

import numpy as np
import pytest

import gco
from gco.obstacles import KINDS, generate_scenes, scene_text
from gco.skill import planner_options, skill_choice
from gco.starts import case_seed, clear_starts
from gco.worksite import DEFAULT_CLEARANCE, DEFAULT_SCENE, load_worksite


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """Scenes of seeds 3 (twice, in two directories) and 4."""
    root = tmp_path_factory.mktemp("gen")
    return {name: generate_scenes(2, seed, root / name)
            for name, seed in (("a", 3), ("b", 3), ("c", 4))}


def test_same_seed_same_scenes_another_seed_others(made):
    a, b, c = made["a"], made["b"], made["c"]
    assert [g.path.read_text() for g in a] == [g.path.read_text() for g in b]
    assert [g.path.name for g in a] == [g.path.name for g in b]
    obstacles = lambda gs: [(g.kind, g.cell, tuple(np.round(g.position, 4))) for g in gs]
    assert obstacles(a) != obstacles(c)
    assert len({g.path for g in a}) == 2 and all(g.kind in KINDS for g in a + c)


def test_the_obstacle_breaks_the_unrefined_plan(made, skills):
    base = load_worksite()
    robot = base.robot()
    planner0 = gco.Planner(robot, base.fcl_scene(robot, clearance=DEFAULT_CLEARANCE))
    for seed, gs in ((3, made["a"]), (4, made["c"])):
        for g in gs:
            ws = load_worksite(g.path)
            assert ws.target_cells == [g.cell]
            # only the generated obstacle is new
            assert {n for n, _, _ in ws.obstacles} - {n for n, _, _ in base.obstacles} == {g.kind}
            skill = skills[skill_choice(skills, ws, g.cell).cell]
            opts = planner_options("GCOT", ws, case_seed(seed, 0))
            target = ws.cell_target(*g.cell)[1]
            r = ws.robot()
            planner = gco.Planner(r, ws.fcl_scene(r, clearance=DEFAULT_CLEARANCE))
            start = clear_starts(ws, g.cell, 1, seed, planner=planner)[0]
            before = planner0.plan(skill.aligned, start, target, opts)
            after = planner.plan(skill.aligned, start, target, opts)
            assert before.status == gco.PlanStatus.Ok, g.path.name
            assert after.status == gco.PlanStatus.Collision, g.path.name
            assert after.collision.first.obstacle == g.kind
            assert after.collision.first.body == "tile"  # across the tile's way, not the arm's


def test_scene_text_keeps_the_base_and_adds_one_obstacle(tmp_path):
    out = tmp_path / "deep" / "x.toml"
    out.parent.mkdir()
    out.write_text(scene_text(DEFAULT_SCENE, out, (2, 5), "pipe", [1.0, 0.05, 0.05],
                              [0.5, -0.5, 2.5], "test"))
    ws = load_worksite(out)
    assert ws.target_cells == [(2, 5)]
    name, size, at = ws.obstacles[-1]
    assert name == "pipe"
    np.testing.assert_allclose(size, [1.0, 0.05, 0.05])
    np.testing.assert_allclose(at[:3], [0.5, -0.5, 2.5])
    assert ws.urdf == load_worksite().urdf  # the relative URDF path still finds the robot


def test_bad_count_is_one_clear_error(tmp_path):
    with pytest.raises(ValueError, match="count"):
        generate_scenes(0, 0, tmp_path)
