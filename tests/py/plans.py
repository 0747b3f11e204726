"""A small plan file that passes the schema (status Collision, so no trajectory), for tests that
spoil one field of it."""

from __future__ import annotations

from gco.planfile import FORMAT

JOINTS = [f"joint_a{i}" for i in range(1, 7)]
SHA = "0" * 64


def minimal_plan_dict() -> dict:
    return {"format": FORMAT, "scene": "x", "cell": [2, 5], "joints": [[0.0] * 6] * 2,
            "poses": [[0.0] * 6 + [1.0]] * 2, "start": [0.0] * 6 + [1.0], "method": "GCOT",
            "status": "Collision", "start_case": "Outside", "base_pose": [0.0] * 6 + [1.0],
            "joint_names": list(JOINTS),
            "bindings": {"scene": {"path": "x", "sha256": SHA}, "urdf": {"path": "y", "sha256": SHA}}}


def approved_plan(directory, cell=(2, 5), seed=0):
    """A real approved GCOT plan file for `cell` on the default scene (JSON) in `directory`,
    with the scene and its URDF copied beside it (so a test may edit them)."""
    import shutil
    from pathlib import Path

    import gco
    from gco.demos import default_bundle, load_demonstrations
    from gco.planfile import plan_record, save_plan
    from gco.skill import learn, planner_options
    from gco.starts import phase2_starts
    from gco.worksite import DEFAULT_SCENE, load_worksite

    directory = Path(directory)
    scene = directory / "scene.toml"
    shutil.copy(DEFAULT_SCENE, scene)
    urdf_dir = load_worksite(DEFAULT_SCENE).urdf.parent
    scene.write_text(scene.read_text().replace('"../urdf/', f'"{urdf_dir}/'))
    ws = load_worksite(scene)
    robot = ws.robot()
    raw = load_demonstrations(default_bundle())
    skill_cell = ws.skill_choice(*cell).cell
    skill = learn(raw[skill_cell], skill_cell)
    start = phase2_starts(ws, cell, 1, seed)[0]
    plan = gco.Planner(robot, ws.fcl_scene(robot)).plan(
        skill.aligned, start, ws.cell_target(*cell)[1], planner_options("GCOT", ws, seed))
    assert plan.status == gco.PlanStatus.Ok
    rec = plan_record(plan, ws, cell, start, robot=robot, demonstrations=raw,
                      demonstrations_path=default_bundle(), extra=dict(approved=True))
    return save_plan(directory / "plan.json", rec), scene
