"""Plan files: the typed plan record (:class:`PlanRecord`), its reader and its writer.

A plan file is what leaves the planner: the joint path, the tool poses it reaches, the timed
trajectory a controller is sent, the validation result, what it was planned from and the
approval. JSON (``.json``, nested lists) or NPZ (``.npz``, arrays plus the rest as JSON text),
both written atomically. Every load checks the file against one schema
(:mod:`gco.planschema`); a violation is a ValueError naming the field (the CLI exits 2).

Format versions (``format``: ``gco-plan-<version>``); every change of the format bumps it:

- 1: joints, tool poses (the planner's IK targets), cylinder, status, approval.
- 2: ``poses`` are the forward kinematics of ``joints`` for every method; ``frame`` names the
  link they are the pose of (``tcp``) and ``reference_frame`` the frame they are in (``world``,
  with the robot's ``base_pose`` in it); ``joint_names`` as in the URDF; ``trajectory`` holds
  ``time`` (s from the start), ``positions``, ``velocities``, ``accelerations`` (rad, per joint)
  and the ``limits`` it was timed with (absent for a plan that is not collision free).
- 3 (:data:`FORMAT_VERSION`): ``bindings`` holds the path and content hash of the scene, the
  URDF and the demonstrations the plan was made from (:mod:`gco.binding`; execute and export
  refuse a plan whose scene or URDF differs); ``approval`` replaces the boolean ``approved``:
  ``{decision: approved | rejected, plan_sha256, time, note}``, a person's decision on the plan
  whose content hash it names, so a plan changed after approval is no longer approved; the
  trajectory's time strictly increases; unknown keys are an error.

A reader rejects an older or unknown version with a message that says to re-plan.
"""

from __future__ import annotations

import dataclasses
import io
import json
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from .planschema import FORMAT, FORMAT_VERSION, validate
from .timing import JointLimits, TimedTrajectory, distinct

#: the link whose poses a plan file holds, and the frame they are expressed in
TIP_FRAME = "tcp"
REFERENCE_FRAME = "world"
#: top-level arrays (NPZ arrays; nested lists in JSON) and the trajectory's
_ARRAYS = ("joints", "poses", "cylinder_positions")
_TRAJECTORY_ARRAYS = ("time", "positions", "velocities", "accelerations")
#: the largest plan file read (bytes, and decompressed NPZ members)
MAX_FILE_BYTES = 512 * 2**20


def _npz_members() -> dict:
    """What a plan NPZ's members may be (gco.files.Member); the schema checks the rest."""
    from .files import Member
    from .planschema import MAX_CYLINDER_POINTS, MAX_WAYPOINTS

    rows = {"joints": (2, None), "poses": (2, (7,)), "trajectory_time": (1, ()),
            **{f"trajectory_{k}": (2, None) for k in ("positions", "velocities", "accelerations")}}
    out = {k: Member("iuf", nd, tr, MAX_WAYPOINTS) for k, (nd, tr) in rows.items()}
    out["cylinder_positions"] = Member("iuf", 3, None, MAX_CYLINDER_POINTS)
    out["meta"] = Member("U", 0, (), 1, MAX_FILE_BYTES // 4)
    return out


_NPZ_MEMBERS = _npz_members()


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
    skill_cell: list[int] | None = None
    skill_choice: dict | None = None
    refinement: dict | None = None
    bindings: dict = field(default_factory=dict)
    cycle: dict | None = None                  # {durations, cycle_s} (gco.cycle)
    approval: dict | None = None               # see approve()
    format: str = FORMAT

    @property
    def critical_orientations(self) -> int:
        return len(self.critical_indices)

    @property
    def cylinder(self):
        """The plan's GeneralizedCylinder re-encoded from the file (:func:`cylinder_of`)."""
        return cylinder_of(self)

    @property
    def approved(self) -> bool:
        """True if a person approved this very content (the approval's hash is the plan's)."""
        return approval_state(self) == "approved"


def plan_sha256(record: PlanRecord) -> str:
    """The content hash of a plan: everything in its file but the approval."""
    from .binding import content_sha256

    d = to_dict(record)
    d.pop("approval", None)
    return content_sha256(d)


def approve(record: PlanRecord, decision: str, note: str = "", when: datetime | None = None) -> None:
    """Records a person's `decision` ("approved" or "rejected") on the record's current content,
    with the time (UTC) and an optional one-line `note`."""
    if decision not in ("approved", "rejected"):
        raise ValueError(f"a decision is approved or rejected, got {decision!r}")
    if decision == "approved" and (record.status != "Ok" or record.trajectory is None):
        raise ValueError(f"a plan with status {record.status} cannot be approved: nothing "
                         "collision free to send; refine it (`gco plan --refine`)")
    when = when or datetime.now(timezone.utc)
    record.approval = dict(decision=decision, plan_sha256=plan_sha256(record),
                           time=when.isoformat(timespec="seconds"), note=str(note))


def approval_state(record: PlanRecord) -> str:
    """approved, rejected, none, or changed (approved, then the plan changed)."""
    a = record.approval
    if not a:
        return "none"
    if a["decision"] == "rejected":
        return "rejected"
    return "approved" if a["plan_sha256"] == plan_sha256(record) else "changed"


def not_approved(record: PlanRecord, path) -> str:
    """Why `record` may not be executed or exported, and the step that works."""
    state = approval_state(record)
    if record.status != "Ok":
        return (f"{path} is a plan with status {record.status}, which cannot be approved: "
                "re-plan it with `gco plan --refine`")
    why = {"none": "was not approved", "rejected": "was rejected",
           "changed": "changed after it was approved"}[state]
    return f"{path} {why}: approve it with `gco plan --approve yes`, or pass --force"


# ------------------------------------------------------------------------------- making
def plan_record(plan, worksite, cell, start, extra: dict | None = None, robot=None,
                limits: JointLimits | None = None, demonstrations=None,
                demonstrations_path: str | Path = "", cycle=None) -> PlanRecord:
    """The record of a gco.Plan: its joints and the tcp poses they reach (FK, for every
    method), the target cell, the scene, the status and validation result, the cylinder's
    aligned positions (``cylinder_positions``, so a preview draws the very cylinder), what it
    was made from (``bindings``: the scene, its URDF and `demonstrations`, {cell: [Demonstration]}
    read from `demonstrations_path`) and, for a collision-free plan, the timed trajectory within
    `limits` (default: the robot description's, :func:`gco.timing.limits_of`): of the skill
    alone, or with `cycle` (gco.cycle.CyclePlan around this plan's joints) of the whole cycle,
    its parts' durations in ``cycle``. `extra` sets
    fields: ``skill_cell``, ``skill_choice``, ``refinement``, and ``approved`` (True or False: a
    decision recorded with :func:`approve`)."""
    from . import _core
    from .binding import bindings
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
        cylinder_minimum_radius=float(cyl.minimum_radius),
        bindings=bindings(worksite, demonstrations, demonstrations_path))
    if plan.status == _core.PlanStatus.Ok and len(joints) >= 2:
        limits = limits or limits_of(worksite.urdf, robot)
        if cycle is None:
            rec.trajectory = trajectory(distinct(joints), limits)
        else:
            from .cycle import cycle_trajectory

            rec.trajectory, durations = cycle_trajectory(cycle, limits)
            rec.cycle = dict(durations=durations, cycle_s=float(rec.trajectory.duration))
    extra = dict(extra or {})
    decision = extra.pop("approved", None)
    for k, v in extra.items():
        if k not in ("skill_cell", "skill_choice", "refinement"):
            raise ValueError(f"plan_record: unknown entry {k!r}")
        setattr(rec, k, v)
    if decision is not None and rec.status == "Ok":  # only a plan with a trajectory is decided on
        approve(rec, "approved" if decision else "rejected")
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
        if f.name == "trajectory":
            continue
        v = getattr(record, f.name)
        out[f.name] = list(v) if f.name == "cell" else v
    tr = record.trajectory
    if tr is not None:
        out["trajectory"] = dict(time=tr.time, positions=tr.positions, velocities=tr.velocities,
                                 accelerations=tr.accelerations, limits=tr.limits.to_dict(),
                                 timing=tr.timing, parts=[dict(p) for p in tr.part_list])
    return {k: v for k, v in out.items() if v is not None}


def save_plan(path: str | Path, record: PlanRecord) -> Path:
    """Writes a plan record atomically: JSON for .json, NPZ for .npz. What is written must
    load: the record is checked against the schema first (ValueError names the field)."""
    from .atomic import json_text, write_bytes

    path = Path(path)
    ext = path.suffix.lower()
    if ext not in (".json", ".npz"):
        raise ValueError(f"{path}: plan files end in .json or .npz")
    rec = to_dict(record)
    validate(rec, str(path))
    if ext == ".json":
        data = json_text(rec, indent=1).encode()
    else:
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
    write_bytes(path, data)
    return path


# ------------------------------------------------------------------------------- reading
def load_plan(path: str | Path) -> PlanRecord:
    """Reads a plan file (JSON or NPZ) and checks it against the schema (gco.planschema).
    ValueError with one line for a missing, foreign, older, oversized or malformed file (an
    older one: re-plan)."""
    from .files import read_npz

    path = Path(path)
    where = str(path)
    if not path.is_file():
        raise ValueError(f"plan file not found: {path}")
    ext = path.suffix.lower()
    if ext not in (".json", ".npz"):
        raise ValueError(f"{path}: plan files end in .json or .npz")
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise ValueError(f"{path}: {size} bytes, more than a plan file holds "
                             f"({MAX_FILE_BYTES})")
        if ext == ".json":
            return _record(validate(None, where, json_text=path.read_bytes()))
    except OSError as exc:
        raise ValueError(f"{path}: cannot read ({exc.strerror or exc})") from None
    z = read_npz(path, _NPZ_MEMBERS, ("meta",), MAX_FILE_BYTES, "plan file")
    try:
        rec = json.loads(str(z["meta"]))
    except (json.JSONDecodeError, RecursionError) as exc:
        raise ValueError(f"{path}: 'meta' is not JSON ({type(exc).__name__})") from None
    if not isinstance(rec, dict):
        raise ValueError(f"{path}: not a gco plan file (format {FORMAT!r} expected)")
    for k in _ARRAYS:
        if k in z:
            rec[k] = z[k]
    if isinstance(rec.get("trajectory"), dict):
        for k in _TRAJECTORY_ARRAYS:
            if f"trajectory_{k}" in z:
                rec["trajectory"][k] = z[f"trajectory_{k}"]
    return from_dict(rec, where)


def from_dict(rec, where: str = "plan") -> PlanRecord:
    """A PlanRecord from a file's top level, checked against the schema (ValueError names the
    field)."""
    return _record(validate(rec, where))


def _record(m) -> PlanRecord:
    """The record of a validated schema model (gco.planschema.PlanFile)."""
    tr = None
    if m.trajectory is not None:
        t, lim = m.trajectory, m.trajectory.limits
        tr = TimedTrajectory(t.time, t.positions, t.velocities, t.accelerations,
                             JointLimits(list(lim.joint_names), lim.velocity, lim.acceleration,
                                         lim.velocity_scale, lim.source), timing=t.timing,
                             parts=[p.model_dump() for p in t.parts])
    return PlanRecord(
        scene=m.scene, cell=(m.cell[0], m.cell[1]), joints=m.joints, poses=m.poses,
        start=m.start.tolist(), method=m.method, status=m.status, start_case=m.start_case,
        collision=m.collision, insertion=m.insertion, critical_indices=m.critical_indices.tolist(),
        times=dict(m.times), frame=m.frame, reference_frame=m.reference_frame,
        base_pose=m.base_pose.tolist(), joint_names=list(m.joint_names), trajectory=tr,
        cylinder_positions=m.cylinder_positions,
        cylinder_minimum_radius=m.cylinder_minimum_radius, skill_cell=m.skill_cell,
        skill_choice=m.skill_choice, refinement=m.refinement,
        bindings=m.bindings.model_dump(exclude_none=True),
        cycle=None if m.cycle is None else m.cycle.model_dump(),
        approval=None if m.approval is None else m.approval.model_dump(), format=m.format)


def checked_plan(path, scene=None, force: bool = False):
    """Opens plan file `path` to execute or export it: (record, worksite, robot, limits).

    Checked on every call, whatever `force` says: the schema (load_plan) and the
    fit to the robot (gco.binding.check_against_robot). Checked unless `force`: the approval
    (approval_state) and the binding to the scene and URDF it was planned on
    (`scene`, default the plan's own). ValueError, one line, for each refusal."""
    from .binding import check_against_robot, check_binding
    from .timing import limits_of
    from .worksite import load_worksite

    record = load_plan(path)
    worksite = load_worksite(scene if scene is not None else record.bindings["scene"]["path"])
    robot = worksite.robot()
    limits = limits_of(worksite.urdf, robot)
    check_against_robot(record, robot, limits)
    if not force:
        if not record.approved:
            raise ValueError(not_approved(record, path))
        check_binding(record, worksite)
    return record, worksite, robot, limits
