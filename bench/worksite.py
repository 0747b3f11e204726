"""Benchmark of the worksite: one tile path checked by FCL and by PyBullet, and one execution.

A 1,500-waypoint expert installation path (the scripted expert's keyframe motion sampled at
1,500 poses, no noise) for the first demonstration cell of the default worksite
(assets/scenes/ceiling_t24.toml: 7 x 7 cells, 65 static boxes). Prints median milliseconds of:

- FCL (gco.Scene.sweep_poses, tile only): discrete (the waypoints) and continuous (between them);
- FCL with the robot (gco.Scene.sweep_joints on the IK joint path: links + tile), discrete and
  continuous, with the honest pair set (the tile against the robot, self-collision) and with the
  old one (obstacles only), in the same run;
- the same discrete tile check with PyBullet's own queries: (a) broadphase
  getOverlappingObjects + getClosestPoints per candidate body, (b) resetBasePositionAndOrientation
  + performCollisionDetection + getContactPoints;
- IK for the path (gco.Robot.inverse_kinematics_path);
- one full PyBullet execution: time-parameterized position-controlled playback at 240 Hz,
  contacts recorded every step, release, retreat, 1.5 s settle, volumetric difference.

Loading the files (--load: this part alone): median milliseconds of load_worksite for each
bundled scene (the core's toml++ reader and checks, then the Worksite), of one demonstration
CSV, of the bundled directory's 12 CSVs parsed (demos.csv_bundle) and of the directory as
gco plan loads it (demos.load_demonstrations: the checked NPZ cache).

    PYTHONPATH=python python bench/worksite.py [--runs 7] [--json out.json] [--load]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))

from gco.expert import Expert, expert_rng  # noqa: E402
from gco.sim import World, seed_configuration  # noqa: E402
from gco.worksite import load_worksite  # noqa: E402


TOL = 0.0005  # m: touching (the seated tile on its flanges) is not a collision, as in FCL


def median_ms(fn, runs: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(runs):
        t0 = time.perf_counter()
        out = fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times), out


def load_timings(runs: int) -> dict[str, float]:
    """Median ms of loading each kind of file the package reads (see the module docstring)."""
    from gco import demos
    from gco.paths import data_path
    from gco.worksite import SCENES_DIR

    bundle = data_path("demos")
    out = {f"load_worksite {p.name}": median_ms(lambda p=p: load_worksite(p), runs)[0]
           for p in sorted(SCENES_DIR.glob("*.toml"))}
    first = sorted(bundle.glob("*.csv"))[0]
    out[f"load_csv {first.name}"] = median_ms(lambda: demos.load_csv(first), runs)[0]
    out["csv_bundle data/demos (12 CSVs)"] = median_ms(lambda: demos.csv_bundle(bundle), runs)[0]
    out["load_demonstrations data/demos"] = median_ms(
        lambda: demos.load_demonstrations(bundle), runs)[0]
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument("--json", default=None)
    ap.add_argument("--load", action="store_true", help="time loading the files only")
    args = ap.parse_args()

    loads = load_timings(args.runs)
    print(f"loading files: median of {args.runs} runs, ms ({platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs)")
    for key, ms in loads.items():
        print(f"  {key:44s} {ms:10.3f}")
    if args.load:
        if args.json:
            Path(args.json).parent.mkdir(parents=True, exist_ok=True)
            Path(args.json).write_text(json.dumps(loads, indent=2) + "\n")
        return 0

    ws = load_worksite()
    cell = ws.demonstration_cells[0]
    ex = Expert(ws)
    prm = ex.draw(expert_rng(0, cell), cell)
    T, P = ex.nominal_path(cell, prm, rate=200.0, noise=False)
    P = P[np.round(np.linspace(0, len(P) - 1, 1500)).astype(int)]  # 1,500 of the samples
    n = len(P)

    robot = ws.robot()
    tile_scene = ws.fcl_scene()
    full_scene = ws.fcl_scene(robot)
    world = World(ws)
    p = world.p
    tiles = [ws.tile_pose_for_tool(x) for x in P]

    res: dict[str, object] = dict(loads)
    res["fcl_sweep_discrete_ms"], rep = median_ms(
        lambda: tile_scene.sweep_poses(P, False, False), args.runs)
    res["fcl_sweep_continuous_ms"], rep_c = median_ms(
        lambda: tile_scene.sweep_poses(P, True, False), args.runs)

    def pb_closest():
        return sum(world.tile_collides(t, TOL) for t in tiles)

    def pb_contacts():
        world.release()
        hits = 0
        for t in tiles:
            world._call(p.resetBasePositionAndOrientation, world.tile, list(t[:3]), list(t[3:]))
            world._call(p.performCollisionDetection)
            pts = world._call(p.getContactPoints, bodyA=world.tile) or []
            hits += any(pt[8] < -TOL and pt[2] in world.static for pt in pts)
        return hits

    res["pybullet_closest_points_ms"], hits_a = median_ms(pb_closest, args.runs)
    res["pybullet_collision_detection_ms"], hits_b = median_ms(pb_contacts, args.runs)

    seed = seed_configuration(robot, ws, P[0])
    res["ik_path_ms"], ik = median_ms(lambda: robot.inverse_kinematics_path(P, seed), args.runs)
    q = np.asarray(ik.q)
    res["fcl_sweep_joints_discrete_ms"], rep_j = median_ms(
        lambda: full_scene.sweep_joints(q, False, False), args.runs)
    res["fcl_sweep_joints_continuous_ms"], _ = median_ms(
        lambda: full_scene.sweep_joints(q, True, False), args.runs)
    old_pairs = ws.fcl_scene(robot)
    old_pairs.robot_checks = False
    res["fcl_sweep_joints_discrete_old_pairs_ms"], _ = median_ms(
        lambda: old_pairs.sweep_joints(q, False, False), args.runs)
    res["fcl_sweep_joints_continuous_old_pairs_ms"], _ = median_ms(
        lambda: old_pairs.sweep_joints(q, True, False), args.runs)

    exec_runs = max(1, min(3, args.runs))
    res["pybullet_execution_ms"], out = median_ms(
        lambda: world.execute(q, cell, robot=robot), exec_runs)
    world.close()

    res.update({
        "waypoints": n,
        "static_boxes": len(ws.boxes()),
        "path_collision_free_fcl": bool(rep.collision_free and rep_c.collision_free),
        "path_colliding_waypoints_pybullet": [int(hits_a), int(hits_b)],
        "ik_ok": bool(ik.ok()),
        "execution_outcome": out.status,
        "execution_simulated_s": round(out.duration + 0.5 + 0.6 + 1.5, 2),
        "volumetric_difference_cm3": round(out.volumetric_difference * 1e6, 3),
        "runs": args.runs,
        "machine": {"python": platform.python_version(), "platform": platform.platform(),
                    "processor": platform.processor() or platform.machine(),
                    "cpus": os.cpu_count()},
    })
    print(f"worksite benchmark: {n} waypoints, {res['static_boxes']} static boxes, "
          f"median of {args.runs} runs ({exec_runs} for the execution)")
    for key in ("fcl_sweep_discrete_ms", "fcl_sweep_continuous_ms", "fcl_sweep_joints_discrete_ms",
                "fcl_sweep_joints_continuous_ms", "fcl_sweep_joints_discrete_old_pairs_ms",
                "fcl_sweep_joints_continuous_old_pairs_ms",
                "pybullet_closest_points_ms", "pybullet_collision_detection_ms", "ik_path_ms",
                "pybullet_execution_ms"):
        print(f"  {key:34s} {res[key]:10.2f}")
    print(f"  FCL collision free: {res['path_collision_free_fcl']}; PyBullet colliding waypoints "
          f"(closest points, contacts): {res['path_colliding_waypoints_pybullet']}")
    print(f"  execution: {out.status}, {res['execution_simulated_s']} s simulated, "
          f"volumetric difference {res['volumetric_difference_cm3']} cm^3")
    print(f"  machine: {res['machine']}")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
