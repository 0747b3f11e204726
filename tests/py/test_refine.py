"""Human-in-the-loop refinement on the obstacle scenes, demonstrators, approval.

Independent truths: the FCL validation says the unrefined plan collides and PyBullet (a second
engine) confirms that executing it collides; after refinement FCL finds the plan clear and
PyBullet seats the tile."""

from pathlib import Path

import numpy as np
import pytest

import gco
from gco.approval import approve_and_execute
from gco.demonstrators import ExpertDemonstrator, FileDemonstrator, NoDemonstration
from gco.demos import default_bundle, load_demonstrations
from gco.experiments.hitl import HITL_SCENES, scene_obstacles
from gco.refine import refine
from gco.sim import World
from gco.skill import planner_options
from gco.starts import clear_starts
from gco.worksite import DEFAULT_CLEARANCE, SCENES_DIR, load_worksite

CELL = (2, 5)
#: the target cell each obstacle scene is built around (the sprinkler pipe crosses the approach
#: to (5, 2); the others sit by (2, 5))
SCENE_CELL = {"sprinkler_pipe.toml": (5, 2)}
RAW = load_demonstrations(default_bundle())


@pytest.fixture
def default_site(worksite, robot, planner):
    return worksite, robot, planner


@pytest.mark.slow
@pytest.mark.parametrize("scene", HITL_SCENES)
def test_obstacle_makes_the_plan_collide_and_refinement_clears_it(scene, default_site):
    ws = load_worksite(SCENES_DIR / scene)
    new = scene_obstacles(ws) - scene_obstacles(default_site[0])
    assert new  # (the sprinkler pipe comes with its hanger rods)
    cell = SCENE_CELL.get(scene, CELL)
    robot = ws.robot()
    planner = gco.Planner(robot, ws.fcl_scene(robot, clearance=DEFAULT_CLEARANCE))
    skill_cell = ws.demonstration_cell_for(*cell)
    demos = RAW[skill_cell]
    _, target = ws.cell_target(*cell)
    aligned = gco.preprocess(list(demos), gco.PreprocessOptions()).aligned
    expert = ExpertDemonstrator(seed=11)
    with World(ws) as world:
        # starts from a seed the scenes were not designed with: most unrefined plans collide
        # (FCL) and PyBullet agrees, and every PyBullet collision was predicted
        cases = []
        starts = clear_starts(ws, cell, 4, seed=11)
        for start in starts:
            # without the obstacle the same case plans clean: the obstacle is what breaks it
            clean = default_site[2].plan(aligned, start, target, planner_options("GCOT", ws, 0))
            assert clean.status == gco.PlanStatus.Ok
            plan = planner.plan(aligned, start, target, planner_options("GCOT", ws, 0))
            out = world.execute(plan.joints, cell, robot=robot)
            if out.status == "collided":
                assert plan.status == gco.PlanStatus.Collision, "PyBullet collision not predicted"
                assert out.first_contact.body in new
            if plan.status == gco.PlanStatus.Collision:
                assert plan.collision.first.obstacle in new
                if out.status == "collided":
                    cases.append(start)
        assert len(cases) >= 2, f"only {len(cases)} of {len(starts)} unrefined plans collide"
        # refinement clears the collision (FCL, checked again in a scene built anew) and the
        # tile seats (PyBullet) in most of those cases (hitl experiment: 80-100 %)
        cleared = 0
        for start in cases[:3]:
            res = refine(planner, ws, demos, cell, start, expert, max_rounds=3,
                         skill_cell=skill_cell)
            assert res.rounds[0].plan_status == "Collision"
            assert any(n in res.rounds[0].collision for n in new) and res.rounds[0].demonstrated
            if not res.collision_free:
                continue
            assert 1 <= res.demonstrations_added <= 3
            assert res.rounds[-1].guide == len(res.demonstrations) - 1
            fresh = ws.fcl_scene(robot)
            assert fresh.sweep_joints(res.plan.joints, True, False).collision_free
            out = world.execute(res.plan.joints, cell, robot=robot)
            assert out.status == "success", out.message
            cleared += 1
        expert.close()
        assert cleared >= max(1, len(cases[:3]) - 1), f"{cleared} of {len(cases[:3])} cleared"


def test_the_corrective_demonstration_keeps_its_index_and_leads_the_plan(default_site):
    """preprocess keeps the input order: the new demo (last) ends at its own end, translated
    so its index in the set is the guide (the shift itself is tested in tests/cpp)."""
    ws, robot, planner = default_site
    skill_cell = ws.demonstration_cell_for(*CELL)
    # The ideal set: its demos end at rest, so DTW maps the last sample onto the last sample
    # (a noisy end is matched to a run of samples, whose middle is taken).
    ideal = load_demonstrations(default_bundle().with_name("demos_ideal"))
    demos = list(ideal[skill_cell])
    extra = ideal[(1, 3)][0]  # any demonstration: its end tells it apart
    opts = gco.PreprocessOptions()
    # The paper's steps alone: the marker demo is of another cell (an outlier on purpose), and
    # smoothing would move the ends this test reads.
    opts.smooth, opts.reject_outliers, opts.max_disagreement = False, False, 0.0
    pre = gco.preprocess(demos + [extra], opts)
    ends = np.asarray(pre.aligned.positions)[:, -1, :]
    np.testing.assert_allclose(ends[-1], np.asarray(extra.positions)[-1], atol=1e-5)
    for d, e in zip(demos, ends[:-1]):
        np.testing.assert_allclose(e, np.asarray(d.positions)[-1], atol=1e-5)


def test_without_a_demonstrator_one_round_and_no_change(default_site):
    ws = load_worksite(SCENES_DIR / "cable_tray.toml")
    robot = ws.robot()
    planner = gco.Planner(robot, ws.fcl_scene(robot))
    start = clear_starts(ws, CELL, 1, seed=0)[0]
    res = refine(planner, ws, RAW[(3, 5)], CELL, start, None)
    assert len(res.rounds) == 1 and not res.collision_free and res.demonstrations_added == 0


def test_file_demonstrator_in_order_then_exhausted(tmp_path):
    from gco.demos import save_bundle, save_csv

    a, b = RAW[(3, 5)][:2]
    save_csv(tmp_path / "a.csv", a)
    save_bundle(tmp_path / "b.npz", [b], [(3, 5)])
    fd = FileDemonstrator([tmp_path / "a.csv", tmp_path / "b.npz"])
    ws = load_worksite()
    got = [fd.demonstrate(ws, CELL, None, "") for _ in range(2)]
    np.testing.assert_allclose(np.asarray(got[0].positions), np.asarray(a.positions))
    np.testing.assert_allclose(np.asarray(got[1].positions), np.asarray(b.positions))
    with pytest.raises(NoDemonstration):
        fd.demonstrate(ws, CELL, None, "")
    with pytest.raises(ValueError, match=".csv"):
        FileDemonstrator([tmp_path / "x.txt"])


def _in_target_cell(ws, demo):
    """A recorded demonstration of CELL, as a demonstrator gives it (refine translates it onto
    the skill's cell): here one of the skill's own, moved to CELL."""
    from gco.refine import _translated

    return _translated(demo, ws.cell_center(*CELL) - ws.cell_center(3, 5))


def test_a_rejecting_approver_leads_to_a_corrective_demonstration(default_site, tmp_path):
    """In the clean scene the plan is fine, but the approver says no once: a demonstration is
    asked for (from the file demonstrator) and the next plan is guided by it."""
    ws, robot, planner = default_site
    from gco.starts import phase2_starts

    start = phase2_starts(ws, CELL, 1, 0)[0]
    answers = iter([False, True])
    fd = FileDemonstrator.__new__(FileDemonstrator)
    fd.demos, fd.next = [_in_target_cell(ws, RAW[(3, 5)][0])], 0
    res = refine(planner, ws, RAW[(3, 5)], CELL, start, fd, max_rounds=2,
                 approve=lambda plan: next(answers))
    assert [r.plan_status for r in res.rounds] == ["Ok", "Ok"]
    assert res.rounds[0].collision == "rejected by the approver" and res.rounds[0].demonstrated
    assert res.rounds[1].guide == 4 and len(res.demonstrations) == 5


def test_approval_no_prevents_execution_and_raising_propagates():
    ws = load_worksite()
    q = np.zeros((3, 6))
    res = approve_and_execute(q, ws, CELL, approve=lambda: False)
    assert not res.approved and res.outcome is None

    def boom():
        raise RuntimeError("approver crashed")

    with World(ws) as world:
        before = world.joint_positions().copy()
        with pytest.raises(RuntimeError, match="crashed"):
            approve_and_execute(q + 0.3, ws, CELL, approve=boom, world=world)
        np.testing.assert_array_equal(world.joint_positions(), before)  # nothing moved


def test_refine_rejects_bad_arguments(default_site):
    ws, robot, planner = default_site
    start = np.array([1.0, -0.6, 2.3, 0, 0, 0, 1])
    with pytest.raises(ValueError, match="max_rounds"):
        refine(planner, ws, RAW[(3, 5)], CELL, start, None, max_rounds=-1)
    with pytest.raises(ValueError, match="shift_ratio"):
        refine(planner, ws, RAW[(3, 5)], CELL, start, None, shift_ratio=1.5)


@pytest.mark.slow
@pytest.mark.parametrize("ext", (".json", ".npz"))
def test_a_plan_file_carries_its_cylinder(default_site, tmp_path, ext):
    """Re-encoded from the file, the cylinder is the plan's own (an adapted one: the start is
    outside the demonstrations' cylinder), and previewing the file draws it."""
    from gco.approval import preview
    from gco.planfile import cylinder_of, load_plan, plan_record, save_plan

    ws, _, planner = default_site
    from gco.skill import learn

    skill = learn(RAW[(3, 5)], (3, 5))
    start = clear_starts(ws, CELL, 1, seed=3)[0]
    _, target = ws.cell_target(*CELL)
    plan = planner.plan(skill.aligned, start, target, planner_options("GCOT", ws, 3))
    assert plan.start_case == gco.StartCase.Outside  # the cylinder is not the skill's
    rec = load_plan(save_plan(tmp_path / f"plan{ext}", plan_record(plan, ws, CELL, start)))
    cyl = cylinder_of(rec)
    assert cyl.sections == plan.cylinder.sections
    np.testing.assert_allclose(cyl.axis, plan.cylinder.axis, atol=1e-12)
    np.testing.assert_allclose(cyl.areas, plan.cylinder.areas, rtol=1e-9)
    assert not np.allclose(np.asarray(cyl.areas)[:50], np.asarray(skill.cylinder.areas)[:50])
    assert rec.critical_indices == [int(i) for i in plan.critical_indices]
    files = preview(rec, ws, tmp_path / "pv")["files"]
    assert Path(files["cylinder"]).stat().st_size > 10_000


def test_follow_guide_keeps_the_refined_plan_by_the_correction(default_site):
    """Our extension against the paper's reading, same inputs: with follow_guide the whole
    re-planned path stays near the corrective demonstration (rho = 0.9 of the way from the axis),
    with the first-waypoint shift alone it returns toward the average."""
    from gco.starts import phase2_starts

    ws, robot, planner = default_site
    start = phase2_starts(ws, CELL, 1, 4)[0]
    nearest = {}
    for follow in (True, False):
        fd = FileDemonstrator.__new__(FileDemonstrator)
        fd.demos, fd.next = [_in_target_cell(ws, RAW[(3, 5)][2])], 0
        answers = iter([False, True])
        res = refine(planner, ws, RAW[(3, 5)], CELL, start, fd, max_rounds=1,
                     approve=lambda plan: next(answers), follow_guide=follow)
        assert res.follow_guide is follow and res.as_dict()["follow_guide"] is follow
        guide = np.asarray(res.plan.cylinder.positions)[res.guide]
        path = np.asarray(res.plan.poses)[:, :3]
        d = np.linalg.norm(path[:, None, :] - guide[None, ::3, :], axis=2).min(axis=1)
        nearest[follow] = float(np.mean(d))
    assert nearest[True] < 0.5 * nearest[False], nearest


def test_the_expert_goes_low_first_only_where_something_hangs_below_the_grid():
    from gco.expert import ObstacleAwareExpert

    for scene, first in (("duct_over_cell.toml", "straight"), ("sprinkler_pipe.toml", "low"),
                         ("cable_tray.toml", "low")):
        expert = ObstacleAwareExpert(load_worksite(SCENES_DIR / scene))
        try:
            routes = expert.routes()
            assert routes[0].altitude == first, scene
            # every way a worker tries: heights, both sides, both rises, then the other twist
            assert {r.altitude for r in routes} == {"straight", "low", "high"}
            assert {r.side for r in routes} == {-1, 0, 1} and {r.rise for r in routes} == {"late", "early"}
            twists = [r.twist for r in routes]
            assert twists.index(-1) > len(routes) // 2 and set(twists[twists.index(-1):]) == {-1}
            # routes given already go last
            assert expert.routes(given=[routes[0]])[-1] == routes[0]
        finally:
            expert.world.close()


# ------------------------------------------------------------------------------- route search
def _scene_with(tmp_path, base, name, size, position):
    """`base` scene with one more box obstacle (gco.obstacles' writer)."""
    from gco.obstacles import scene_text

    out = tmp_path / f"{name}.toml"
    out.write_text(scene_text(base, out, CELL, name, size, position, "test"))
    return load_worksite(out)


def _first_route_path(ws, start, rng):
    """The path of the first route an expert with something below the grid tries, from a copy
    of `rng` (the search draws the same)."""
    import copy

    from gco.expert import ObstacleAwareExpert

    e = ObstacleAwareExpert(ws)
    try:
        e.altitudes = e.ALTITUDES  # as in a scene with an obstacle below the grid
        r = copy.deepcopy(rng)
        route = e.routes()[0]
        prm, vias = e.draw_from(r, CELL, start, route)
        return route, e.path_from(CELL, prm, start, vias, r)[1]
    finally:
        e.world.close()


def test_the_route_search_finds_a_way_where_the_first_route_collides(tmp_path):
    """A box put on the first route's way under the grid: that route is refused on it, a later
    one clears it, and the correction given is clear in a scene built anew (FCL) and kept the
    expert's clearance from the box (FCL distance)."""
    from gco.expert import ObstacleAwareExpert, expert_rng

    base = load_worksite()
    start = clear_starts(base, CELL, 1, seed=0)[0]
    rng = expert_rng(5, CELL)
    from gco.obstacles import _tile_points

    route0, P0 = _first_route_path(base, start, rng)
    assert route0.altitude == "low"
    i = int(np.argmin(P0[:, 2]))  # in the low transit
    assert P0[i, 2] < start[2] - 0.03  # (the construction: that route dips well under the start)
    corners = _tile_points(base, P0[i:i + 1])[0, 1:]
    far = corners[np.argmax(np.linalg.norm(corners[:, :2] - base.base_pose[:2], axis=1))]
    # a small box on the tile's corner farthest from the robot, there: out of the arm's way
    ws = _scene_with(tmp_path, base.path, "blocker", [0.05, 0.05, 0.05], far - [0, 0, 0.01])
    e = ObstacleAwareExpert(ws)
    try:
        T, P, out, tried = e.demonstrate_from(CELL, start, rng)
        first = e.attempts[0]
        assert first.params.route == route0 and first.obstacle == "blocker"
        assert tried > 1 and e.last.route != route0 and out.success
        robot = ws.robot()
        assert ws.fcl_scene().sweep_poses(P, True, False).collision_free
        assert ws.fcl_scene(robot).sweep_joints(e.last.joints, True, False).collision_free
        assert e.distance_to("blocker", e.last.joints, P) >= DEFAULT_CLEARANCE - 1e-4
    finally:
        e.world.close()


def test_a_refused_plan_makes_the_next_correction_differ_where_it_failed(tmp_path):
    """The plan guided by the first correction is refused on an obstacle (a Refusal of round 1):
    the next correction passes that obstacle KEEP_OUT_STEP farther than the first did, and
    differs from it where the plan failed."""
    from gco.expert import ObstacleAwareExpert, expert_rng
    from gco.refine import Refusal

    ws = load_worksite(SCENES_DIR / "cable_tray.toml")
    start = clear_starts(ws, CELL, 1, seed=0)[0]
    e = ObstacleAwareExpert(ws)
    try:
        e.demonstrate_from(CELL, start, expert_rng(1, CELL))
        c1 = e.last
        # where the first correction comes closest to the tray: the refused plan failed there
        tile = e.alone("cable_tray")
        near = [tile.sweep_poses(c1.poses[i:i + 1], False, True).min_distance
                for i in range(len(c1.poses))]
        k = int(np.argmin(near))
        at = c1.poses[k, :3]
        d1 = e.distance_to("cable_tray", c1.joints, c1.poses, at)
        r0 = Refusal("obstacle", "tile hits cable_tray", "cable_tray", "tile", 300, round=0)
        r1 = Refusal("obstacle", "tile hits cable_tray", "cable_tray", "tile", k,
                     c1.poses[k], 0.9, round=1)
        e.demonstrate_from(CELL, start, expert_rng(2, CELL), refusals=[r0, r1], given=[c1])
        c2 = e.last
        d2 = e.distance_to("cable_tray", c2.joints, c2.poses, at)
        step = ObstacleAwareExpert.KEEP_OUT_STEP["obstacle"]
        [(name, where, least)] = e.keep_out
        assert name == "cable_tray" and least == pytest.approx(d1 + step)
        np.testing.assert_allclose(where, at)
        assert d2 >= d1 + step - 1e-6, (d1, d2)  # (inf: nowhere near that place any more)
        # at the failing place, the new correction is elsewhere
        gap = np.min(np.linalg.norm(c2.poses[:, :3] - c1.poses[k, :3], axis=1))
        assert gap > 0.5 * step, gap
    finally:
        e.world.close()


def test_learning_from_refusals():
    """Round-0 refusals (the unrefined plan) teach nothing; a refusal against a robot link adds
    ROBOT_STEP to the tile's clearance from the robot; relaxed (share 0) nothing is asked."""
    from gco.expert import ObstacleAwareExpert
    from gco.refine import Refusal

    e = ObstacleAwareExpert(load_worksite())
    try:
        e.learn([Refusal("robot", "tile hits link_3", "link_3", "tile", 5, round=0)], [])
        assert e.robot_clearance == e.start_clearance and e.keep_out == []
        given = [None, None]
        refusals = [Refusal("robot", "x", "link_3", "tile", 5, round=1),
                    Refusal("self", "x", "link_2", "link_5", 9, round=2)]
        e.learn(refusals, given)
        assert e.robot_clearance == pytest.approx(e.start_clearance + 2 * e.ROBOT_STEP)
        e.learn(refusals, given, share=0.0)
        assert e.robot_clearance == e.start_clearance
    finally:
        e.world.close()


def test_a_blocked_cell_names_what_blocks_every_route(tmp_path):
    """A box filling the space under the target cell: no route clears it, and the expert, then
    refine, name it (and how close the best route came)."""
    from gco.demonstrators import ExpertDemonstrator
    from gco.expert import DemonstrationFailed, ObstacleAwareExpert, expert_rng

    base = load_worksite()
    c = base.cell_center(*CELL)
    ws = _scene_with(tmp_path, base.path, "blocker", [1.6, 1.6, 0.12],
                     [c[0], c[1], base.plane_height - 0.09])
    start = clear_starts(ws, CELL, 1, seed=0)[0]
    e = ObstacleAwareExpert(ws)
    try:
        with pytest.raises(DemonstrationFailed, match="blocker blocks every route") as exc:
            e.demonstrate_from(CELL, start, expert_rng(0, CELL), max_attempts=6)
        assert exc.value.obstacle == "blocker" and "closest" in str(exc.value)
    finally:
        e.world.close()
    robot = ws.robot()
    planner = gco.Planner(robot, ws.fcl_scene(robot, clearance=DEFAULT_CLEARANCE))
    d = ExpertDemonstrator(max_attempts=6)
    try:
        res = refine(planner, ws, RAW[(3, 5)], CELL, start, d, max_rounds=2)
    finally:
        d.close()
    assert not res.collision_free and res.blocked_by == "blocker"
    assert "blocker blocks every route" in res.rounds[-1].collision


class _Recording(FileDemonstrator):
    """A FileDemonstrator that keeps what it was told."""

    def demonstrate(self, worksite, cell, start_pose, collision):
        self.told.append(collision)
        return super().demonstrate(worksite, cell, start_pose, collision)


def test_refine_tells_the_demonstrator_where_each_plan_failed_and_searches_rho(default_site):
    """Each call gets a Refusal: kind, obstacle, waypoint, pose, and the history of the
    refinement; after a correction every rho of the search is tried until one validates, and
    the round says which were tried and which was kept."""
    from gco.refine import SHIFT_RATIOS, Refusal

    ws = load_worksite(SCENES_DIR / "cable_tray.toml")
    robot = ws.robot()
    planner = gco.Planner(robot, ws.fcl_scene(robot, clearance=DEFAULT_CLEARANCE))
    start = clear_starts(ws, CELL, 1, seed=0)[0]
    fd = _Recording.__new__(_Recording)
    # the skill's own demonstrations as corrections: they pass where the others do, into the tray
    fd.demos, fd.next, fd.told = [_in_target_cell(ws, d) for d in RAW[(3, 5)][:2]], 0, []
    res = refine(planner, ws, RAW[(3, 5)], CELL, start, fd, max_rounds=2)
    assert isinstance(fd.told[0], Refusal) and fd.told[0].round == 0
    assert fd.told[0].kind == "obstacle" and fd.told[0].obstacle == "cable_tray"
    assert str(fd.told[0]) == res.rounds[0].collision.split(" (")[0]
    assert fd.told[0].pose.shape == (7,) and fd.told[0].waypoint >= 0
    r1 = res.rounds[1]
    assert r1.shift_ratios_tried[0] == 0.9
    if r1.plan_status == "Collision":  # every rho tried, the history grows by them all
        assert r1.shift_ratios_tried == [0.9, *SHIFT_RATIOS]
        assert len(fd.told[1].history) == 1 + len(r1.shift_ratios_tried)
        assert {r.round for r in fd.told[1].history} == {0, 1}
    else:
        assert r1.shift_ratio == r1.shift_ratios_tried[-1]
    # the paper's reading keeps rho fixed
    fd.next, fd.told = 0, []
    paper = refine(planner, ws, RAW[(3, 5)], CELL, start, fd, max_rounds=1, follow_guide=False)
    assert paper.rounds[1].shift_ratios_tried == [0.9]
