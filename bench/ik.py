"""IK benchmark for the KUKA KR 120: gco's solver against PyBullet's calculateInverseKinematics.

Poses: a smooth 1,500-waypoint tool path (FK of a smooth joint-space curve away from the
singularities, so every pose is reachable within limits). Measured, per solve:
  * gco cold:  robot.inverse_kinematics(pose, nominal seed), one Python call per pose;
  * gco warm:  robot.inverse_kinematics(pose_i, q_{i-1}) along the path, one call per pose
               (also the amortized cost of one inverse_kinematics_path call over the path);
  * PyBullet:  calculateInverseKinematics on the same poses, warm-started the same way (the
               previous solution written into the joints; only the IK call is timed), with
               joint limits, default iterations (20) and residual threshold (1e-4).
Success counts an answer whose pose error, measured by gco's FK, is within 1e-6 m and 1e-5 rad
(gco's solve statuses must also say Converged); PyBullet's rate is reported at that strict
tolerance and at a practical one (1 mm, 0.01 rad). Figures are medians over --runs runs.

    python bench/ik.py [--runs 5] [--json PATH]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python"))

import pybullet as p  # noqa: E402

import gco  # noqa: E402
from _bench import machine

URDF = ROOT / "assets" / "urdf" / "kuka_kr120r2500pro.urdf"
N = 1500
STRICT = (1e-6, 1e-5)
PRACTICAL = (1e-3, 1e-2)


def smooth_path(robot: gco.Robot, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    lo, hi = robot.lower_limits, robot.upper_limits
    span = hi - lo
    centre = lo + span * rng.uniform(0.4, 0.6, robot.dof)
    amp = span * rng.uniform(0.02, 0.08, robot.dof)
    centre[1], amp[1] = np.radians(-70), np.radians(20)  # shoulder bent forward
    centre[2], amp[2] = np.radians(60), np.radians(25)   # elbow well bent
    centre[4], amp[4] = np.radians(70), np.radians(25)   # wrist off the a4/a6 alignment
    freq = rng.uniform(0.5, 2.0, robot.dof)
    phase = rng.uniform(0, 2 * np.pi, robot.dof)
    s = np.linspace(0.0, 1.0, n)[:, None]
    return centre + amp * np.sin(2 * np.pi * freq * s + phase)


def pose_errors(robot: gco.Robot, q: np.ndarray, targets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    reached = robot.forward_kinematics(q)
    pos = np.linalg.norm(reached[:, :3] - targets[:, :3], axis=1)
    chord = np.minimum(np.linalg.norm(reached[:, 3:] - targets[:, 3:], axis=1),
                       np.linalg.norm(reached[:, 3:] + targets[:, 3:], axis=1))
    ang = 4.0 * np.arcsin(np.clip(chord / 2.0, 0.0, 1.0))
    return pos, ang


def within(pos: np.ndarray, ang: np.ndarray, tol: tuple[float, float]) -> np.ndarray:
    return (pos <= tol[0]) & (ang <= tol[1])


def run_gco(robot: gco.Robot, targets: np.ndarray, start: np.ndarray) -> dict:
    nominal = robot.nominal_configuration()
    cold_us, cold_q, cold_ok = np.empty(N), np.empty((N, robot.dof)), np.empty(N, bool)
    for i, t in enumerate(targets):
        t0 = time.perf_counter()
        r = robot.inverse_kinematics(t, nominal)
        cold_us[i] = (time.perf_counter() - t0) * 1e6
        cold_q[i], cold_ok[i] = r.q, r.ok()
    warm_us, warm_q, warm_ok = np.empty(N), np.empty((N, robot.dof)), np.empty(N, bool)
    prev = start
    for i, t in enumerate(targets):
        t0 = time.perf_counter()
        r = robot.inverse_kinematics(t, prev)
        warm_us[i] = (time.perf_counter() - t0) * 1e6
        warm_q[i], warm_ok[i] = r.q, r.ok()
        prev = r.q
    path_times = []
    for _ in range(5):  # one call is a few ms: repeat it so a preemption does not decide
        t0 = time.perf_counter()
        path = robot.inverse_kinematics_path(targets, start)
        path_times.append((time.perf_counter() - t0) * 1e6 / N)
    path_us = float(np.median(path_times))
    cp, ca = pose_errors(robot, cold_q, targets)
    wp, wa = pose_errors(robot, warm_q, targets)
    pp, pa = pose_errors(robot, path.q, targets)
    return {
        "cold_us": cold_us, "warm_us": warm_us, "path_us": path_us,
        "cold_success": np.mean(cold_ok & within(cp, ca, STRICT)),
        "warm_success": np.mean(warm_ok & within(wp, wa, STRICT)),
        "path_success": np.mean(path.converged & within(pp, pa, STRICT)),
        "path_max_joint_step": path.max_joint_step,
    }


def run_pybullet(robot: gco.Robot, targets: np.ndarray, start: np.ndarray) -> dict:
    client = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(str(URDF), useFixedBase=True, physicsClientId=client)
        index = {}
        tool = -1
        for i in range(p.getNumJoints(body, physicsClientId=client)):
            info = p.getJointInfo(body, i, physicsClientId=client)
            index[info[1].decode()] = i
            if info[12].decode() == "tcp":
                tool = i
        joints = [index[name] for name in robot.joint_names]
        lo, hi = list(robot.lower_limits), list(robot.upper_limits)
        ranges = list(robot.upper_limits - robot.lower_limits)
        us, qs = np.empty(N), np.empty((N, robot.dof))
        prev = start
        for i, t in enumerate(targets):
            for j, v in zip(joints, prev):
                p.resetJointState(body, j, float(v), physicsClientId=client)
            t0 = time.perf_counter()
            sol = p.calculateInverseKinematics(body, tool, list(t[:3]), list(t[3:]),
                                               lowerLimits=lo, upperLimits=hi, jointRanges=ranges,
                                               restPoses=list(prev), physicsClientId=client)
            us[i] = (time.perf_counter() - t0) * 1e6
            qs[i] = np.clip(sol[: robot.dof], robot.lower_limits, robot.upper_limits)
            prev = qs[i]
        pos, ang = pose_errors(robot, qs, targets)
        return {
            "us": us,
            "success_strict": np.mean(within(pos, ang, STRICT)),
            "success_practical": np.mean(within(pos, ang, PRACTICAL)),
            "median_position_error": float(np.median(pos)),
            "median_orientation_error": float(np.median(ang)),
        }
    finally:
        p.disconnect(client)




def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--json", type=Path, default=None, help="write the figures here")
    args = parser.parse_args()

    robot = gco.Robot.from_urdf_file(str(URDF))
    g_runs, b_runs = [], []
    for run in range(args.runs):
        qs = smooth_path(robot, N, seed=run)
        targets = robot.forward_kinematics(qs)
        g_runs.append(run_gco(robot, targets, qs[0]))
        b_runs.append(run_pybullet(robot, targets, qs[0]))

    def med(key, runs, stat=np.median):
        return float(np.median([stat(r[key]) for r in runs]))

    p95 = lambda a: np.percentile(a, 95)  # noqa: E731
    figures = {
        "robot": robot.name,
        "waypoints": N,
        "runs": args.runs,
        "gco_cold_us": med("cold_us", g_runs),
        "gco_cold_p95_us": med("cold_us", g_runs, p95),
        "gco_warm_us": med("warm_us", g_runs),
        "gco_warm_p95_us": med("warm_us", g_runs, p95),
        "gco_path_mode_us": float(np.median([r["path_us"] for r in g_runs])),
        "gco_success_rate": float(np.min([r["warm_success"] for r in g_runs])),
        "gco_cold_success_rate": float(np.min([r["cold_success"] for r in g_runs])),
        "gco_path_success_rate": float(np.min([r["path_success"] for r in g_runs])),
        "pybullet_us": med("us", b_runs),
        "pybullet_p95_us": med("us", b_runs, p95),
        "pybullet_success_rate": float(np.median([r["success_practical"] for r in b_runs])),
        "pybullet_success_rate_strict": float(np.median([r["success_strict"] for r in b_runs])),
        "pybullet_median_position_error_m": float(np.median([r["median_position_error"] for r in b_runs])),
        "pybullet_median_orientation_error_rad": float(np.median([r["median_orientation_error"] for r in b_runs])),
        "tolerance_strict": {"position_m": STRICT[0], "orientation_rad": STRICT[1]},
        "tolerance_practical_pybullet": {"position_m": PRACTICAL[0], "orientation_rad": PRACTICAL[1]},
        "machine": machine(),
    }
    # Per call from Python on both sides (the like-for-like figure), and for gco's path mode.
    figures["speedup_vs_pybullet"] = figures["pybullet_us"] / figures["gco_warm_us"]
    figures["speedup_path_mode_vs_pybullet"] = figures["pybullet_us"] / figures["gco_path_mode_us"]
    figures["load_average"] = os.getloadavg()[0] if hasattr(os, "getloadavg") else None

    m = figures["machine"]
    print(f"IK benchmark: {robot.name}, {N}-waypoint smooth path, median of {args.runs} runs")
    print(f"machine: {m['cpu']} ({m['cores']} cores), Python {m['python']}")
    print(f"gco cold (nominal seed):  median {figures['gco_cold_us']:8.1f} us  p95 {figures['gco_cold_p95_us']:8.1f} us"
          f"  solved {100 * figures['gco_cold_success_rate']:.2f} %")
    print(f"gco warm (previous q):    median {figures['gco_warm_us']:8.1f} us  p95 {figures['gco_warm_p95_us']:8.1f} us"
          f"  solved {100 * figures['gco_success_rate']:.2f} %")
    print(f"gco path mode (one call): mean   {figures['gco_path_mode_us']:8.1f} us per waypoint"
          f"  solved {100 * figures['gco_path_success_rate']:.2f} %")
    print(f"PyBullet warm:            median {figures['pybullet_us']:8.1f} us  p95 {figures['pybullet_p95_us']:8.1f} us"
          f"  within 1 mm/0.01 rad {100 * figures['pybullet_success_rate']:.2f} %,"
          f" within 1e-6 m/1e-5 rad {100 * figures['pybullet_success_rate_strict']:.2f} %")
    print(f"PyBullet median error:    {figures['pybullet_median_position_error_m']:.2e} m,"
          f" {figures['pybullet_median_orientation_error_rad']:.2e} rad")
    print(f"speedup (PyBullet warm / gco warm, per call): {figures['speedup_vs_pybullet']:.1f}x;"
          f" vs gco path mode: {figures['speedup_path_mode_vs_pybullet']:.1f}x")
    if figures["load_average"] is not None:
        print(f"load average during the run: {figures['load_average']:.2f}")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(figures, indent=2) + "\n")
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
