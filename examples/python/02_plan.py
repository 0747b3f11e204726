"""Plan: adapt the learnt skill to a new start and target cell (GCOT), validate it in FCL and
write the plan file.

    python examples/python/02_plan.py [OUT_DIR]
"""
import sys
from pathlib import Path

import gco
from gco.demos import default_bundle, load_demonstrations
from gco.skill import learn, planner_options
from gco.starts import phase2_starts
from gco.planfile import plan_record, save_plan
from gco.worksite import load_worksite

out = Path(sys.argv[1] if len(sys.argv) > 1 else "examples_out")
ws = load_worksite()                                   # assets/scenes/ceiling_t24.toml
cell = (2, 5)                                          # a cell nobody demonstrated
skill_cell = ws.skill_choice(*cell).cell              # (3, 5): nearest in bearing and reach
skill = learn(load_demonstrations(default_bundle())[skill_cell], skill_cell)
_, target = ws.cell_target(*cell)
robot = ws.robot()
planner = gco.Planner(robot, ws.fcl_scene(robot))
start = phase2_starts(ws, cell, 1, seed=0, planner=planner)[0]  # outside the cylinder, possible
plan = planner.plan(skill.aligned, start, target, planner_options("GCOT", ws, seed=0))
print(f"plan: {plan.status.name}, {len(plan.poses)} waypoints, start {plan.start_case.name}, "
      f"{plan.times.plan_ms:.1f} ms")
path = save_plan(out / "plan.json", plan_record(plan, ws, cell, start))
print(f"wrote {path}")
