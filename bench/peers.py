"""gco side by side with the libraries a user would pick instead, in one process.

Each row times gco and its peers on the same inputs, alternating the libraries within every run
(so a burst of load hits all of them alike), and reports the median over --runs runs:

  * FK:   KR 120 base -> the planner's tip frame (robot.tip_link), 1,500 configurations.
          pinocchio: forwardKinematics + updateFramePlacement + SE3ToXYZQUAT per call;
          PyKDL (Debian python3-pykdl): ChainFkSolverPos_recursive.JntToCart per call.
  * IK:   warm-started along a smooth 1,500-pose tool path (bench/ik.py's path), every answer
          checked by gco's FK at 1e-6 m / 1e-5 rad. KDL: ChainIkSolverPos_NR_JL (joint limits,
          ChainIkSolverVel_pinv, 200 iterations, eps 1e-7, the same solver tolerance as gco's).
  * DTW:  exact DTW with the warping path, 1,500 x 1,500 in 3-D: two resampled tile demos, and
          two unrelated random walks (gco's pruning bound is loose there: its worst case).
          Local costs differ: gco sums Euclidean distances; dtaidistance and tslearn take the
          root of the summed squared distances (their paths may differ from gco's).
  * learn + reproduce: 4 tile demos of ~3,000 raw samples. gco: preprocess (RDP, resampling to
          1,500, DTW) + GC encoding + one reproduction. movement_primitives: one CartesianDMP
          imitated per demo (10 weights per dimension, the default) + one open-loop rollout of
          1,500 steps.
  * quaternion average: 1,500 sections x 4 demos (Markley). gco: one batched call of
          average_quaternion on (S, K, 4) (and, for reference, a Python loop over sections);
          numpy: einsum + eigh, vectorised over sections.
  * collision: the carried tile at every waypoint of a GCOT plan (discrete) against every
          worksite box. gco: Scene.sweep_poses(continuous=False, measure_distance=False);
          python-fcl: a DynamicAABBTreeCollisionManager of the boxes, collide() per pose.
  * validation: our GCOT plan's collision validation time / its planning time (ratio; no peer).

The ratio column is peer time / gco time (> 1: gco is faster). Prints the machine and the load
average; --json PATH writes everything. Needs the `bench` extra (`make bench` installs it and
python3-pykdl).

    python bench/peers.py [--runs 7] [--json PATH]
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import statistics
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

import gco
from _bench import machine

N = 1500
STRICT = (1e-6, 1e-5)
DEBIAN_DIST = "/usr/lib/python3/dist-packages"


def import_pykdl():
    """PyKDL from Debian's python3-pykdl (same CPython ABI); appended so the venv's numpy wins."""
    if DEBIAN_DIST not in sys.path:
        sys.path.append(DEBIAN_DIST)
    import PyKDL  # noqa: PLC0415

    return PyKDL


def timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def alternate(fns: dict, runs: int) -> dict:
    """Median seconds of each fn, the fns called in turn within each run (after one warm-up)."""
    for fn in fns.values():
        fn()
    times = {k: [] for k in fns}
    for _ in range(runs):
        for k, fn in fns.items():
            times[k].append(timed(fn))
    return {k: statistics.median(v) for k, v in times.items()}


# ------------------------------------------------------------------------------- robot peers
def kdl_chain(PyKDL, urdf: Path, base: str, tip: str):
    """A PyKDL chain base -> tip from the URDF (a segment per joint, as kdl_parser builds it)."""
    root = ET.parse(urdf).getroot()
    by_child = {j.find("child").get("link"): j for j in root.findall("joint")}
    joints = []
    link = tip
    while link != base:
        j = by_child[link]
        joints.append(j)
        link = j.find("parent").get("link")
    chain = PyKDL.Chain()
    lower, upper = [], []
    for j in reversed(joints):
        o = j.find("origin")
        xyz = [float(v) for v in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()]
        rpy = [float(v) for v in (o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()]
        F = PyKDL.Frame(PyKDL.Rotation.RPY(*rpy), PyKDL.Vector(*xyz))
        kind = j.get("type")
        if kind == "fixed":
            joint = PyKDL.Joint(j.get("name"))  # KDL's Joint::None
        else:
            a = [float(v) for v in j.find("axis").get("xyz").split()]
            axis = F.M * PyKDL.Vector(*a)
            typ = PyKDL.Joint.RotAxis if kind in ("revolute", "continuous") else PyKDL.Joint.TransAxis
            joint = PyKDL.Joint(j.get("name"), F.p, axis, typ)
            lim = j.find("limit")
            lower.append(float(lim.get("lower")))
            upper.append(float(lim.get("upper")))
        chain.addSegment(PyKDL.Segment(j.find("child").get("link"), joint, F))
    return chain, lower, upper


def jnt(PyKDL, q):
    a = PyKDL.JntArray(len(q))
    for i, v in enumerate(q):
        a[i] = float(v)
    return a


def kdl_pose(frame) -> np.ndarray:
    x, y, z, w = frame.M.GetQuaternion()
    return np.array([frame.p[0], frame.p[1], frame.p[2], x, y, z, w])


def pose_errors(robot, q: np.ndarray, targets: np.ndarray):
    reached = robot.forward_kinematics(q)
    pos = np.linalg.norm(reached[:, :3] - targets[:, :3], axis=1)
    dot = np.abs(np.sum(reached[:, 3:] * targets[:, 3:], axis=1))
    ang = 2.0 * np.arccos(np.clip(dot, 0.0, 1.0))
    return pos, ang


def success(robot, q, targets) -> float:
    pos, ang = pose_errors(robot, q, targets)
    return float(np.mean((pos <= STRICT[0]) & (ang <= STRICT[1])))


def fk_row(robot, urdf: Path, qs: np.ndarray, runs: int) -> dict:
    import pinocchio as pin  # noqa: PLC0415

    PyKDL = import_pykdl()
    tip = robot.tip_link
    model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()
    fid = model.getFrameId(tip)
    assert model.nq == robot.dof, "pinocchio's model has other joints than the chain"
    chain, _, _ = kdl_chain(PyKDL, urdf, robot.base_link, tip)
    fk = PyKDL.ChainFkSolverPos_recursive(chain)
    rows = [np.ascontiguousarray(q) for q in qs]
    jnts = [jnt(PyKDL, q) for q in qs]
    frame = PyKDL.Frame()

    def pin_fk(q):
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacement(model, data, fid)
        return pin.SE3ToXYZQUAT(data.oMf[fid])

    # Same frame in every library: compare the poses once.
    ours = robot.forward_kinematics(qs[:20])
    for q, p, j in zip(rows[:20], ours, jnts[:20]):
        fk.JntToCart(j, frame)
        for other in (pin_fk(q), kdl_pose(frame)):
            assert np.linalg.norm(other[:3] - p[:3]) < 1e-9, "FK peers disagree on the tip frame"
            assert abs(abs(np.dot(other[3:], p[3:])) - 1) < 1e-9

    fwd = robot.forward_kinematics
    t = alternate({
        "gco batched": lambda: fwd(qs),
        "gco one call": lambda: [fwd(q) for q in rows],
        "pinocchio": lambda: [pin_fk(q) for q in rows],
        "PyKDL": lambda: [fk.JntToCart(j, frame) for j in jnts],
    }, runs)
    return {k: v / len(qs) for k, v in t.items()}


def ik_row(robot, urdf: Path, runs: int) -> dict:
    import ik as ik_bench  # noqa: PLC0415  (bench/ik.py: the smooth path)

    PyKDL = import_pykdl()
    qpath = ik_bench.smooth_path(robot, N, 0)
    targets = robot.forward_kinematics(qpath)
    start = qpath[0]
    chain, lower, upper = kdl_chain(PyKDL, urdf, robot.base_link, robot.tip_link)
    fk = PyKDL.ChainFkSolverPos_recursive(chain)
    vel = PyKDL.ChainIkSolverVel_pinv(chain)
    solver = PyKDL.ChainIkSolverPos_NR_JL(chain, jnt(PyKDL, lower), jnt(PyKDL, upper), fk, vel, 200, 1e-7)
    frames = [PyKDL.Frame(PyKDL.Rotation.Quaternion(*t[3:]), PyKDL.Vector(*t[:3])) for t in targets]
    kdl_q = np.empty((N, robot.dof))
    gco_q = np.empty((N, robot.dof))

    def kdl_warm():
        prev = jnt(PyKDL, start)
        out = PyKDL.JntArray(robot.dof)
        for i, f in enumerate(frames):
            solver.CartToJnt(prev, f, out)
            kdl_q[i] = [out[k] for k in range(robot.dof)]
            prev = out
            out = PyKDL.JntArray(robot.dof)

    def gco_warm():
        prev = start
        for i, t in enumerate(targets):
            prev = robot.inverse_kinematics(t, prev).q
            gco_q[i] = prev

    path = {}

    def gco_path():
        path["r"] = robot.inverse_kinematics_path(targets, start)

    t = alternate({"gco path": gco_path, "gco one call": gco_warm, "KDL NR_JL": kdl_warm}, runs)
    out = {k: v / N for k, v in t.items()}
    out["success"] = {"gco path": success(robot, path["r"].q, targets) * float(path["r"].converged.mean()),
                      "gco one call": success(robot, gco_q, targets),
                      "KDL NR_JL": success(robot, kdl_q, targets)}
    return out


# ------------------------------------------------------------------------------- learning peers
def tile_demos():
    import preprocessing as pre_bench  # noqa: PLC0415  (bench/preprocessing.py's generator)

    return [pre_bench.tile_demo(k, 3000 + 37 * k) for k in range(4)]


def dtw_row(demos, runs: int) -> dict:
    from dtaidistance import dtw as dtai  # noqa: PLC0415
    from tslearn.metrics import dtw_path  # noqa: PLC0415

    opts = gco.PreprocessOptions(samples=N)
    a, b = (gco.resample(d, N, gco.rdp_keypoints(d, opts.eps_position, opts.eps_angle),
                         opts.angle_scale).positions for d in demos[:2])
    a, b = np.ascontiguousarray(a), np.ascontiguousarray(b)
    # Unrelated sequences (independent random walks): the pruning bound is loose there.
    rng = np.random.default_rng(0)
    ra, rb = (np.cumsum(rng.normal(0, 0.01, (N, 3)), axis=0) for _ in range(2))
    t = alternate({
        "gco": lambda: gco.dtw(a, b),
        "dtaidistance": lambda: dtai.warping_path_fast(a, b),
        "tslearn": lambda: dtw_path(a, b),
        "gco random walks": lambda: gco.dtw(ra, rb),
        "dtaidistance random walks": lambda: dtai.warping_path_fast(ra, rb),
    }, runs)
    t["size"] = [len(a), len(b)]
    return t


def learn_row(demos, runs: int) -> dict:
    from movement_primitives.dmp import CartesianDMP  # noqa: PLC0415

    opts = gco.PreprocessOptions(samples=N)

    def ours():
        pre = gco.preprocess(demos, opts)
        gc = gco.GeneralizedCylinder.encode(pre.aligned)
        p0 = gc.axis[0] + 0.5 * (pre.positions[0, 0] - gc.axis[0])  # inside section 0
        return gco.reproduce(gc, p0)

    # pytransform3d order: position + quaternion (w, x, y, z).
    raw = [(np.asarray(d.time), np.c_[np.asarray(d.positions), np.asarray(d.orientations)[:, [3, 0, 1, 2]]])
           for d in demos]

    def dmp():
        learned = []
        for T, Y in raw:
            duration = float(T[-1] - T[0])
            m = CartesianDMP(execution_time=duration, dt=duration / (N - 1))
            m.imitate(T - T[0], Y)
            learned.append(m)
        m = learned[0]
        m.configure(start_y=raw[1][1][0], goal_y=raw[0][1][-1])
        return m.open_loop()

    return alternate({"gco": ours, "movement_primitives": dmp}, max(3, runs // 2))


def quaternion_row(demos, runs: int) -> dict:
    aligned = gco.preprocess(demos, gco.PreprocessOptions(samples=N))
    Q = np.ascontiguousarray(np.swapaxes(np.asarray(aligned.orientations), 0, 1))  # (S, K, 4)
    avg = gco.average_quaternion

    def markley_numpy():
        M = np.einsum("ski,skj->sij", Q, Q)
        _, v = np.linalg.eigh(M)
        q = v[:, :, -1]
        return q * np.where(q[:, 3:] < 0, -1.0, 1.0)

    fns = {"gco loop": lambda: [avg(q) for q in Q], "numpy Markley": markley_numpy}
    try:
        batched = avg(Q)
        fns["gco batched"] = lambda: avg(Q)
        truth = markley_numpy()
        assert np.allclose(np.abs(np.sum(batched * truth, axis=1)), 1.0, atol=1e-9)
    except (ValueError, TypeError):
        pass  # a gco without the batched form
    t = alternate(fns, runs)
    t["size"] = list(Q.shape)
    return t


def gcot_plans(count: int):
    """The worksite and `count` validated GCOT plans of phase 2 (the planner's own timings)."""
    from gco.demos import default_bundle  # noqa: PLC0415
    from gco.experiments import phase2_cases  # noqa: PLC0415
    from gco.skill import learn_bundle, planner_options  # noqa: PLC0415
    from gco.worksite import load_worksite  # noqa: PLC0415

    ws = load_worksite()
    robot = ws.robot()
    planner = gco.Planner(robot, ws.fcl_scene(robot))
    skills = learn_bundle(default_bundle())
    plans = []
    for case in phase2_cases(skills, ws, ["GCOT"], 1, 0)[:count]:
        _, target = ws.cell_target(*case.target_cell)
        plans.append(planner.plan(skills[case.skill_cell].aligned, case.start, target,
                                  planner_options(case.method, ws, case.seed)))
    return ws, plans


def collision_row(ws, plan, runs: int) -> dict:
    """The carried tile along a GCOT plan's tool path, discrete checks at every waypoint against
    every worksite box: gco.Scene.sweep_poses against python-fcl's dynamic AABB tree manager."""
    import fcl  # noqa: PLC0415
    from scipy.spatial.transform import Rotation  # noqa: PLC0415

    scene = ws.fcl_scene()
    tool_path = np.asarray(plan.poses)

    def transform(pose):
        return fcl.Transform(Rotation.from_quat(pose[3:]).as_matrix(), pose[:3])

    boxes = [fcl.CollisionObject(fcl.Box(*b.size), transform(np.asarray(b.pose))) for b in ws.oriented_boxes()]
    manager = fcl.DynamicAABBTreeCollisionManager()
    manager.registerObjects(boxes)
    manager.setup()
    tile = fcl.CollisionObject(fcl.Box(*ws.tile_size), fcl.Transform())
    tile_poses = [transform(ws.tile_pose_for_tool(p)) for p in tool_path]
    hits = {}

    def peer():
        n = 0
        for tf in tile_poses:
            tile.setTransform(tf)
            data = fcl.CollisionData()
            manager.collide(tile, data, fcl.defaultCollisionCallback)
            n += data.result.is_collision
        hits["python-fcl"] = n

    def ours():
        hits["gco"] = scene.sweep_poses(tool_path, continuous=False, measure_distance=False)

    t = alternate({"gco": ours, "python-fcl": peer}, runs)
    t = {k: v / len(tool_path) for k, v in t.items()}
    t["waypoints"] = len(tool_path)
    t["obstacles"] = len(boxes)
    t["colliding_poses"] = {"python-fcl": hits["python-fcl"], "gco collision_free": bool(hits["gco"].collision_free)}
    return t


def validation_row(plans) -> dict:
    times = [p.times.as_dict() for p in plans]
    return {"plan_ms": statistics.median(t["plan_ms"] for t in times),
            "validation_ms": statistics.median(t["validation_ms"] for t in times),
            "cases": len(plans), "waypoints": int(np.median([len(p.poses) for p in plans]))}


# ------------------------------------------------------------------------------- report
def fmt(seconds: float) -> str:
    if seconds < 1e-3:
        return f"{seconds * 1e6:.2f} µs"
    if seconds < 1.0:
        return f"{seconds * 1e3:.2f} ms"
    return f"{seconds:.2f} s"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=7, help="runs per row (median)")
    ap.add_argument("--json", metavar="PATH")
    args = ap.parse_args()

    from gco.worksite import load_worksite  # noqa: PLC0415

    ws = load_worksite()
    robot = copy.copy(ws.robot())
    robot.base_pose = [0, 0, 0, 0, 0, 0, 1]  # the peers work in the base frame
    import ik as ik_bench  # noqa: PLC0415

    qs = ik_bench.smooth_path(robot, N, 1)
    demos = tile_demos()

    rows = []  # (task, gco label, gco s, peer label, peer s, size)
    fk = fk_row(robot, ws.urdf, qs, args.runs)
    for peer in ("pinocchio", "PyKDL"):
        rows.append((f"FK to {robot.tip_link}, per pose", "gco batched", fk["gco batched"], peer, fk[peer]))
        rows.append((f"FK to {robot.tip_link}, per pose", "gco one call", fk["gco one call"], peer, fk[peer]))
    ik = ik_bench_result = ik_row(robot, ws.urdf, args.runs)
    rows.append(("IK warm, smooth 1,500-pose path, per pose", "gco path", ik["gco path"], "KDL NR_JL", ik["KDL NR_JL"]))
    rows.append(("IK warm, smooth 1,500-pose path, per pose", "gco one call", ik["gco one call"], "KDL NR_JL", ik["KDL NR_JL"]))
    dtw = dtw_row(demos, args.runs)
    for peer in ("dtaidistance", "tslearn"):
        rows.append(("exact DTW 1,500 x 1,500, 3-D, with path (two tile demos)", "gco", dtw["gco"], peer, dtw[peer]))
    rows.append(("exact DTW 1,500 x 1,500, 3-D, with path (two random walks)", "gco", dtw["gco random walks"],
                 "dtaidistance", dtw["dtaidistance random walks"]))
    learn = learn_row(demos, args.runs)
    rows.append(("learn + reproduce, 4 x ~3,000 -> 1,500", "gco", learn["gco"], "movement_primitives CartesianDMP",
                 learn["movement_primitives"]))
    quat = quaternion_row(demos, args.runs)
    ours = "gco batched" if "gco batched" in quat else "gco loop"
    rows.append(("quaternion average, 1,500 sections x 4", ours, quat[ours], "numpy Markley (vectorised)",
                 quat["numpy Markley"]))
    if ours != "gco loop":
        rows.append(("quaternion average, 1,500 sections x 4", "gco loop", quat["gco loop"],
                     "numpy Markley (vectorised)", quat["numpy Markley"]))
    ws_plans, plans = gcot_plans(max(4, args.runs))
    coll = collision_row(ws_plans, plans[0], args.runs)
    rows.append((f"tile collision check along a plan ({coll['waypoints']} poses, {coll['obstacles']} boxes), "
                 "per pose", "gco", coll["gco"], "python-fcl", coll["python-fcl"]))
    valid = validation_row(plans)

    m = machine()
    load = os.getloadavg()
    print(f"machine: {m['cpu']}, {m['cores']} CPUs, Python {m['python']}, numpy {m['numpy']}; "
          f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}; median of {args.runs} runs, "
          "libraries alternating")
    print()
    print("| task | gco | peer | ratio (peer ÷ gco) |")
    print("|---|---|---|---|")
    for task, gl, gs, pl, ps in rows:
        print(f"| {task} | {fmt(gs)} ({gl}) | {fmt(ps)} ({pl}) | {ps / gs:.1f} |")
    print(f"| validation of a GCOT plan ({valid['waypoints']} waypoints, {valid['cases']} cases) | "
          f"{valid['validation_ms']:.1f} ms | our planning {valid['plan_ms']:.1f} ms | "
          f"{valid['validation_ms'] / valid['plan_ms']:.2f}× planning |")
    print()
    s = ik_bench_result["success"]
    print("IK success at 1e-6 m / 1e-5 rad: " + ", ".join(f"{k} {100 * v:.1f} %" for k, v in s.items()))
    print(f"collision row: {coll['colliding_poses']} (python-fcl loops in Python, one collide() per pose)")
    print("DTW local cost: gco sums Euclidean distances; dtaidistance and tslearn the root of summed squares")

    if args.json:
        out = {"machine": m, "load_average": load, "runs": args.runs,
               "rows": [{"task": t, "gco": gl, "gco_s": gs, "peer": pl, "peer_s": ps, "ratio": ps / gs}
                        for t, gl, gs, pl, ps in rows],
               "validation": valid, "ik_success": s, "fk_s": fk, "ik_s": {k: v for k, v in ik.items() if k != "success"},
               "dtw_s": dtw, "learn_s": learn, "quaternion_s": quat, "collision_s": coll}
        path = Path(args.json)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(path.suffix + ".tmp")
        tmp.write_text(json.dumps(out, indent=2))
        os.replace(tmp, path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
