"""Planning time per case, encoding to IK (the paper's Table 2 'computation time').

Plans the phase-1 cases (starts on each bundled cylinder's first section) with GCO and 1, 10,
100, 204, all near-plane and every-section critical orientations, and phase-2 cases with GCOT,
without executing them. Prints the median and p95 of Plan.times.plan_ms per method and of each
stage; --json PATH writes the same figures.

    python bench/planner.py [--starts 10] [--json PATH]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

import numpy as np

import gco
from gco.demos import default_bundle
from gco.experiments import phase1_cases, phase2_cases
from gco.skill import learn_bundle, planner_options
from gco.worksite import load_worksite
from _bench import machine

PAPER_S = {"GCO-1": 11.25, "GCO-10": 19.63, "GCO-100": 65.47, "GCO-204": 184.91}




def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--starts", type=int, default=10, help="starts per cylinder / target cell")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", default=None, help="write the figures to this JSON file")
    args = ap.parse_args()

    ws = load_worksite()
    robot = ws.robot()
    planner = gco.Planner(robot, ws.fcl_scene(robot))
    skills = learn_bundle(default_bundle())
    methods = ["GC", "GCO-1", "GCO-10", "GCO-100", "GCO-204", "GCO-10-adaptive",
               "GCO-100-adaptive", "GCO-near", "GCO-every"]
    cases = phase1_cases(skills, methods, args.starts, args.seed)
    cases += phase2_cases(skills, ws, ["GCT", "GCOT"], max(1, args.starts // 5), args.seed)
    stages = ("encode_ms", "reproduce_ms", "orientation_ms", "ik_ms", "plan_ms", "validation_ms",
              "tube_ms")
    rows: dict[str, dict[str, list[float]]] = {}
    waypoints: dict[str, list[int]] = {}
    for case in cases:
        skill = skills[case.skill_cell]
        _, target = ws.cell_target(*case.target_cell)
        plan = planner.plan(skill.aligned, case.start, target, planner_options(case.method, ws, case.seed))
        t = plan.times.as_dict()
        r = rows.setdefault(case.method, {s: [] for s in stages})
        for s in stages:
            r[s].append(t[s])
        waypoints.setdefault(case.method, []).append(len(plan.poses))

    m = machine()
    print(f"machine: {m['cpu']}, {m['cores']} CPUs, Python {m['python']}")
    print(f"cases: {args.starts} starts x {len(skills)} cylinders (phase 1), "
          f"{max(1, args.starts // 5)} x {len(ws.target_cells)} (phase 2); "
          f"waypoints per plan: {int(np.median(sum(waypoints.values(), [])))} (median)")
    head = f"{'method':<16} {'plan ms':>8} {'p95':>7} " + " ".join(f"{s[:-3]:>9}" for s in stages[:4]) + \
        f" {'valid.':>7} {'tube':>6} {'v/plan':>6}  paper (reported, mean)"
    print(head)
    print("-" * len(head))
    out = {"machine": machine(), "starts": args.starts, "methods": {}}
    for method, r in rows.items():
        med = {s: float(np.median(v)) for s, v in r.items()}
        p95 = float(np.percentile(r["plan_ms"], 95))
        paper = f"{PAPER_S[method]:.2f} s" if method in PAPER_S else ""
        ratio = med["validation_ms"] / med["plan_ms"]
        print(f"{method:<16} {med['plan_ms']:>8.2f} {p95:>7.2f} " +
              " ".join(f"{med[s]:>9.3f}" for s in stages[:4]) +
              f" {med['validation_ms']:>7.2f} {med['tube_ms']:>6.2f} {ratio:>6.2f}  {paper}")
        out["methods"][method] = {"cases": len(r["plan_ms"]), "median": med, "p95_plan_ms": p95,
                                  "mean_plan_ms": float(np.mean(r["plan_ms"]))}
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        tmp = args.json + ".tmp"
        with open(tmp, "w") as f:
            json.dump(out, f, indent=2)
        os.replace(tmp, args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
