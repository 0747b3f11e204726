"""The main job (``make demo`` / ``gco demo``): learn the GCO skill from the bundled
demonstrations, plan for a new start and a new target cell, validate, execute in PyBullet,
print the outcome and write the figures."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from . import _core
from .demos import default_bundle, load_demonstrations
from .skill import learn, planner_options, skill_choice
from .starts import phase1_starts, phase2_starts


def run_demo(out: str | Path = "out", scene_path=None, bundle_dir=None, seed: int = 0,
             cell: tuple[int, int] | None = None, stream=sys.stdout) -> int:
    """Returns 0 when the tile ends seated (success), 1 otherwise."""
    from .plots import cylinder_figure, demonstrations_figure
    from .sim import render_execution
    from .worksite import load_worksite

    out = Path(out)
    say = lambda *a: print(*a, file=stream, flush=True)  # noqa: E731
    ws = load_worksite(scene_path)
    if cell is not None:
        ws.cell_center(*cell)  # a cell outside the grid is refused before anything is learnt
    bundle_dir = Path(bundle_dir or default_bundle())
    raw = load_demonstrations(bundle_dir, urdf=ws.urdf)
    skills = {c: learn(d, c) for c, d in sorted(raw.items())}
    say(f"learnt {len(skills)} skills from {sum(map(len, raw.values()))} demonstrations "
        f"in {bundle_dir}")

    if cell is None and not ws.target_cells:
        raise ValueError(f"{ws.path}: the scene lists no [cells] targets; pass a cell")
    cell = tuple(cell) if cell is not None else tuple(ws.target_cells[0])
    if cell in skills:
        raise ValueError(f"cell {cell} was demonstrated; pick a new target cell")
    choice = skill_choice(skills, ws, cell)
    skill = skills[choice.cell]
    _, target_tool = ws.cell_target(*cell)
    robot = ws.robot()
    planner = _core.Planner(robot, ws.fcl_scene(robot))
    start = phase2_starts(ws, cell, 1, seed, planner=planner)[0]
    plan = planner.plan(skill.aligned, start, target_tool, planner_options("GCOT", ws, seed))
    t = plan.times
    say(f"target cell {cell}, {choice}, start {np.round(start[:3], 3).tolist()}"
        f" ({plan.start_case.name})")
    say(f"plan: {plan.status.name}, {len(plan.poses)} waypoints, insertion at {plan.insertion}, "
        f"{len(plan.critical_indices)} critical orientations, eta {plan.similarity_ratio:.3f}")
    say(f"stage times: encode {t.encode_ms:.2f} ms, reproduce {t.reproduce_ms:.2f} ms, "
        f"orientation {t.orientation_ms:.2f} ms, IK {t.ik_ms:.2f} ms "
        f"(plan {t.plan_ms:.2f} ms), validation {t.validation_ms:.2f} ms")

    # Figures: Fig. 5 (demos), Fig. 23 (the skill's own cylinder), Fig. 25 (adapted).
    aligned = np.asarray(skill.aligned.positions)
    demonstrations_figure(raw[skill.cell], aligned, out / "demonstrations.png")
    own_start = phase1_starts(skill, 1, seed, planner, ws)[0]
    _, own_target = ws.cell_target(*skill.cell)
    own = planner.plan(skill.aligned, own_start, own_target, planner_options("GCO-near", ws, seed))
    own_xyz = np.asarray(own.poses)[:, :3]
    cylinder_figure(skill.cylinder, aligned, own_xyz, out / "cylinder.png",
                    insertion=own.insertion, critical=own.critical_indices,
                    title=f"GCO on cell {skill.cell}: cylinder, demos, trajectory")
    moved = np.asarray(_core.translate_to_target(skill.aligned, target_tool[:3]).positions)
    xyz = np.asarray(plan.poses)[:, :3]
    cylinder_figure(plan.cylinder, moved, xyz, out / "adapted_cylinder.png",
                    insertion=plan.insertion, critical=plan.critical_indices,
                    start=start[:3], target=target_tool[:3],
                    title=f"GCOT: adapted to start {plan.start_case.name.lower()} and cell {cell}")

    if plan.status == _core.PlanStatus.IkFailed:
        say(f"outcome: ik_failed at waypoint {plan.first_ik_failure}")
        return 1
    if plan.status == _core.PlanStatus.Collision:
        c = plan.collision.first
        say(f"validation: {c.body} would hit {c.obstacle} at waypoint {c.waypoint}; executing "
            "anyway to show it")
    outcome = render_execution(ws, plan.joints, cell, out / "execution.png", robot=robot)
    say(f"outcome: {outcome.status}, volumetric difference "
        f"{outcome.volumetric_difference * 1e6:.2f} cm^3 (threshold {outcome.threshold * 1e6:.1f}"
        f" cm^3){', ' + outcome.message if outcome.message else ''}")
    say(f"figures: {', '.join(str(out / f) for f in ('demonstrations.png', 'cylinder.png', 'adapted_cylinder.png', 'execution.png'))}")
    return 0 if outcome.success else 1
