"""Benchmark of the FCL scene: a 1,500-waypoint tile installation path against a 5 × 5 T-grid.

Prints median milliseconds (timed through the Python bindings) for the sweep, discrete and
continuous, for single pose checks and distances, and for intersection_volume; machine info;
``--json PATH`` writes the same figures.

    PYTHONPATH=python python bench/scene.py [--runs 11] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

import gco
from _bench import median_ms, cpu_model

TILE = np.array([0.595, 0.595, 0.015])
FLANGE_W, FLANGE_T, WEB, GRID_Z, TEE_TOP, SLAB_Z, MODULE = 0.024, 0.002, 0.004, 2.80, 2.838, 3.60, 0.6


def box(name, size, centre, quat=(0.0, 0.0, 0.0, 1.0)):
    return gco.OrientedBox(name, size, np.concatenate([centre, quat]))


def t_grid(n: int) -> list[gco.OrientedBox]:
    """T24/38 grid, n × n cells of 600 mm (cell (r, c) centred at (0.6 c, 0.6 r)), plus the slab.
    Every tee is cut at the crossings (one flange and one web box per cell edge), as a grid is
    hung: 4 n (n + 1) boxes, 120 for 5 × 5."""
    boxes = []
    fz, wz, wh = GRID_Z + FLANGE_T / 2, (GRID_Z + FLANGE_T + TEE_TOP) / 2, TEE_TOP - GRID_Z - FLANGE_T
    seg = MODULE + FLANGE_W  # overlapping at the crossings
    for k in range(n + 1):
        line = (k - 0.5) * MODULE
        for j in range(n):
            along = j * MODULE
            boxes += [
                box(f"flange_x{k}_{j}", [FLANGE_W, seg, FLANGE_T], [line, along, fz]),
                box(f"web_x{k}_{j}", [WEB, seg, wh], [line, along, wz]),
                box(f"flange_y{k}_{j}", [seg, FLANGE_W, FLANGE_T], [along, line, fz]),
                box(f"web_y{k}_{j}", [seg, WEB, wh], [along, line, wz]),
            ]
    mid = (n - 1) * MODULE / 2
    boxes.append(box("slab", [n * MODULE + 1, n * MODULE + 1, 0.2], [mid, mid, SLAB_Z + 0.1]))
    return boxes


def installation_path(cell: np.ndarray, n: int = 1500) -> np.ndarray:
    """Tool poses (n × 7) for one tile: approach level under the cell, tilt 45° about an axis 25°
    off the tees, rise along the tile's own plane through the opening, level above the grid,
    centre over the cell, lower onto the flanges. The tool holds the tile's underside centre."""
    tilt = Rotation.from_euler("ZX", [25, 45], degrees=True)  # tilt axis at 25° from the x tees
    up = tilt.apply([0.0, 1.0, 0.0])  # up-slope direction in the tile's plane
    through = np.array([cell[0], cell[1], (GRID_Z + TEE_TOP) / 2])
    start, end = through - 0.36 * up, through + 0.36 * up  # tile centres below / above the grid
    level = Rotation.identity()
    offset = np.array([0.0, 0.0, TILE[2] / 2])

    centres, rotations = [], []

    def segment(c0, c1, r0, r1, count):
        s = np.linspace(0.0, 1.0, count, endpoint=False)
        slerp = Slerp([0.0, 1.0], Rotation.concatenate([r0, r1]))
        centres.append(c0 + np.outer(s, c1 - c0))
        rotations.append(slerp(s))

    approach = start - np.array([0.5, 0.0, 0.0])
    above = end.copy()
    over = np.array([cell[0], cell[1], end[2]])
    seated = np.array([cell[0], cell[1], GRID_Z + FLANGE_T + TILE[2] / 2])
    segment(approach, start, level, level, 300)
    segment(start, start, level, tilt, 200)
    segment(start, end, tilt, tilt, 500)
    segment(end, above, tilt, level, 200)
    segment(above, over, level, level, 100)
    segment(over, seated, level, level, 199)
    centres.append(seated[None])
    rotations.append(Rotation.from_quat([[0, 0, 0, 1]]))
    c = np.concatenate(centres)
    r = Rotation.concatenate(rotations)
    tool = c - r.apply(offset)
    return np.hstack([tool, r.as_quat()])






def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=11)
    parser.add_argument("--grid", type=int, default=5, help="cells per side")
    parser.add_argument("--json", metavar="PATH")
    args = parser.parse_args()

    scene = gco.Scene()
    scene.add_obstacles(t_grid(args.grid))
    scene.set_carried(box("tile", TILE, [0.0, 0.0, TILE[2] / 2]))
    cell = np.array([MODULE * (args.grid // 2), MODULE * (args.grid // 2)])
    path = installation_path(cell)
    discrete = scene.sweep_poses(path, continuous=False)
    continuous = scene.sweep_poses(path, continuous=True)

    rng = np.random.default_rng(0)
    a = box("desired", TILE, [0.6, 0.6, 2.8095])
    placed = [box("placed", TILE, [0.6, 0.6, 2.8095] + rng.normal(0, 0.005, 3),
                  Rotation.from_rotvec(rng.normal(0, 0.02, 3)).as_quat()) for _ in range(1000)]
    single = path[750]

    # The same path for the KR 120 R2500 pro on a platform 1.2 m from the cell, through IK.
    urdf = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "assets", "urdf",
                        "kuka_kr120r2500pro.urdf")
    robot = gco.Robot.from_urdf_file(urdf)
    robot.base_pose = np.array([cell[0] - 1.2, cell[1], 0.9, 0.0, 0.0, 0.0, 1.0])
    ik = robot.inverse_kinematics_path(path, robot.nominal_configuration())
    arm = gco.Scene()
    arm.add_obstacles(t_grid(args.grid))
    arm.set_carried(box("tile", TILE, [0.0, 0.0, TILE[2] / 2]))
    arm.set_robot(robot)
    joints = arm.sweep_joints(ik.q) if ik.ok() else None

    figures = {
        "sweep_discrete_ms": median_ms(lambda: scene.sweep_poses(path, continuous=False), args.runs),
        "sweep_continuous_ms": median_ms(lambda: scene.sweep_poses(path, continuous=True), args.runs),
        "sweep_discrete_no_distance_ms": median_ms(
            lambda: scene.sweep_poses(path, continuous=False, measure_distance=False), args.runs),
        "sweep_continuous_no_distance_ms": median_ms(
            lambda: scene.sweep_poses(path, continuous=True, measure_distance=False), args.runs),
        "check_pose_us": 1e3 * median_ms(lambda: [scene.check_pose(single) for _ in range(1000)], args.runs) / 1000,
        "distance_us": 1e3 * median_ms(lambda: [scene.distance(single) for _ in range(1000)], args.runs) / 1000,
        "intersection_volume_us": 1e3 * median_ms(
            lambda: [gco.intersection_volume(a, p) for p in placed], args.runs) / 1000,
    }
    if joints is not None:
        figures.update({
            "sweep_joints_discrete_ms": median_ms(lambda: arm.sweep_joints(ik.q, continuous=False), args.runs),
            "sweep_joints_continuous_ms": median_ms(lambda: arm.sweep_joints(ik.q, continuous=True), args.runs),
            "sweep_joints_continuous_no_distance_ms": median_ms(
                lambda: arm.sweep_joints(ik.q, continuous=True, measure_distance=False), args.runs),
        })
    sizes = {
        "waypoints": len(path),
        "grid_cells": f"{args.grid}x{args.grid}",
        "obstacles": len(scene.obstacles),
        "path_collision_free_discrete": discrete.collision_free,
        "path_collision_free_continuous": continuous.collision_free,
        "path_min_distance_m": continuous.min_distance,
        "joint_path_ik_ok": bool(ik.ok()),
        "joint_path_collision_free": None if joints is None else joints.collision_free,
        "joint_path_first_collision": None if joints is None or joints.collision_free else repr(joints.first),
        "robot_link_shapes": len(robot.collision_shapes()),
        "contact_tolerance_m": scene.contact_tolerance,
        "resolution_m": scene.resolution,
        "runs": args.runs,
    }
    machine = {
        "cpu": cpu_model(),
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "platform": platform.platform(),
    }
    print(f"FCL scene benchmark: {sizes['waypoints']} waypoints, {sizes['grid_cells']} grid "
          f"({sizes['obstacles']} boxes), median of {args.runs} runs")
    print(f"  path collision free: discrete {discrete.collision_free}, continuous "
          f"{continuous.collision_free} (min distance {abs(continuous.min_distance) * 1e3:.2f} mm)")
    if joints is not None:
        print(f"  joint path (KR 120 via IK, {len(robot.collision_shapes())} link shapes + tile): "
              f"collision free {joints.collision_free}" +
              ("" if joints.collision_free else f", first {joints.first!r}"))
    for key, value in figures.items():
        unit = "ms" if key.endswith("_ms") else "µs"
        print(f"  {key[:-3]:<32} {value:10.3f} {unit}")
    print(f"  machine: {machine['cpu']}, {machine['cores']} cores, Python {machine['python']}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"figures": figures, "sizes": sizes, "machine": machine}, f, indent=2)


if __name__ == "__main__":
    main()
