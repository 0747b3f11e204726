"""Our timing (gco.timed_trajectory) against the time-optimal one (TOPP-RA), on the same paths.

Plans GCOT for phase-2 starts (target cells of the default scene) and times each collision-free
joint path twice within the same limits (the URDF's velocity limits, the description's declared
acceleration limits): ours, and TOPP-RA's (a cubic spline through the same waypoints, the same
joint velocity and acceleration constraints, at rest at both ends). Prints the durations, their
ratio (median, worst) and the time each timing takes; the aim is ours within 10 % of TOPP-RA's.
Then TOPP-RA's solution sampled at the plan's waypoints (what a plan file would hold if it
carried TOPP-RA's timing; gco.timing.toppra_trajectory): how far over the acceleration limits
its samples are between the waypoints (gco.timing.limit_ratios), and its duration once slowed
uniformly to within them (gco.timing.slowdown) against ours, which is within them as it is.
Also times the export of each plan's trajectory, and of a 2,000-waypoint plan, in every format.

    python bench/timing.py [--starts 3] [--cells 2,5 4,4] [--json PATH]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import gco
from gco.skill import learn_bundle, nearest_skill, planner_options
from gco.starts import phase2_starts
from gco.planfile import plan_record, save_plan
from gco.timing import limit_ratios, limits_of, slowdown, toppra_duration, toppra_trajectory, trajectory
from gco.worksite import load_worksite
from _bench import machine, median_ms


def _cell(text: str) -> tuple[int, int]:
    r, c = text.split(",")
    return int(r), int(c)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--starts", type=int, default=3, help="starts per target cell")
    ap.add_argument("--cells", type=_cell, nargs="+", default=None, help="target cells "
                    "(default: the scene's target cells)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()

    ws = load_worksite()
    robot = ws.robot()
    limits = limits_of(ws.urdf, robot)
    planner = gco.Planner(robot, ws.fcl_scene(robot))
    skills = learn_bundle(Path(__file__).resolve().parents[1] / "data" / "demos")
    cells = args.cells or [tuple(c) for c in ws.target_cells]
    rows = []
    for cell in cells:
        skill = nearest_skill(skills, ws, cell)
        for start in phase2_starts(ws, cell, args.starts, args.seed):
            plan = planner.plan(skill.aligned, start, ws.cell_target(*cell)[1],
                                planner_options("GCOT", ws, args.seed))
            if plan.status != gco.PlanStatus.Ok:
                continue
            q = np.asarray(plan.joints)
            t0 = time.perf_counter()
            ours = trajectory(q, limits).duration
            ours_ms = 1e3 * (time.perf_counter() - t0)
            t0 = time.perf_counter()
            optimum = toppra_duration(q, limits)
            toppra_ms = 1e3 * (time.perf_counter() - t0)
            sampled = toppra_trajectory(q, limits)
            over = float(limit_ratios(sampled)["sampled accelerations"].max())
            fixed = sampled.duration * slowdown(sampled)
            rows.append(dict(cell=list(cell), waypoints=len(q), ours_s=ours, toppra_s=optimum,
                             ratio=ours / optimum, ours_ms=ours_ms, toppra_ms=toppra_ms,
                             sampled_s=sampled.duration, sampled_acc_ratio=over,
                             sampled_within_s=fixed, sampled_within_ratio=fixed / ours))
            print(f"cell {cell}: {len(q)} waypoints, ours {ours:.3f} s, TOPP-RA {optimum:.3f} s, "
                  f"ratio {ours / optimum:.3f} (timing {ours_ms:.1f} ms vs {toppra_ms:.0f} ms); "
                  f"TOPP-RA at the waypoints {sampled.duration:.3f} s, its samples' accelerations "
                  f"{over:.3f} x the limit, within them {fixed:.3f} s", flush=True)
    if not rows:
        print("no collision-free plan to time", file=sys.stderr)
        return 1
    ratios = [r["ratio"] for r in rows]
    summary = dict(plans=len(rows), ratio_median=statistics.median(ratios), ratio_max=max(ratios),
                   ratio_min=min(ratios),
                   ours_ms_median=statistics.median(r["ours_ms"] for r in rows),
                   toppra_ms_median=statistics.median(r["toppra_ms"] for r in rows),
                   sampled_acc_ratio_median=statistics.median(r["sampled_acc_ratio"] for r in rows),
                   sampled_acc_ratio_max=max(r["sampled_acc_ratio"] for r in rows),
                   sampled_within_ratio_median=statistics.median(r["sampled_within_ratio"] for r in rows),
                   sampled_within_ratio_min=min(r["sampled_within_ratio"] for r in rows))
    print(f"\nours / TOPP-RA duration over {len(rows)} plans: median {summary['ratio_median']:.3f}, "
          f"min {summary['ratio_min']:.3f}, max {summary['ratio_max']:.3f} (aim <= 1.10); "
          f"timing median {summary['ours_ms_median']:.1f} ms (ours) vs "
          f"{summary['toppra_ms_median']:.0f} ms (TOPP-RA)")
    print(f"TOPP-RA's solution sampled at the waypoints: the samples' accelerations up to "
          f"{summary['sampled_acc_ratio_max']:.3f} x the limits (median "
          f"{summary['sampled_acc_ratio_median']:.3f}); slowed to within them it takes "
          f"{summary['sampled_within_ratio_median']:.3f} x ours (median; min "
          f"{summary['sampled_within_ratio_min']:.3f})")

    # Smooth paths, where a polyline through 1,500 samples and a spline are the same path: there
    # TOPP-RA's duration is the optimum ours is measured against.
    rng = np.random.default_rng(args.seed)
    smooth = []
    for _ in range(5):
        a, f, ph = rng.uniform(0.2, 1.0, 6), rng.uniform(0.5, 2.0, 6), rng.uniform(0, np.pi, 6)
        u = np.linspace(0, 1, 1500)[:, None]
        q = a * np.sin(2 * np.pi * f * u + ph) + np.asarray(robot.nominal_configuration())
        ours, optimum = trajectory(q, limits).duration, toppra_duration(q, limits)
        smooth.append(ours / optimum)
    summary.update(smooth_ratio_median=statistics.median(smooth), smooth_ratio_max=max(smooth))
    print(f"smooth synthetic paths (5, 1,500 samples): ours / TOPP-RA median "
          f"{statistics.median(smooth):.3f}, max {max(smooth):.3f}")

    # Export speed: a 2,000-waypoint plan (the first plan resampled along its own path).
    from gco.export import FORMATS, export
    from gco.planfile import approve

    cell = cells[0]
    skill = nearest_skill(skills, ws, cell)
    start = phase2_starts(ws, cell, 1, args.seed)[0]
    plan = planner.plan(skill.aligned, start, ws.cell_target(*cell)[1],
                        planner_options("GCOT", ws, args.seed))
    rec = plan_record(plan, ws, cell, start, robot=robot, extra=dict(approved=True))
    q = rec.joints
    s = np.linspace(0, len(q) - 1, 2000)
    q2 = np.column_stack([np.interp(s, np.arange(len(q)), q[:, j]) for j in range(q.shape[1])])
    rec.joints, rec.poses = q2, np.asarray(robot.forward_kinematics(q2))
    rec.critical_indices, rec.insertion = [], -1
    rec.trajectory = trajectory(q2, limits)
    approve(rec, "approved")  # the resampled plan is another content: approved as it is
    export_ms = {}
    with tempfile.TemporaryDirectory() as d:
        path = save_plan(Path(d) / "plan2000.npz", rec)
        for fmt in FORMATS:
            out = Path(d) / {"ros2-bag": "bag", "ros2-yaml": "t.yaml", "krl": "t.src",
                             "csv": "t.csv"}[fmt]
            export_ms[fmt] = median_ms(lambda: export(path, fmt, out, replace=True), 5)
    print("export of a 2,000-waypoint plan (median of 5, reading the plan file included): "
          + ", ".join(f"{k} {v:.0f} ms" for k, v in export_ms.items()) + " (aim <= 1000 ms)")
    import os
    print(f"machine: {machine()}, load average {os.getloadavg()[0]:.2f}")
    if args.json:
        Path(args.json).write_text(json.dumps(dict(rows=rows, summary=summary,
                                                   export_2000_ms=export_ms, machine=machine()),
                                              indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
