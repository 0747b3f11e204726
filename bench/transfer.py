"""The full cycle on the bundled worksite: OMPL transfers (planning + OMPL's simplifier, and the
continuous sweep that proves them) and the cycle's duration at the declared limits, for
GCOT plans of every target cell from several starts.

    .venv/bin/python bench/transfer.py [--starts 3]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--starts", type=int, default=3)
    args = ap.parse_args()
    from _bench import machine

    import gco
    from gco.cycle import CycleFailed, cycle_trajectory, plan_cycle
    from gco.demos import default_bundle, load_demonstrations
    from gco.skill import learn, planner_options
    from gco.starts import phase2_starts
    from gco.timing import limits_of
    from gco.worksite import load_worksite

    ws = load_worksite()
    robot = ws.robot()
    raw = load_demonstrations(default_bundle())
    skills = {c: learn(d, c) for c, d in raw.items()}
    planner = gco.Planner(robot, ws.fcl_scene(robot))
    limits = limits_of(ws.urdf, robot)
    ompl, sweep, cycle_s, whole, failed = [], [], [], [], []
    for cell in ws.target_cells:
        skill = skills[ws.skill_choice(*cell).cell]
        for k, start in enumerate(phase2_starts(ws, cell, args.starts, 0, planner=planner)):
            plan = planner.plan(skill.aligned, start, ws.cell_target(*cell)[1],
                                planner_options("GCOT", ws, k))
            if plan.status != gco.PlanStatus.Ok:
                continue
            t0 = time.perf_counter()
            try:
                c = plan_cycle(ws, robot, np.asarray(plan.joints), cell, seed=k)
            except CycleFailed as exc:
                failed.append(f"{cell} start {k}: {exc}")
                continue
            whole.append(1e3 * (time.perf_counter() - t0))
            for t in c.transfers.values():
                ompl.append(t.planning_ms + t.simplify_ms)
                sweep.append(t.validation_ms)
            cycle_s.append(cycle_trajectory(c, limits)[0].duration)

    def stats(v):
        return dict(median=round(statistics.median(v), 2), min=round(min(v), 2),
                    max=round(max(v), 2), n=len(v))

    print(json.dumps({"machine": machine(), "cells": len(ws.target_cells), "starts": args.starts,
                      "transfer_ompl_ms": stats(ompl), "transfer_sweep_ms": stats(sweep),
                      "cycle_planning_ms": stats(whole), "cycle_s": stats(cycle_s),
                      "cycles_failed": failed}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
