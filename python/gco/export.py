"""``gco export``: a plan file's timed trajectory in what a controller consumes.

Formats (:data:`FORMATS`):

- ``ros2-bag``: one ``trajectory_msgs/msg/JointTrajectory`` message on ``/joint_trajectory``,
  joint names as in the URDF, written with rosbags (no ROS install; a rosbag2 directory, sqlite3
  storage). Replay it with ``ros2 bag play``.
- ``ros2-yaml``: the same message as YAML for ``ros2 topic pub --once /TOPIC
  trajectory_msgs/msg/JointTrajectory "$(cat OUT)"``, and beside it ``<stem>.goal.yaml``, a
  ``control_msgs/action/FollowJointTrajectory`` goal for ``ros2 action send_goal``.
- ``krl``: a KUKA KRL module, ``OUT`` (.src) and its ``.dat``: the tool and base frames, a PTP
  to the start, then the path as ``SPTP`` spline motions (KSS 8.3 and later) or, with
  ``krl_motion="PTP"``, as ``PTP ... C_PTP`` for older controllers. See :func:`write_krl`.
- ``csv``: ``time`` (s) and one column per joint (rad).

Bad input is a ValueError with one line (the CLI exits 2): an unknown format (the message lists
the formats), a plan that was not approved (unless `force`), a plan without a trajectory.

KRL axis values and the sign convention. A1-A6 in degrees are the URDF joints a1-a6 in
radians x 180/pi, no offsets and no sign flips: the URDF's axes are the ROS-Industrial KUKA
ones (a1 about -z, a4 and a6 about -x), which are built so that they agree with the controller.
KUKA's HOME {A1 0, A2 -90, A3 90, A4 0, A5 0, A6 0} is the upper arm vertical and the forearm
horizontal, and a positive A1 turns the arm clockwise seen from above (tests/py/test_export.py
checks both on the URDF).
"""

from __future__ import annotations

import math
import os
import re
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

FORMATS = ("ros2-bag", "ros2-yaml", "krl", "csv")
TOPIC = "/joint_trajectory"
JOINT_TRAJECTORY = "trajectory_msgs/msg/JointTrajectory"


@dataclass
class Written:
    """What an export wrote, and a one-line summary for the terminal."""

    paths: list[Path]
    summary: str
    report: dict = field(default_factory=dict)


def export(plan_path, fmt: str, out, force: bool = False, scene=None, replace: bool = False,
           speed_scale: float = 1.0, from_joints=None, **options) -> Written:
    """Reads plan file `plan_path` and writes its trajectory to `out` in format `fmt`.

    The plan is checked as gco.planfile.checked_plan does (schema and robot always; approval and
    the binding to its scene and URDF unless `force`), and `out` before anything is written:
    a file output replaces only a regular file; the bag's directory must not exist or be empty,
    or with `replace` hold only a rosbag2 bag. ROS 2 and CSV outputs may be slowed uniformly
    (`speed_scale` in (0, 1]: 1/speed_scale of the time, within the limits) and start with a
    move from the joint state `from_joints` (a transfer planned by OMPL and validated like
    the cycle's, :func:`move_to_start`)."""
    from .atomic import check_replaceable
    from .planfile import checked_plan

    if fmt not in FORMATS:
        raise ValueError(f"unknown format {fmt!r}; the formats are {', '.join(FORMATS)}")
    out = Path(out)
    if re.search(r"[\x00-\x1f\x7f]", str(out)):
        raise ValueError(f"{str(out)!r}: an output name with a control character")
    if fmt == "ros2-bag":
        bag_target(out, replace)
    else:
        for p in outputs(fmt, out):
            check_replaceable(p)
    rec, ws, robot, _ = checked_plan(plan_path, scene, force=force)
    if rec.trajectory is None:
        raise ValueError(f"{plan_path} has no trajectory (plan status {rec.status}): only a "
                         "collision-free plan is timed; re-plan it")
    if speed_scale != 1.0 or from_joints is not None:
        if fmt == "krl":
            raise ValueError("krl: a KRL program is slowed by the controller's override and "
                             "moves to its start with its first PTP; --speed-scale and "
                             "--from-joints are for the ROS 2 and CSV outputs")
        import dataclasses

        rec = dataclasses.replace(rec, trajectory=move_to_start(rec, ws, robot, from_joints,
                                                                speed_scale))
    if fmt == "ros2-bag":
        return write_bag(rec, out, replace=replace)
    if fmt == "ros2-yaml":
        return write_yaml(rec, out)
    if fmt == "krl":
        return write_krl(rec, out, worksite=ws, robot=robot, **options)
    return write_csv(rec, out)


def move_to_start(rec, worksite, robot, from_joints=None, speed_scale: float = 1.0):
    """The plan's trajectory at `speed_scale` (gco.cycle.retimed), after a move from joint state
    `from_joints` to its first sample: OMPL's transfer in the scene that first sample is in
    (the tile on the tool for a plan of the skill alone; under the feed's next tile for a
    cycle), proven by the continuous sweep. ValueError when there is none."""
    from . import _core
    from .cycle import cycle_scene, retimed

    tr = rec.trajectory
    if not (isinstance(speed_scale, (int, float)) and 0.0 < speed_scale <= 1.0):
        raise ValueError(f"--speed-scale must be in (0, 1], got {speed_scale}")
    path = None
    if from_joints is not None:
        q = np.asarray(from_joints, float)
        lo, hi = np.asarray(robot.lower_limits, float), np.asarray(robot.upper_limits, float)
        if q.shape != (robot.dof,) or not np.all(np.isfinite(q)):
            raise ValueError(f"--from-joints: {robot.dof} finite joint values expected")
        if np.any(q < lo) or np.any(q > hi):
            raise ValueError("--from-joints: outside the robot's joint limits")
        cycle = tr.part_list[0]["name"] != "skill"
        scene = cycle_scene(worksite, robot, carry=not cycle, feed_tile=cycle)
        t = _core.plan_transfer(scene, robot, q, tr.positions[0])
        if not t.ok():
            c = t.collision
            raise ValueError(f"--from-joints: no clear move to the plan's start "
                             f"({t.status.name}: {c.body} at {c.obstacle})")
        path = np.asarray(t.path, float)
    return retimed(tr, tr.limits, float(speed_scale), prepend=path, stop=worksite.tool.stop)


def outputs(fmt: str, out: Path) -> list[Path]:
    """The files format `fmt` writes for `out` (KRL: the .src and its .dat; YAML: the message
    and the action goal)."""
    if fmt == "krl":
        krl_module_name(out)
        return [out, out.with_suffix(".dat")]
    if fmt == "ros2-yaml":
        return [out, out.with_name(out.stem + ".goal" + out.suffix)]
    return [out]


#: what a rosbag2 directory holds; a directory with anything else is a user's, never replaced
_BAG_FILES = re.compile(r"^(metadata\.yaml|.*\.(db3|db3-shm|db3-wal|mcap))$")


def bag_target(out: Path, replace: bool) -> None:
    """ValueError unless the bag directory `out` may be written: absent or empty, or (with
    `replace`) a directory that holds only a rosbag2 bag."""
    if not (out.exists() or out.is_symlink()):
        return
    if out.is_symlink() or not out.is_dir():
        raise ValueError(f"{out} exists and is not a directory: refusing to replace it")
    entries = [p for p in out.iterdir()]
    if not entries:
        return
    if not replace:
        raise ValueError(f"{out} exists and is not empty: choose another --out, or pass "
                         "--replace to replace the bag in it")
    foreign = [p.name for p in entries if not (p.is_file() and _BAG_FILES.match(p.name))]
    if foreign or not (out / "metadata.yaml").is_file():
        what = ", ".join(foreign[:3]) or "no metadata.yaml"
        raise ValueError(f"{out} holds more than a rosbag2 bag ({what}): refusing to replace it "
                         "even with --replace")


def _names(rec) -> list[str]:
    names = list(rec.trajectory.limits.joint_names or rec.joint_names)
    if len(names) != rec.trajectory.positions.shape[1]:
        raise ValueError("the plan's joint names do not match its trajectory")
    return names


# ------------------------------------------------------------------------------- csv
def write_csv(rec, out: Path) -> Written:
    from .atomic import write_text

    tr = rec.trajectory
    rows = np.column_stack([tr.time, tr.positions])
    lines = [",".join(["time"] + _names(rec))]
    lines += [",".join(repr(float(v)) for v in row) for row in rows]
    write_text(out, "\n".join(lines) + "\n")
    return Written([out], f"wrote {out}: {len(rows)} waypoints, {tr.duration:.3f} s (csv, rad)")


# ------------------------------------------------------------------------------- ROS 2
def _duration(t: float) -> tuple[int, int]:
    ns = int(round(t * 1e9))
    return ns // 1_000_000_000, ns % 1_000_000_000


def joint_trajectory_message(rec, typestore):
    """The plan's trajectory as a rosbags ``trajectory_msgs/msg/JointTrajectory``."""
    T = typestore.types
    Header, Time = T["std_msgs/msg/Header"], T["builtin_interfaces/msg/Time"]
    Duration, Point = T["builtin_interfaces/msg/Duration"], T["trajectory_msgs/msg/JointTrajectoryPoint"]
    tr = rec.trajectory
    points = []
    for k in range(len(tr.time)):
        s, ns = _duration(float(tr.time[k]))
        points.append(Point(positions=np.ascontiguousarray(tr.positions[k], np.float64),
                            velocities=np.ascontiguousarray(tr.velocities[k], np.float64),
                            accelerations=np.ascontiguousarray(tr.accelerations[k], np.float64),
                            effort=np.empty(0, np.float64),
                            time_from_start=Duration(sec=s, nanosec=ns)))
    # stamp 0: "start when received"; the joints need no frame
    return T[JOINT_TRAJECTORY](header=Header(stamp=Time(sec=0, nanosec=0), frame_id=""),
                               joint_names=_names(rec), points=points)


def _typestore():
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_HUMBLE)


def write_bag(rec, out: Path, replace: bool = False) -> Written:
    """A rosbag2 directory `out` with the one message, written beside it and moved into place
    (:func:`bag_target` decides whether an existing `out` may be replaced; it is replaced
    only once the new bag is complete)."""
    from rosbags.rosbag2 import Writer

    bag_target(out, replace)
    typestore = _typestore()
    msg = joint_trajectory_message(rec, typestore)
    out.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(dir=out.parent, prefix="." + out.name))
    tmp = work / "bag"
    try:
        with Writer(tmp, version=8) as writer:
            conn = writer.add_connection(TOPIC, JOINT_TRAJECTORY, typestore=typestore)
            writer.write(conn, 0, typestore.serialize_cdr(msg, JOINT_TRAJECTORY))
        if out.exists():
            os.replace(out, work / "old")
        os.replace(tmp, out)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    tr = rec.trajectory
    return Written([out], f"wrote {out}: rosbag2, 1 {JOINT_TRAJECTORY} on {TOPIC}, "
                          f"{len(tr.time)} points, {tr.duration:.3f} s")


def _flow(v) -> str:
    return "[" + ", ".join(repr(float(x)) for x in v) + "]"


def joint_trajectory_yaml(rec, indent: str = "") -> str:
    """The message as YAML (block mappings, flow sequences of full-precision floats)."""
    tr = rec.trajectory
    lines = [f"{indent}header:", f"{indent}  stamp: {{sec: 0, nanosec: 0}}",
             f"{indent}  frame_id: ''",
             f"{indent}joint_names: [" + ", ".join(_names(rec)) + "]", f"{indent}points:"]
    for k in range(len(tr.time)):
        s, ns = _duration(float(tr.time[k]))
        lines += [f"{indent}- positions: {_flow(tr.positions[k])}",
                  f"{indent}  velocities: {_flow(tr.velocities[k])}",
                  f"{indent}  accelerations: {_flow(tr.accelerations[k])}",
                  f"{indent}  effort: []",
                  f"{indent}  time_from_start: {{sec: {s}, nanosec: {ns}}}"]
    return "\n".join(lines) + "\n"


def write_yaml(rec, out: Path) -> Written:
    from .atomic import write_text

    head = (f"# {JOINT_TRAJECTORY} from a gco plan ({rec.method}, cell {list(rec.cell)}); "
            f"ros2 topic pub --once /TOPIC {JOINT_TRAJECTORY} \"$(cat {out.name})\"\n")
    write_text(out, head + joint_trajectory_yaml(rec))
    goal = out.with_name(out.stem + ".goal" + out.suffix)
    # A goal tolerance of zero lets the controller use its own defaults.
    goal_head = ("# control_msgs/action/FollowJointTrajectory goal; ros2 action send_goal "
                 "/CONTROLLER/follow_joint_trajectory control_msgs/action/FollowJointTrajectory "
                 f"\"$(cat {goal.name})\"\n")
    write_text(goal, goal_head + "trajectory:\n" + joint_trajectory_yaml(rec, "  ")
               + "goal_time_tolerance: {sec: 0, nanosec: 0}\n")
    return Written([out, goal], f"wrote {out} (JointTrajectory) and {goal} (FollowJointTrajectory "
                                f"goal): {len(rec.trajectory.time)} points")


# ------------------------------------------------------------------------------- KUKA KRL
#: defaults of the KRL export (see write_krl)
KRL_TOLERANCE_DEG = 0.1
#: shortest motion: two interpolation cycles of the KRC (12 ms each), so that with the advance
#: run at its maximum ($ADVANCE = 5) the controller has planned >= 0.1 s of path ahead
KRL_MIN_MOTION_S = 0.024
KRL_START_VELOCITY = 10
KRL_ADVANCE = 5


def thin(q: np.ndarray, t: np.ndarray, tolerance: float, min_motion: float) -> np.ndarray:
    """Indices of the waypoints a KRL program keeps: the ends, the points the joint-space chord
    between kept points misses by more than `tolerance` (rad, any joint; Ramer-Douglas-Peucker),
    then no two kept points closer in time than `min_motion` (s) so each motion lasts long
    enough for the controller to plan $ADVANCE motions ahead."""
    keep = np.zeros(len(q), bool)
    keep[[0, -1]] = True
    stack = [(0, len(q) - 1)]
    while stack:
        a, b = stack.pop()
        if b - a < 2:
            continue
        s = (t[a + 1:b] - t[a]) / max(t[b] - t[a], 1e-12)
        chord = q[a] + s[:, None] * (q[b] - q[a])
        dev = np.abs(q[a + 1:b] - chord).max(axis=1)
        k = int(np.argmax(dev))
        if dev[k] > tolerance:
            m = a + 1 + k
            keep[m] = True
            stack += [(a, m), (m, b)]
    idx = np.flatnonzero(keep)
    out = [idx[0]]
    for i in idx[1:-1]:
        if t[i] - t[out[-1]] >= min_motion and t[idx[-1]] - t[i] >= min_motion:
            out.append(i)
    out.append(idx[-1])
    return np.asarray(out)


def chord_deviation(q: np.ndarray, t: np.ndarray, kept: np.ndarray) -> np.ndarray:
    """Per waypoint, the joints of the piecewise-linear (in time) path through `kept`."""
    return np.column_stack([np.interp(t, t[kept], q[kept, j]) for j in range(q.shape[1])])


#: KRL's rules for a module name (KSS 8: at most 24 characters, letters, digits and _, not
#: starting with a digit; $ is kept for system variables)
KRL_NAME_RULES = ((re.compile(r"^.{1,24}$"), "at most 24 characters"),
                  (re.compile(r"^[A-Za-z0-9_]*$"), "only letters A-Z, digits and _"),
                  (re.compile(r"^[^0-9]"), "not starting with a digit"))


def krl_module_name(out: Path) -> str:
    """The KRL module name of `out`: its file name without .src, which the controller requires
    to equal the DEF's name. ValueError naming the rule a name breaks."""
    if out.suffix.lower() != ".src":
        raise ValueError(f"{out}: a KRL program ends in .src (its .dat is written beside it)")
    name = out.stem
    for rule, what in KRL_NAME_RULES:
        if not rule.match(name):
            raise ValueError(f"{out}: {name!r} cannot be a KRL module name, which the file's "
                             f"name must be: {what}")
    return name


def _abc(quat) -> tuple[float, float, float]:
    """KUKA A, B, C (degrees) of a unit quaternion (x, y, z, w): R = Rz(A) Ry(B) Rx(C)."""
    x, y, z, w = (float(v) for v in quat)
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    b = math.asin(max(-1.0, min(1.0, -R[2, 0])))
    a = math.atan2(R[1, 0], R[0, 0])
    c = math.atan2(R[2, 1], R[2, 2])
    return math.degrees(a), math.degrees(b), math.degrees(c)


def _frame(p) -> str:
    a, b, c = _abc(p[3:])
    x, y, z = (1000.0 * float(v) for v in p[:3])
    return f"{{X {x:.4f},Y {y:.4f},Z {z:.4f},A {a:.4f},B {b:.4f},C {c:.4f}}}"


def _e6axis(deg) -> str:
    axes = ",".join(f"A{i + 1} {v:.6f}" for i, v in enumerate(deg))
    return "{" + axes + ",E1 0.0,E2 0.0,E3 0.0,E4 0.0,E5 0.0,E6 0.0}"


def _load(mass: float, com, inertia) -> str:
    """A KRL LOAD: kg, the centre of mass in mm (no rotation), the moments in kg m^2."""
    x, y, z = (1000.0 * float(v) for v in com)
    jx, jy, jz = (float(v) for v in inertia)
    return (f"{{M {mass:.4f},CM {{X {x:.4f},Y {y:.4f},Z {z:.4f},A 0.0,B 0.0,C 0.0}},"
            f"J {{X {jx:.6f},Y {jy:.6f},Z {jz:.6f}}}}}")


def _vacuum(tool, on: bool, why: str) -> list[str]:
    """The vacuum output set, and the wait for its switch (timer 1 as the timeout)."""
    o, i = tool.vacuum_output, tool.vacuum_switch
    cond = f"$IN[{i}]" if on else f"NOT $IN[{i}]"
    return [f"; vacuum {'on' if on else 'off'}: {why}", f"$OUT[{o}]={'TRUE' if on else 'FALSE'}",
            f"$TIMER[1]={-int(round(tool.switch_timeout * 1000))}", "$TIMER_STOP[1]=FALSE",
            f"WAIT FOR {cond} OR $TIMER_FLAG[1]", "$TIMER_STOP[1]=TRUE",
            f"IF NOT ({cond}) THEN", f"  HALT ; the vacuum switch $IN[{i}] did not follow "
            f"within {tool.switch_timeout:g} s", "ENDIF"]


def _junction(after: str, tool, stop_s: float) -> list[str]:
    """What the controller does in the stop after part `after`: grip, release or only wait."""
    if after == "approach":
        return (_vacuum(tool, True, "grip the tile at the feed") +
                [f"WAIT SEC {tool.grip:g}", "$LOAD=GCO_LOAD_TILE"])
    if after == "skill":
        return (_vacuum(tool, False, "release the tile on the flanges") +
                ["$LOAD=GCO_LOAD_TOOL", f"WAIT SEC {tool.settle:g}"])
    return [f"WAIT SEC {stop_s:g}"]


def _percent(ratio: float) -> int:
    return int(min(100, max(1, math.ceil(100.0 * ratio - 1e-9))))


def write_krl(rec, out: Path, krl_motion: str = "SPTP", tolerance_deg: float = KRL_TOLERANCE_DEG,
              min_motion_s: float = KRL_MIN_MOTION_S, start_velocity: int = KRL_START_VELOCITY,
              max_velocity=None, max_acceleration=None, robot=None, worksite=None) -> Written:
    """A KRL module: ``out`` (.src) and ``out.with_suffix('.dat')``.

    - Frames: ``$TOOL`` is the tcp in tool0 (the controller's flange system, z out of the
      flange) and ``$BASE`` the plan's world frame in the robot's base (so $POS_ACT reads in
      the plan's world coordinates), from the URDF (FK to tool0 and to the tcp) and the
      plan's base pose.
    - A PTP to the start at `start_velocity` percent, then one motion per kept waypoint
      (:func:`thin`: `tolerance_deg`, `min_motion_s`), ``SPTP ... WITH $VEL_AXIS[i]=..,
      $ACC_AXIS[i]=.. C_SPL`` (or ``$VEL_AXIS[i]=..`` lines and ``PTP ... C_PTP``), the last
      one exact. The percentages are those the timing reaches on the motion's stretch of the
      trajectory, of the machine-data maxima `max_velocity` (rad/s) and `max_acceleration`
      (rad/s^2), by default the ones the trajectory was timed with (the URDF's velocity limits
      and the description's declared acceleration limits); they are written in the .dat.
    - The deviation the thinning costs (joint space, degrees, and at the tcp, mm, of the chord
      path through the kept waypoints against the trajectory's) is in the .dat and the report.
    """
    from .atomic import write_text
    from .worksite import load_worksite

    if krl_motion not in ("SPTP", "PTP"):
        raise ValueError(f"krl_motion must be SPTP or PTP, got {krl_motion!r}")
    if not 1 <= int(start_velocity) <= 100:
        raise ValueError(f"start_velocity must be a percentage in [1, 100], got {start_velocity}")
    if not tolerance_deg > 0 or not min_motion_s >= 0:
        raise ValueError("tolerance_deg must be > 0 and min_motion_s >= 0")
    name = krl_module_name(out)
    tr = rec.trajectory
    names = _names(rec)
    if len(names) != 6:
        raise ValueError(f"a KRL program drives A1-A6; this plan has {len(names)} joints")
    vmax = np.asarray(tr.limits.velocity if max_velocity is None else max_velocity, float)
    amax = np.asarray(tr.limits.acceleration if max_acceleration is None else max_acceleration, float)
    if vmax.shape != (6,) or amax.shape != (6,) or not (np.all(vmax > 0) and np.all(amax > 0)):
        raise ValueError("max_velocity and max_acceleration need 6 positive values")
    q, t = tr.positions, tr.time
    parts = tr.part_list
    # thinned part by part: a part's ends (where the arm stops) are always kept
    kept = np.concatenate([p["first"] + thin(q[p["first"]:p["last"] + 1],
                                             t[p["first"]:p["last"] + 1] - t[p["first"]],
                                             math.radians(tolerance_deg), min_motion_s)
                           for p in parts])
    chord = chord_deviation(q, t, kept)
    dev_deg = float(np.degrees(np.abs(chord - q).max()))
    import copy

    worksite = worksite if worksite is not None else load_worksite(rec.scene)
    robot = copy.copy(robot) if robot is not None else worksite.robot()
    if rec.base_pose is not None:
        robot.base_pose = np.asarray(rec.base_pose, float)
    dev_mm = float(1000 * np.linalg.norm(np.asarray(robot.forward_kinematics(chord))[:, :3]
                                         - np.asarray(robot.forward_kinematics(q))[:, :3],
                                         axis=1).max())
    deg = np.degrees(q)

    # frames: the tcp in tool0 (the controller's flange system, z out: ROS-I's tool0 is the
    # KRC's $TOOL = NULLFRAME), the plan's world in the robot's base ($ROBROOT = $WORLD)
    from . import _core
    from ._pose import compose, inverse

    tool0 = _core.Robot.from_urdf_file(str(worksite.urdf), robot.base_link, "tool0")
    tool0.base_pose = np.asarray(robot.base_pose, float)
    q_mid = q[len(q) // 2]
    tool = compose(inverse(np.asarray(tool0.forward_kinematics(q_mid))),
                   np.asarray(robot.forward_kinematics(q_mid)))
    base = inverse(np.asarray(robot.base_pose, float))
    from .cycle import payload

    cfg = worksite.tool
    loads = {k: payload(cfg, worksite.tile_size, worksite.tile_mass, tool, with_tile=k == "TILE")
             for k in ("TOOL", "TILE")}

    dat = out.with_suffix(".dat")
    rows_dat = ["&ACCESS RVP", "&REL 1", f"DEFDAT {name} PUBLIC",
                f"; written by gco export: {rec.method} plan for cell {list(rec.cell)}, "
                f"{rec.format}; scene {Path(rec.scene).name}",
                "; A1-A6 in degrees = URDF joint_a1-a6 (rad) x 180/pi (ROS-Industrial axes, "
                "no offsets or sign flips)",
                "; machine data assumed for $VEL_AXIS / $ACC_AXIS percentages:"]
    for i in range(6):
        rows_dat.append(f";   A{i + 1} ({names[i]}): {math.degrees(vmax[i]):.3f} deg/s, "
                        f"{math.degrees(amax[i]):.3f} deg/s^2")
    rows_dat += [f"; waypoints thinned {len(q)} -> {len(kept)} (tolerance {tolerance_deg:g} deg, "
                 f"motions >= {min_motion_s:g} s): max deviation {dev_deg:.4f} deg (joint), "
                 f"{dev_mm:.2f} mm (tcp)",
                 f"; duration of the timed trajectory {tr.duration:.3f} s",
                 f"DECL FRAME GCO_TOOL={_frame(tool)}",
                 f"DECL FRAME GCO_BASE={_frame(base)}",
                 "; $LOAD in the flange frame: the tool alone, and the tool holding the tile "
                 f"({worksite.tile_mass:g} kg)"]
    rows_dat += [f"DECL LOAD GCO_LOAD_{k}={_load(*v)}" for k, v in loads.items()]
    rows_dat.append("; XPk is the trajectory's waypoint at GCO_T[k] s; parts: "
                    + ", ".join(f"{p['name']} XP{int(np.searchsorted(kept, p['first'])) + 1}-"
                                f"XP{int(np.searchsorted(kept, p['last'])) + 1}" for p in parts))
    rows_dat.append(f"DECL REAL GCO_T[{len(kept)}]")
    for k, i in enumerate(kept):
        rows_dat.append(f"DECL E6AXIS XP{k + 1}={_e6axis(deg[i])}")
        rows_dat.append(f"GCO_T[{k + 1}]={t[i]:.6f}")
    rows_dat.append("ENDDAT")

    vel_ratio = np.abs(tr.velocities) / vmax
    acc_ratio = np.abs(tr.accelerations) / amax
    rows = ["&ACCESS RVP", "&REL 1", f"DEF {name}( )",
            "; gco export. First run: T1, reduced override, a person at the enabling switch.",
            "$TOOL=GCO_TOOL", "$BASE=GCO_BASE", f"$ADVANCE={KRL_ADVANCE}",
            "$APO.CPTP=50", "$APO.CDIS=5",
            "; to the start, slowly"]
    rows += [f"$VEL_AXIS[{j + 1}]={int(start_velocity)}" for j in range(6)]
    rows += [f"$ACC_AXIS[{j + 1}]={int(start_velocity)}" for j in range(6)]
    cycle = parts[0]["name"] != "skill"
    rows += [f"$LOAD=GCO_LOAD_{'TOOL' if cycle else 'TILE'}", "PTP XP1"]
    if not cycle:
        rows += _vacuum(cfg, True, "the tile is on the tool at the start")
    part_of = np.zeros(len(kept), int)
    for n, p in enumerate(parts):
        part_of[(kept >= p["first"]) & (kept <= p["last"])] = n
    for k in range(1, len(kept)):
        a, b = kept[k - 1], kept[k]
        if part_of[k] != part_of[k - 1]:  # a stop between two parts: the I/O of the cycle
            rows += _junction(parts[part_of[k - 1]]["name"], cfg, float(t[b] - t[a]))
            continue  # the same joints: no motion
        if k == 1 or part_of[k] != part_of[k - 2]:
            rows.append(f"; {parts[part_of[k]]['name']}")
        pv = _percent(float(vel_ratio[a:b + 1].max()))
        pa = _percent(float(acc_ratio[a:b + 1].max()))
        last = k == len(kept) - 1 or part_of[k + 1] != part_of[k]
        if krl_motion == "SPTP":
            with_ = ",".join([f"$VEL_AXIS[{j + 1}]={pv}" for j in range(6)]
                             + [f"$ACC_AXIS[{j + 1}]={pa}" for j in range(6)])
            rows.append(f"SPTP XP{k + 1} WITH {with_}" + ("" if last else " C_SPL"))
        else:
            rows += [f"$VEL_AXIS[{j + 1}]={pv}" for j in range(6)]
            rows += [f"$ACC_AXIS[{j + 1}]={pa}" for j in range(6)]
            rows.append(f"PTP XP{k + 1}" + ("" if last else " C_PTP"))
    if not cycle:  # the skill alone ends at the seat: release there
        rows += _junction("skill", cfg, cfg.settle)
    rows.append("END")
    write_text(dat, "\n".join(rows_dat) + "\n")
    write_text(out, "\n".join(rows) + "\n")
    report = dict(waypoints=len(q), kept=len(kept), deviation_deg=dev_deg, deviation_mm=dev_mm,
                  motion=krl_motion)
    return Written([out, dat], f"wrote {out} and {dat}: {krl_motion}, {len(q)} -> {len(kept)} "
                               f"waypoints, max deviation {dev_deg:.4f} deg / {dev_mm:.2f} mm",
                   report)
