"""gco.Planner from Python: the methods end to end on a few cases (planned in C++, executed in
PyBullet), the outcome classes they must produce, and bad input."""

import numpy as np
import pytest

import gco
from gco.experiments import phase1_cases, phase2_cases, run_case, summarize
from gco.skill import planner_options


@pytest.fixture
def site(worksite):
    return worksite


def _first(cases, cell):
    return [c for c in cases if c.skill_cell == cell]


@pytest.mark.slow
@pytest.mark.parametrize("seed", [3, 11])
def test_phase1_methods_end_to_end(skills, seed):
    """One start per cylinder: GCO with every near-plane critical orientation seats the tile;
    GC (orientation left to position-only IK) cannot pass the grid; a single critical orientation
    is not enough in this grid (the tile hits a tee after it)."""
    cases = phase1_cases(skills, ["GC", "GCO-1", "GCO-near"], starts=1, seed=seed)
    results = [run_case(c) for c in cases]
    by = {m: [r for r in results if r.case.method == m] for m in ("GC", "GCO-1", "GCO-near")}
    assert all(r.status == "success" for r in by["GCO-near"]), [r.message for r in by["GCO-near"]]
    assert all(r.status in ("unable_to_pass", "collided") for r in by["GC"])
    assert all(r.status != "success" for r in by["GCO-1"])
    # The planner's FCL validation predicted every collision PyBullet then saw.
    for r in results:
        if r.status in ("collided", "unable_to_pass"):
            assert r.plan_status == "Collision", r.message
    summary = summarize(results)
    assert summary["GCO-near"]["success_rate"] == 100.0
    assert summary["GC"]["success"] == 0
    assert summary["GCO-near"]["median_plan_ms"] > 0


@pytest.mark.slow
def test_phase2_methods_end_to_end(site, skills):
    """New cells, starts outside the cylinder: GCOT seats the tile, GCT does not."""
    targets = [(2, 5), (5, 2)]
    cases = phase2_cases(skills, site, ["GCT", "GCOT"], starts=1, seed=5, targets=targets)
    results = [run_case(c) for c in cases]
    for r in results:
        if r.case.method == "GCOT":
            assert r.status == "success", r.message
            assert r.volumetric_difference <= site.volumetric_threshold()
        else:
            # position-only IK leaves the orientation free: the tile may also swing into the arm
            assert r.status in ("unable_to_pass", "collided", "hit_robot"), r.status


def test_phase2_rejects_a_demonstrated_target(site, skills):
    with pytest.raises(ValueError, match="used by a demonstration"):
        phase2_cases(skills, site, ["GCOT"], starts=1, targets=[(3, 5)])


def test_plan_reports_stage_times_and_critical_orientations(site, skills, planner):
    skill = skills[(3, 5)]
    start = _first(phase1_cases(skills, ["GCO-near"], starts=1, seed=1), (3, 5))[0].start
    _, target = site.cell_target(3, 5)
    plan = planner.plan(skill.aligned, start, target, planner_options("GCO-near", site))
    assert plan.status == gco.PlanStatus.Ok
    assert plan.start_case == gco.StartCase.InsideCylinder
    assert plan.poses.shape == (1500, 7) and plan.joints.shape == (1500, 6)
    t = plan.times
    assert t.plan_ms == pytest.approx(t.encode_ms + t.reproduce_ms + t.orientation_ms + t.ik_ms)
    assert t.validation_ms > 0
    idx = plan.critical_indices
    assert len(idx) > 10 and np.all(np.diff(idx) > 0)
    # Near-plane rule: every critical waypoint lies within the tile's half diagonal of the grid.
    half = np.linalg.norm(site.tile_size) / 2
    assert np.all(np.abs(plan.poses[idx, 2] - site.plane_height) <= half + 1e-9)
    # The path reaches the seated tool pose.
    assert np.linalg.norm(plan.poses[-1, :3] - target[:3]) < 2e-3


def test_more_critical_orientations_cost_almost_nothing(site, skills, planner):
    skill = skills[(5, 3)]
    start = _first(phase1_cases(skills, ["GCO-1"], starts=1, seed=2), (5, 3))[0].start
    _, target = site.cell_target(5, 3)
    one = planner.plan(skill.aligned, start, target, planner_options("GCO-1", site))
    every = planner.plan(skill.aligned, start, target, planner_options("GCO-every", site))
    assert len(one.critical_indices) == 1 and len(every.critical_indices) == 1500
    # The orientation stage is a small part of the plan either way (the paper's grew 16x).
    assert every.times.orientation_ms < 0.5 * every.times.plan_ms


def test_bad_input_raises_value_error(site, skills, planner):
    skill = skills[(3, 5)]
    _, target = site.cell_target(3, 5)
    o = planner_options("GCO-1", site)
    with pytest.raises(ValueError, match="start"):
        planner.plan(skill.aligned, [0, 0, 0, 0, 0, 0, 2], target, o)
    with pytest.raises(ValueError, match="target"):
        planner.plan(skill.aligned, target, [np.nan] * 7, o)
    with pytest.raises(ValueError, match="seed_q"):
        planner.plan(skill.aligned, target, target, o, seed_q=[0.0] * 4)
    with pytest.raises(ValueError, match="unknown method"):
        gco.PlannerOptions(method="GCX")
    with pytest.raises(ValueError, match="no option"):
        gco.PlannerOptions(colour="red")
    with pytest.raises(ValueError, match="shift_ratio"):
        gco.PlannerOptions(shift_ratio=2.0)
    with pytest.raises(ValueError, match="unknown method"):
        planner_options("GCQ", site)
    aligned = gco.AlignedSet(np.asarray(skill.aligned.positions)[:2],
                             np.asarray(skill.aligned.orientations)[:2])
    with pytest.raises(ValueError, match="at least 3"):
        planner.plan(aligned, target, target, o)


def test_start_samplers_reject_starts_out_of_the_robots_reach(tmp_path):
    """With the base beside a cell (0.6 m from (2, 5), turned 135 degrees), phase-2 starts on
    the robot's side lie over the robot, where IK fails: rejected and redrawn, with why, so no
    case fails at its first waypoint."""
    import re

    from gco.starts import case_seed, phase2_starts
    from gco.worksite import DEFAULT_SCENE, load_worksite

    text = DEFAULT_SCENE.read_text()
    text = re.sub(r"^base_position = .*$", "base_position = [0.6, -0.6, 0.60]", text, flags=re.M)
    text = re.sub(r"^base_yaw = .*$", "base_yaw = 135.0", text, flags=re.M)
    path = tmp_path / "beside.toml"
    path.write_text(text.replace('"../urdf/', f'"{DEFAULT_SCENE.parent.parent}/urdf/'))
    ws = load_worksite(path)
    robot = ws.robot()
    planner = gco.Planner(robot, ws.fcl_scene(robot))
    drawn = phase2_starts(ws, (2, 5), 4, 0, planner=planner)
    assert any(r.startswith("IK fails at the start") for r in drawn.rejections)
    for k, s in enumerate(drawn):
        o = planner_options("GCO", ws, case_seed(0, k))
        assert planner.check_start(s, o).ik.ok()
    unchecked = phase2_starts(ws, (2, 5), 4, 0)  # the same stream without the check
    assert any(not planner.check_start(s, planner_options("GCO", ws, case_seed(0, k))).ik.ok()
               for k, s in enumerate(unchecked))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_start_samplers_never_return_a_physically_impossible_start(worksite, planner, skills, seed):
    """Property over seeds and every target cell: each drawn start, stood at as plan() does,
    has neither the tile in the robot nor the robot in itself; the rejections say why."""
    from gco.starts import case_seed, phase1_starts, phase2_starts, robot_contact

    rejected = 0
    for cell in worksite.target_cells:
        drawn = phase2_starts(worksite, tuple(cell), 10, seed, planner=planner)
        assert len(drawn) == 10
        for k, s in enumerate(drawn):
            assert robot_contact(planner, worksite, s, case_seed(seed, k)) is None
        rejected += drawn.rejected
        assert all(" inside " in r or " mm of " in r for r in drawn.rejections)
    for skill in skills.values():
        drawn = phase1_starts(skill, 10, seed, planner, worksite)
        for k, s in enumerate(drawn):
            assert robot_contact(planner, worksite, s, case_seed(seed, k)) is None
    # Without the planner the same sampler does draw impossible ones (the check is not vacuous).
    if seed == 0:
        bad = [s for cell in worksite.target_cells
               for s in phase2_starts(worksite, tuple(cell), 10, seed)
               if robot_contact(planner, worksite, s) is not None]
        assert bad or rejected == 0


@pytest.mark.slow
def test_accepted_starts_leave_the_tile_clear_of_the_arm_in_pybullet(worksite, planner):
    """Independent truth for the start check: PyBullet, standing the arm where check_start
    does, finds the tile no nearer any link than PlannerOptions.start_clearance minus what its
    contact model and FCL's part by (under 1 mm on a cylinder) for every accepted start of every
    target cell, and never the 0.5 mm penetration that would make the execution hit_robot."""
    pytest.importorskip("pybullet")
    from gco.sim import World
    from gco.skill import planner_options
    from gco.starts import case_seed, phase2_starts

    world = World(worksite)
    try:
        p = world.p
        nearest = []
        for cell in worksite.target_cells:
            for k, s in enumerate(phase2_starts(worksite, tuple(cell), 6, 5, planner=planner)):
                st = planner.check_start(s, planner_options("GCO", worksite, case_seed(5, k)))
                world.set_joints(np.asarray(st.ik.q))
                world.grasp()
                p.performCollisionDetection()
                d = [pt[8] for pt in p.getClosestPoints(world.tile, world.robot, 0.01)
                     if pt[4] not in world.holding]
                nearest.append(min(d, default=0.01))
        clearance = gco.PlannerOptions().start_clearance
        assert min(nearest) > clearance - 1e-3, sorted(nearest)[:5]
    finally:
        world.close()
