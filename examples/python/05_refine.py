"""Refine: in a scene with a cable tray beside the target cell the adapted plan collides; the
obstacle-aware scripted expert demonstrates a way around, and the plan is re-planned guided by
that demonstration (Eq. 10) until it is collision free.

    python examples/python/05_refine.py
"""
import sys

import gco
from gco.demonstrators import ExpertDemonstrator
from gco.demos import default_bundle, load_demonstrations
from gco.refine import refine
from gco.starts import clear_starts
from gco.sim import World
from gco.worksite import SCENES_DIR, load_worksite

ws = load_worksite(SCENES_DIR / "cable_tray.toml")
cell = (2, 5)
skill_cell = ws.demonstration_cell_for(*cell)
demos = load_demonstrations(default_bundle())[skill_cell]
start = clear_starts(ws, cell, 1, seed=0)[0]
robot = ws.robot()
planner = gco.Planner(robot, ws.fcl_scene(robot))
expert = ExpertDemonstrator(seed=0)
result = refine(planner, ws, demos, cell, start, expert, max_rounds=3)
expert.close()
for r in result.rounds:
    print(f"round {r.round}: {r.plan_status}" + (f", {r.collision}" if r.collision else "")
          + (f" -> demonstrated ({r.demonstrated})" if r.demonstrated else ""))
if not result.collision_free:
    print("still colliding after the allowed rounds: not executed")
    sys.exit(1)
with World(ws) as world:
    outcome = world.execute(result.plan.joints, cell, robot=robot)
print(f"refined plan executed: {outcome.status}")
sys.exit(0 if outcome.success else 1)
