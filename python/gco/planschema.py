"""The plan file's one schema, checked on every load: strict pydantic models.

Why pydantic (v2): its core is compiled (a 2,000-waypoint plan validates in about a millisecond
beside the file's parse), strict mode is a switch (a boolean is a boolean, an integer is not
3.0, no string becomes a number), and an error carries the location of the field, which is
what the one-line message names. The arrays are checked with numpy in one validator each
(shape, a numeric dtype, finite), the rest by the models' types and constraints.

What it checks beyond types, so that nothing unchecked reaches a controller:

- names written into programs (joints, links, the method) are identifiers or enum values;
- every text is one printable line of bounded length (no newline reaches a KRL comment);
- arrays have their shapes and are finite, quaternions unit length, indices in range;
- the trajectory's time starts at 0, strictly increases and stays within a ROS ``int32``
  second; its limits are finite and positive; its velocities and accelerations are those its
  positions and times give (the timing's own rule, gco.timed_trajectory) and within the limits.

What needs the robot (joint names and position limits of the URDF, limits no looser than the
URDF's) is :func:`gco.binding.check_against_robot`.
"""

from __future__ import annotations

from datetime import datetime
from typing import Annotated, Any, Literal, Optional

import numpy as np
from pydantic import (BaseModel, BeforeValidator, ConfigDict, Field, StringConstraints,
                      ValidationError, model_validator)

from .timing import SAME_WAYPOINT  # joint steps this short hold still: a stop between parts

FORMAT_VERSION = 3
FORMAT = f"gco-plan-{FORMAT_VERSION}"

#: the largest plan a file may hold (waypoints), and cylinder sections x demonstrations
MAX_WAYPOINTS = 200_000
MAX_CYLINDER_POINTS = 2_000_000
#: ROS's builtin_interfaces/Duration holds int32 seconds
MAX_TIME_S = float(2**31 - 1)
#: how far recorded rates may differ from what positions and times give (x the limit)
RATE_TOLERANCE = 1e-6
QUATERNION_TOLERANCE = 1e-6

METHODS = ("GC", "GCO", "GCT", "GCOT")
STATUSES = ("Ok", "IkFailed", "Collision")
START_CASES = ("InsideCylinder", "Coplanar", "Outside")

Identifier = Annotated[str, StringConstraints(pattern=r"^[A-Za-z_][A-Za-z0-9_]{0,63}$")]
#: one printable line (no control characters), bounded
Line = Annotated[str, StringConstraints(max_length=4096, pattern=r"^[^\x00-\x1f\x7f]*$")]
Sha256 = Annotated[str, StringConstraints(pattern=r"^[0-9a-f]{64}$")]
Index = Annotated[int, Field(ge=0, le=MAX_WAYPOINTS)]
CellIndex = Annotated[int, Field(ge=0, lt=10**6)]
Cell = Annotated[list[CellIndex], Field(min_length=2, max_length=2)]
Finite = Annotated[float, Field(allow_inf_nan=False)]


def _array(ndim: int, last: int | None = None, limit: int = MAX_WAYPOINTS * 7):
    """A validator: a finite float64 array of `ndim` dimensions (the last of size `last`)."""

    def check(v: Any) -> np.ndarray:
        if isinstance(v, (list, tuple)) and len(v) > limit:
            raise ValueError(f"more than {limit} rows")
        if isinstance(v, (str, bytes, bool, dict)) or v is None:
            raise ValueError("must be an array of numbers")
        try:
            a = np.asarray(v)
        except (ValueError, TypeError):
            raise ValueError("must be a rectangular array of numbers") from None
        if a.dtype.kind not in "iuf" or a.ndim != ndim or a.size > limit * 8:
            raise ValueError(f"must be a {ndim}-D array of numbers"
                             + (f" with {last} columns" if last else ""))
        if last is not None and a.shape[-1] != last:
            raise ValueError(f"must have {last} columns, got {a.shape[-1]}")
        a = np.ascontiguousarray(a, dtype=np.float64)
        if not np.all(np.isfinite(a)):
            raise ValueError("must be finite")
        return a

    return BeforeValidator(check)


def _indices(v: Any) -> np.ndarray:
    """A validator: waypoint indices, integers (not 3.0, not True) in [0, MAX_WAYPOINTS]."""
    if isinstance(v, (list, tuple)) and len(v) > MAX_WAYPOINTS:
        raise ValueError(f"more than {MAX_WAYPOINTS} indices")
    a = np.asarray(v) if isinstance(v, (list, tuple, np.ndarray)) else np.empty(0, object)
    if a.ndim != 1 or (a.size and a.dtype.kind not in "iu"):
        raise ValueError("must be a list of integer waypoint indices")
    a = a.astype(np.int64, copy=False)
    if a.size and (a.min() < 0 or a.max() > MAX_WAYPOINTS):
        raise ValueError(f"must be waypoint indices in [0, {MAX_WAYPOINTS}]")
    return a


Vector = Annotated[np.ndarray, _array(1)]
Indices = Annotated[np.ndarray, BeforeValidator(_indices)]
Matrix = Annotated[np.ndarray, _array(2)]
Pose7 = Annotated[np.ndarray, _array(1, 7)]
Poses = Annotated[np.ndarray, _array(2, 7)]
Points = Annotated[np.ndarray, _array(3, 3, MAX_CYLINDER_POINTS)]


class _Strict(BaseModel):
    model_config = ConfigDict(strict=True, extra="forbid", allow_inf_nan=False,
                              arbitrary_types_allowed=True)


def _unit_quaternions(q: np.ndarray, what: str) -> None:
    q = q.reshape(-1, 4)
    n2 = np.einsum("ij,ij->i", q, q)  # |q|^2 within (1 +- tol)^2
    if np.any(n2 > (1 + QUATERNION_TOLERANCE) ** 2) or np.any(n2 < (1 - QUATERNION_TOLERANCE) ** 2):
        raise ValueError(f"{what}: quaternions (x, y, z, w) must be unit length")


class Limits(_Strict):
    joint_names: list[Identifier]
    velocity: Vector
    acceleration: Vector
    velocity_scale: Annotated[float, Field(gt=0, le=1)] = 1.0
    source: Line = ""

    @model_validator(mode="after")
    def _positive(self):
        n = len(self.joint_names)
        if self.velocity.shape != (n,) or self.acceleration.shape != (n,):
            raise ValueError(f"velocity and acceleration need one value per joint ({n})")
        if not (np.all(self.velocity > 0) and np.all(self.acceleration > 0)):
            raise ValueError("velocity and acceleration limits must be positive")
        return self


#: the motion parts a trajectory may name (gco.cycle.MOTIONS)
PART_NAMES = ("move_to_start", "approach", "lift", "transfer_in", "skill", "retract",
              "transfer_out")


class Part(_Strict):
    """A motion part of the trajectory: samples first..last, timed from rest to rest."""

    name: Literal[PART_NAMES]  # type: ignore[valid-type]
    first: Index
    last: Index


class Trajectory(_Strict):
    time: Vector
    positions: Matrix
    velocities: Matrix
    accelerations: Matrix
    limits: Limits
    timing: Literal["gco.timed_trajectory", "toppra"] = "gco.timed_trajectory"
    #: the motion parts in order, covering every sample; between two the joints stop
    parts: Annotated[list[Part], Field(min_length=1, max_length=16)]

    @model_validator(mode="after")
    def _consistent(self):
        t, q = self.time, self.positions
        n, dof = q.shape
        if len(t) != n or n < 2:
            raise ValueError(f"time has {len(t)} samples for {n} positions (at least 2)")
        for k in ("velocities", "accelerations"):
            if getattr(self, k).shape != q.shape:
                raise ValueError(f"{k} must be a ({n}, {dof}) array like positions")
        if len(self.limits.joint_names) != dof:
            raise ValueError(f"limits name {len(self.limits.joint_names)} joints, positions "
                             f"have {dof}")
        if t[0] != 0 or not np.all(np.diff(t) > 0):
            raise ValueError("time must start at 0 and strictly increase")
        if t[-1] > MAX_TIME_S:
            raise ValueError(f"time ends at {t[-1]:g} s, past ROS's int32 seconds")
        if self.parts[0].first != 0 or self.parts[-1].last != n - 1 or any(
                b.first != a.last + 1 for a, b in zip(self.parts, self.parts[1:])) or any(
                p.last <= p.first for p in self.parts):
            raise ValueError(f"parts must cover samples 0 to {n - 1} in order, each part two "
                             "samples or more")
        for a, b in zip(self.parts, self.parts[1:]):
            j = a.last
            if np.abs(q[j + 1] - q[j]).max() > SAME_WAYPOINT or np.any(self.velocities[[j, j + 1]]):
                raise ValueError(f"between parts {a.name} and {b.name} the joints must stop "
                                 f"(samples {j} and {j + 1})")
        for part in self.parts:
            sl = slice(part.first, part.last + 1)
            why = rate_violation(t[sl] - t[part.first], q[sl], self.velocities[sl],
                                 self.accelerations[sl], self.limits)
            if why:
                raise ValueError(f"part {part.name}: {why}")
        return self


def rate_violation(t, q, vel, acc, limits) -> str:
    """Why recorded rates are not those of the timing (gco.timed_trajectory's rule: at rest at
    both ends; inside, the time-weighted mean of the two segments' velocities and their change
    over the half segments) or not within the limits, or "" (the C++ core's gco.check_rates)."""
    from . import _core

    s = limits.velocity_scale
    found = _core.check_rates(t, q, vel, acc, limits.velocity * s, limits.acceleration * s * s,
                              RATE_TOLERANCE)
    if found is None:
        return ""
    kind, k, j, got, want = found
    joint = limits.joint_names[j]
    if kind == "segment velocity":
        return (f"joint {joint} moves at {abs(got):.6g} rad/s between samples {k} and {k + 1}, "
                f"over its limit {want:.6g}")
    what = "velocities" if kind.startswith("velocity") else "accelerations"
    if kind.endswith("limit"):
        return f"{what}[{k}] of joint {joint} is {got:.6g}, over its limit {want:.6g}"
    return f"{what}[{k}] of joint {joint} is {got:.6g}; the positions and times give {want:.6g}"


class Cycle(_Strict):
    """The durations of a cycle's parts and stops (s) and their sum, the cycle time."""

    durations: dict[Identifier, Annotated[float, Field(ge=0, allow_inf_nan=False)]]
    cycle_s: Annotated[float, Field(gt=0, allow_inf_nan=False)]


class Binding(_Strict):
    """A file the plan was made from: its path when planned and the hash of its content."""

    path: Line
    sha256: Sha256


class Bindings(_Strict):
    scene: Binding
    urdf: Binding
    demonstrations: Optional[Binding] = None


def _iso_time(v: Any) -> Any:
    if isinstance(v, str):
        try:
            datetime.fromisoformat(v)
        except ValueError:
            raise ValueError(f"must be an ISO 8601 time, got {v[:40]!r}") from None
    return v


class Approval(_Strict):
    """A person's decision on the plan whose content hash it names."""

    decision: Literal["approved", "rejected"]
    plan_sha256: Sha256
    time: Annotated[Line, BeforeValidator(_iso_time)]
    note: Annotated[str, StringConstraints(max_length=1000, pattern=r"^[^\x00-\x1f\x7f]*$")] = ""


class PlanFile(_Strict):
    """The top level of a plan file (module docstring of gco.planfile)."""

    format: Literal[FORMAT]  # type: ignore[valid-type]
    scene: Line
    cell: Cell
    joints: Matrix
    poses: Poses
    start: Pose7
    method: Literal[METHODS]  # type: ignore[valid-type]
    status: Literal[STATUSES]  # type: ignore[valid-type]
    start_case: Literal[START_CASES]  # type: ignore[valid-type]
    collision: Line = ""
    insertion: Annotated[int, Field(ge=-1, le=MAX_WAYPOINTS)] = -1
    critical_indices: Indices = np.empty(0, np.int64)
    times: dict[Identifier, Annotated[float, Field(ge=0, allow_inf_nan=False)]] = {}
    frame: Identifier = "tcp"
    reference_frame: Identifier = "world"
    base_pose: Pose7
    joint_names: Annotated[list[Identifier], Field(min_length=1, max_length=64)]
    trajectory: Optional[Trajectory] = None
    cylinder_positions: Optional[Points] = None
    cylinder_minimum_radius: Optional[Annotated[float, Field(gt=0, lt=1)]] = None
    skill_cell: Optional[Cell] = None
    skill_choice: Optional[dict[str, Any]] = None
    refinement: Optional[dict[str, Any]] = None
    bindings: Bindings
    cycle: Optional[Cycle] = None
    approval: Optional[Approval] = None

    @model_validator(mode="after")
    def _shapes(self):
        n, dof = self.joints.shape
        if n < 2 or n > MAX_WAYPOINTS:
            raise ValueError(f"joints: {n} waypoints, expected 2 to {MAX_WAYPOINTS}")
        if len(self.joint_names) != dof or len(set(self.joint_names)) != dof:
            raise ValueError(f"joint_names: {dof} distinct names expected, one per column of "
                             "joints")
        if self.poses.shape != (n, 7):
            raise ValueError(f"poses: one tool pose per row of joints, ({n}, 7) expected")
        _unit_quaternions(self.poses[:, 3:], "poses")
        _unit_quaternions(self.start[3:], "start")
        _unit_quaternions(self.base_pose[3:], "base_pose")
        if not self.insertion < n or (self.critical_indices.size and
                                      self.critical_indices.max() >= n):
            raise ValueError(f"insertion and critical_indices must be waypoint indices < {n}")
        tr = self.trajectory
        if tr is not None:
            if tr.positions.shape[1] != dof or tr.limits.joint_names != self.joint_names:
                raise ValueError("trajectory: its joints must be the plan's joint_names")
            if self.status != "Ok":
                raise ValueError(f"trajectory: a plan with status {self.status} has nothing "
                                 "to send")
            names = [p.name for p in tr.parts]
            if self.cycle is None and names != ["skill"]:
                raise ValueError(f"trajectory.parts: {names} without a cycle")
            if self.cycle is not None:
                if abs(sum(self.cycle.durations.values()) - self.cycle.cycle_s) > 1e-6 or \
                        abs(tr.time[-1] - self.cycle.cycle_s) > 1e-6:
                    raise ValueError("cycle.cycle_s must be the sum of its durations and the "
                                     "trajectory's")
        elif self.cycle is not None:
            raise ValueError("cycle: a plan without a trajectory has no cycle")
        P, r = self.cylinder_positions, self.cylinder_minimum_radius
        if (P is None) != (r is None):
            raise ValueError("cylinder_positions and cylinder_minimum_radius go together")
        if P is not None and (P.shape[0] < 3 or P.shape[1] < 2):
            raise ValueError("cylinder_positions: (m >= 3, n >= 2, 3) expected")
        return self


def validate(data: Any, where: str, json_text: bytes | None = None) -> PlanFile:
    """The checked plan file; ValueError with one line naming the first wrong field.
    `json_text`: the file's JSON, parsed by pydantic itself (strict JSON, bounded nesting)."""
    try:
        with np.errstate(all="ignore"):  # an overflow is an inf, which the checks refuse
            if json_text is not None:
                return PlanFile.model_validate_json(json_text)
            return PlanFile.model_validate(data)
    except ValidationError as exc:
        raise ValueError(f"{where}: {one_line(exc)}") from None


def one_line(exc: ValidationError) -> str:
    """The first error of `exc` in one line: the field's dotted path and what is wrong; a file
    of another kind or version says so (and to re-plan)."""
    errors = exc.errors(include_url=False)
    # a field that is there but wrong says more than one that is missing
    e = min(errors, key=lambda e: (e["type"] == "missing", errors.index(e)))
    loc = ".".join(str(p) for p in e["loc"])
    if e["type"] == "json_invalid":
        return f"not a readable plan file ({e['msg']})"
    if e["type"] in ("model_type", "model_attributes_type") and not loc:
        return f"not a gco plan file ({FORMAT!r} JSON expected): {e['msg']}"
    if loc == "format":
        fmt = e.get("input")
        version = (fmt[len("gco-plan-"):] if isinstance(fmt, str) and fmt.startswith("gco-plan-")
                   else "")
        if not version.isdigit():
            return f"not a gco plan file (format {FORMAT!r} expected)"
        age = "an older" if int(version) < FORMAT_VERSION else "a newer, unknown"
        return (f"{age} plan format ({fmt}; this gco reads {FORMAT}): re-plan it with "
                "`gco plan`")
    msg = str(e["msg"]).removeprefix("Value error, ").replace("\n", " ")
    more = f" (and {exc.error_count() - 1} more)" if exc.error_count() > 1 else ""
    return f"{loc or 'the file'}: {msg}{more}"
