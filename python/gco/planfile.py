"""Plan files: the typed plan record (:class:`PlanRecord`), its reader and its writer.

A plan file is what leaves the planner: the joint path, the tool poses it reaches, the timed
trajectory a controller is sent, the validation result and the approval. JSON (``.json``, nested
lists) or NPZ (``.npz``, arrays plus the rest as JSON text), both written atomically.

Format versions (``format``: ``gco-plan-<version>``); every change of the format bumps it:

- 1: joints, tool poses (the planner's IK targets: for GC and GCT the start orientation, not
  the one reached), cylinder, status, approval.
- 2 (:data:`FORMAT_VERSION`): ``poses`` are the forward kinematics of ``joints`` for every
  method; ``frame`` names the link they are the pose of (``tcp``, the tool's tip) and
  ``reference_frame`` the frame they are in (``world``, with the robot's ``base_pose`` in it);
  ``joint_names`` as in the URDF; ``trajectory`` holds ``time`` (s from the start),
  ``positions``, ``velocities``, ``accelerations`` (rad, per joint) and the ``limits`` it was
  timed with (absent for a plan that is not collision free: nothing to send).

A reader rejects an older or unknown version with a message that says to re-plan (the CLI
exits 2): version 1 has no trajectory and its GC/GCT poses are not the robot's, so no exact
conversion exists.
"""

from __future__ import annotations

import dataclasses
import io
import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .timing import JointLimits, TimedTrajectory

FORMAT_VERSION = 2
FORMAT = f"gco-plan-{FORMAT_VERSION}"
_PREFIX = "gco-plan-"
#: the link whose poses a plan file holds, and the frame they are expressed in
TIP_FRAME = "tcp"
REFERENCE_FRAME = "world"
#: top-level arrays (NPZ arrays; nested lists in JSON) and the trajectory's
_ARRAYS = ("joints", "poses", "cylinder_positions")
_TRAJECTORY_ARRAYS = ("time", "positions", "velocities", "accelerations")


@dataclass
class PlanRecord:
    """A plan file's content. ``poses[i]`` is the pose of ``frame`` reached by ``joints[i]``
    (forward kinematics), in ``reference_frame``; see the module docstring."""

    scene: str
    cell: tuple[int, int]
    joints: np.ndarray                          # (N, dof) rad
    poses: np.ndarray                           # (N, 7) x, y, z, qx, qy, qz, qw
    start: list[float] = field(default_factory=list)
    method: str = ""
    status: str = ""
    start_case: str = ""
    collision: str = ""
    insertion: int = -1
    critical_indices: list[int] = field(default_factory=list)
    times: dict = field(default_factory=dict)
    frame: str = TIP_FRAME
    reference_frame: str = REFERENCE_FRAME
    base_pose: list[float] | None = None       # robot base in reference_frame
    joint_names: list[str] = field(default_factory=list)
    trajectory: TimedTrajectory | None = None
    cylinder_positions: np.ndarray | None = None
    cylinder_minimum_radius: float | None = None
    approved: bool = False
    skill_cell: list[int] | None = None
    refinement: dict | None = None
    extra: dict = field(default_factory=dict)   # any other entries, kept as written
    format: str = FORMAT

    @property
    def critical_orientations(self) -> int:
        return len(self.critical_indices)

    @property
    def cylinder(self):
        """The plan's GeneralizedCylinder re-encoded from the file (:func:`cylinder_of`)."""
        return cylinder_of(self)


# ------------------------------------------------------------------------------- making
def plan_record(plan, worksite, cell, start, extra: dict | None = None, robot=None,
                limits: JointLimits | None = None) -> PlanRecord:
    """The record of a gco.Plan: its joints and the tcp poses they reach (FK, for every
    method), the target cell, the scene, the status and validation result, the cylinder's
    aligned positions (``cylinder_positions``, so a preview draws the very cylinder) and, for a
    collision-free plan, the timed trajectory within `limits` (default: the robot
    description's, :func:`gco.timing.limits_of`). Keys of `extra` that name fields set them
    (``approved``, ``skill_cell``, ``refinement``); the others go to ``extra``."""
    from . import _core
    from .refine import describe_collision
    from .timing import limits_of, trajectory

    robot = robot or worksite.robot()
    joints = np.asarray(plan.joints, float)
    poses = (np.asarray(robot.forward_kinematics(joints), float).reshape(-1, 7) if len(joints)
             else np.empty((0, 7)))
    cyl = plan.cylinder
    rec = PlanRecord(
        scene=str(worksite.path), cell=(int(cell[0]), int(cell[1])), joints=joints, poses=poses,
        start=[float(v) for v in np.asarray(start, float)], method=plan.method.name,
        status=plan.status.name, start_case=plan.start_case.name,
        collision=describe_collision(plan), insertion=int(plan.insertion),
        critical_indices=[int(i) for i in plan.critical_indices], times=plan.times.as_dict(),
        frame=robot.tip_link, base_pose=[float(v) for v in np.asarray(robot.base_pose, float)],
        joint_names=list(robot.joint_names),
        cylinder_positions=np.asarray(cyl.positions, float),
        cylinder_minimum_radius=float(cyl.minimum_radius))
    if plan.status == _core.PlanStatus.Ok and len(joints) >= 2:
        rec.trajectory = trajectory(joints, limits or limits_of(worksite.urdf, robot))
    names = {f.name for f in dataclasses.fields(PlanRecord)}
    for k, v in (extra or {}).items():
        if k in names and k not in ("extra", "format"):
            setattr(rec, k, v)
        else:
            rec.extra[k] = v
    return rec


def cylinder_of(record: PlanRecord):
    """The GeneralizedCylinder of a plan record, re-encoded (in C++, deterministically) from
    the positions it was encoded from, with its minimum radius and the other encoding settings
    at their defaults (the only ones Python plans with); positions only, no orientations (what
    the preview draws). None for a record without them."""
    from . import _core

    if record.cylinder_positions is None:
        return None
    return _core.GeneralizedCylinder.encode(np.asarray(record.cylinder_positions, float),
                                            minimum_radius=float(record.cylinder_minimum_radius))


# ------------------------------------------------------------------------------- writing
def to_dict(record: PlanRecord) -> dict:
    """The record as plain data (arrays as numpy arrays), the file's top level."""
    out = {}
    for f in dataclasses.fields(PlanRecord):
        if f.name in ("extra", "trajectory"):
            continue
        v = getattr(record, f.name)
        out[f.name] = list(v) if f.name == "cell" else v
    tr = record.trajectory
    if tr is not None:
        out["trajectory"] = dict(time=tr.time, positions=tr.positions, velocities=tr.velocities,
                                 accelerations=tr.accelerations, limits=tr.limits.to_dict(),
                                 timing=tr.timing)
    for k, v in record.extra.items():
        out.setdefault(k, v)
    return out


def save_plan(path: str | Path, record: PlanRecord) -> Path:
    """Writes a plan record atomically: JSON for .json, NPZ for .npz."""
    from .atomic import json_text, write_bytes

    path = Path(path)
    ext = path.suffix.lower()
    rec = to_dict(record)
    if ext == ".json":
        data = json_text(rec, indent=1).encode()
    elif ext == ".npz":
        arrays = {k: np.asarray(rec.pop(k), float) for k in _ARRAYS if rec.get(k) is not None}
        tr = rec.get("trajectory")
        if tr is not None:
            tr = dict(tr)
            for k in _TRAJECTORY_ARRAYS:
                arrays[f"trajectory_{k}"] = np.asarray(tr.pop(k), float)
            rec["trajectory"] = tr
        buf = io.BytesIO()
        np.savez_compressed(buf, meta=np.array(json_text(rec, indent=0)), **arrays)
        data = buf.getvalue()
    else:
        raise ValueError(f"{path}: plan files end in .json or .npz")
    write_bytes(path, data)
    return path


# ------------------------------------------------------------------------------- reading
def load_plan(path: str | Path) -> PlanRecord:
    """Reads a plan file (JSON or NPZ). ValueError for a missing, foreign, older or malformed
    file (an older one: re-plan)."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"plan file not found: {path}")
    ext = path.suffix.lower()
    try:
        if ext == ".json":
            rec = json.loads(path.read_text())
        elif ext == ".npz":
            with np.load(path, allow_pickle=False) as z:
                rec = json.loads(str(z["meta"]))
                for k in _ARRAYS:
                    if k in z.files:
                        rec[k] = z[k]
                if isinstance(rec, dict) and isinstance(rec.get("trajectory"), dict):
                    for k in _TRAJECTORY_ARRAYS:
                        if f"trajectory_{k}" in z.files:
                            rec["trajectory"][k] = z[f"trajectory_{k}"]
        else:
            raise ValueError(f"{path}: plan files end in .json or .npz")
    except (OSError, KeyError, EOFError, json.JSONDecodeError, zipfile.BadZipFile) as exc:
        # A truncated NPZ is a BadZipFile or an EOFError.
        raise ValueError(f"{path}: not a readable plan file ({exc})") from None
    return from_dict(rec, str(path))


def _version(fmt: Any) -> int | None:
    if isinstance(fmt, str) and fmt.startswith(_PREFIX) and fmt[len(_PREFIX):].isdigit():
        return int(fmt[len(_PREFIX):])
    return None


def from_dict(rec: Any, where: str = "plan") -> PlanRecord:
    """A PlanRecord from a file's top level, every entry checked (ValueError names it)."""
    if not isinstance(rec, dict) or _version(rec.get("format")) is None:
        raise ValueError(f"{where}: not a gco plan file (format {FORMAT!r} expected)")
    version = _version(rec["format"])
    if version != FORMAT_VERSION:
        age = "an older" if version < FORMAT_VERSION else "a newer, unknown"
        raise ValueError(f"{where}: {age} plan format ({rec['format']}; this gco reads {FORMAT}): "
                         "re-plan it with `gco plan`")
    rec = dict(rec)
    q = _finite(rec.get("joints"), where, "joints")
    if q.ndim != 2 or len(q) < 2:
        raise ValueError(f"{where}: 'joints' must be a finite (N >= 2, dof) array")
    try:
        poses = np.asarray(rec.get("poses"), float)
    except (TypeError, ValueError):
        poses = np.empty(0)
    if poses.shape != (len(q), 7) or not np.all(np.isfinite(poses)):
        raise ValueError(f"{where}: 'poses' must be a finite ({len(q)}, 7) array, one tool pose "
                         "per row of 'joints'")
    cell = rec.get("cell")
    if not (isinstance(cell, (list, tuple, np.ndarray)) and len(cell) == 2
            and all(_is_int(v) for v in cell)):
        raise ValueError(f"{where}: 'cell' must be [row, col], got {cell!r}")
    if not isinstance(rec.get("scene"), str):
        raise ValueError(f"{where}: 'scene' must be the path of the plan's worksite")
    if not _is_int(rec.get("insertion", -1)) or not -1 <= int(rec.get("insertion", -1)) < len(q):
        raise ValueError(f"{where}: 'insertion' must be a waypoint index or -1")
    critical = rec.get("critical_indices", [])
    if not (isinstance(critical, (list, tuple, np.ndarray))
            and all(_is_int(i) and 0 <= int(i) < len(q) for i in critical)):
        raise ValueError(f"{where}: 'critical_indices' must be waypoint indices in [0, {len(q)})")
    for key in ("frame", "reference_frame"):
        if not isinstance(rec.get(key, ""), str):
            raise ValueError(f"{where}: {key!r} must be a link name")
    P, r = rec.get("cylinder_positions"), rec.get("cylinder_minimum_radius")
    if P is not None:
        try:
            P = np.asarray(P, float)
        except (TypeError, ValueError):
            P = np.empty(0)
        if P.ndim != 3 or P.shape[0] < 3 or P.shape[1] < 2 or P.shape[2] != 3 \
                or not np.all(np.isfinite(P)) or isinstance(r, bool) \
                or not isinstance(r, (int, float)) or not 0 < r < 1:
            raise ValueError(f"{where}: 'cylinder_positions' must be a finite (m >= 3, n >= 2, 3) "
                             "array with 'cylinder_minimum_radius' in (0, 1) m")
    tr = rec.get("trajectory")
    trajectory = None if tr is None else _trajectory(tr, q.shape[1], where)
    names = {f.name for f in dataclasses.fields(PlanRecord)} - {"extra", "trajectory"}
    known = {k: rec.pop(k) for k in list(rec) if k in names}
    known.update(joints=q, poses=poses, cell=tuple(int(v) for v in cell),
                 cylinder_positions=P, critical_indices=[int(i) for i in critical],
                 insertion=int(known.get("insertion", -1)), approved=bool(known.get("approved")))
    rec.pop("trajectory", None)
    return PlanRecord(**known, trajectory=trajectory, extra=rec)


def _trajectory(tr: Any, dof: int, where: str) -> TimedTrajectory:
    if not isinstance(tr, dict) or not isinstance(tr.get("limits"), dict):
        raise ValueError(f"{where}: 'trajectory' must hold time, positions, velocities, "
                         "accelerations and limits")
    t = _finite(tr.get("time"), where, "trajectory.time")
    n = len(t) if t.ndim == 1 else -1
    if n < 2 or t[0] != 0 or np.any(np.diff(t) < 0):
        raise ValueError(f"{where}: 'trajectory.time' must start at 0 and not decrease")
    arrays = {}
    for k in ("positions", "velocities", "accelerations"):
        a = _finite(tr.get(k), where, f"trajectory.{k}")
        if a.shape != (n, dof):
            raise ValueError(f"{where}: 'trajectory.{k}' must be a ({n}, {dof}) array")
        arrays[k] = a
    limits = JointLimits.from_dict(tr["limits"], dof, where)
    return TimedTrajectory(t, **arrays, limits=limits,
                           timing=str(tr.get("timing", "gco.timed_trajectory")))


def _finite(v: Any, where: str, key: str) -> np.ndarray:
    try:
        a = np.asarray(v, float)
    except (TypeError, ValueError):
        raise ValueError(f"{where}: {key!r} must be a finite array") from None
    if a.ndim == 0 or not np.all(np.isfinite(a)):
        raise ValueError(f"{where}: {key!r} must be a finite array")
    return a


def _is_int(v) -> bool:
    return not isinstance(v, bool) and isinstance(v, (int, float, np.integer, np.floating)) \
        and float(v).is_integer()
