"""How low the worksite's arm can hold a level tile, from the posture it installs in.

For each demonstration cell: from the expert's typical start under the cell (elbow up, as every
demonstration starts), the tool moves out along the cell's bearing by `dR`, turns the tile by
`yaw`, then lowers it straight down, solved as one continuous IK path. The lowest tile top
reached with the tile at least 2 mm clear of the arm and no link in another is printed, with
what stopped the descent. Then, at a cart height, whether IK reaches a level tile there at all
(random restarts) and in which posture (a1 relative to the cell's bearing).

    PYTHONPATH=python python tools/lowest_hold.py [--scene assets/scenes/ceiling_t24.toml]
"""

from __future__ import annotations

import argparse
import math
from collections import Counter

import numpy as np

from gco._pose import pose, quat_axis_angle
from gco.expert import Expert
from gco.sim import seed_configuration
from gco.worksite import load_worksite


def level(p, yaw: float) -> np.ndarray:
    return pose(p, quat_axis_angle((0.0, 0.0, 1.0), yaw))


def descent(robot, scene, start: np.ndarray, q0, out: np.ndarray, yaw: float, floor: float):
    """(lowest tcp z held, why it stopped) moving from `start` to `out`, turning by yaw, then down."""
    over = [level(start[:3] + t * (out - start[:3]), t * yaw) for t in np.linspace(0, 1, 60)]
    down = [level([out[0], out[1], z], yaw) for z in np.arange(out[2], floor, -0.005)]
    W = np.array(over + down)
    ik = robot.inverse_kinematics_path(W, q0)
    q = np.asarray(ik.q)
    n = len(W) if ik.ok() else ik.first_failure
    low, why = start[2], f"IK {ik.status[n].name}" if n < len(W) else "the floor of the search"
    for i in range(n):
        hit = scene.check_configuration(q[i]) or scene.check_robot_clearance(q[i], 0.002)
        if hit is not None:
            why = f"{hit.body} meets {hit.obstacle}"
            break
        low = min(low, W[i, 2])
    return low, why


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default=None)
    ap.add_argument("--cart", type=float, default=1.15, help="cart height: tile top, m")
    args = ap.parse_args()
    ws = load_worksite(args.scene) if args.scene else load_worksite()
    robot, expert = ws.robot(), Expert(ws)
    scene = ws.fcl_scene(robot)
    t = float(ws.tile_size[2])
    base = np.asarray(ws.base_pose[:2], float)
    print(f"{ws.path.name}: grid plane {ws.plane_height:.3f} m, robot base z {ws.base_pose[2]:.3f} m")
    for cell in ws.demonstration_cells:
        prm = expert.nominal_draw(cell)
        start = level(prm.start, 0.0)
        q0 = seed_configuration(robot, ws, start)
        bearing = prm.start[:2] - base
        bearing /= np.linalg.norm(bearing)
        best, stops = None, Counter()
        for dR in (-0.2, 0.0, 0.2, 0.4, 0.6):
            for yaw in (0.0, 0.4, 0.8):
                out = np.array([*(prm.start[:2] + dR * bearing), prm.start[2]])
                low, why = descent(robot, scene, start, q0, out, yaw, floor=0.5)
                stops[why] += 1
                best = low if best is None else min(best, low)
        print(f"  cell {cell}: start tile top {prm.start[2] + t:.3f} m; lowest level tile top "
              f"held {best + t:.3f} m ({ws.plane_height - best - t:.2f} m under the grid); "
              f"stopped by: " + ", ".join(f"{k} ({v})" for k, v in stops.most_common()))
        # A cart at args.cart: any IK solution at all, and the posture of those found.
        rng = np.random.default_rng(0)
        postures = Counter()
        a_cell = math.atan2(bearing[1], bearing[0])
        for dR in (0.0, 0.3, 0.6):
            p = level([*(prm.start[:2] + dR * bearing), args.cart - t], 0.0)
            for _ in range(40):
                qs = robot.lower_limits + rng.random(robot.dof) * (robot.upper_limits - robot.lower_limits)
                r = robot.inverse_kinematics(p, qs)
                if not r.ok():
                    continue
                q = np.asarray(r.q)
                if scene.check_configuration(q) is not None:
                    postures["in collision"] += 1
                    continue
                turn = math.degrees(abs((q[0] - a_cell + math.pi) % (2 * math.pi) - math.pi))
                postures["a1 toward the cell" if turn < 90 else "a1 turned away (arm over its top)"] += 1
        print(f"    at a {args.cart:.2f} m cart: {sum(postures.values())} of 120 restarts reach it"
              + (": " + ", ".join(f"{k} {v}" for k, v in postures.items()) if postures else ""))


if __name__ == "__main__":
    main()
