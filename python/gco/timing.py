"""Timing a joint path for execution: the limits from the robot description, our C++ timing
(gco.timed_trajectory), and TOPP-RA as the time-optimal reference.

Limits. Velocity limits are the URDF's ``<limit velocity>``. The URDF specification has no
acceleration limits and the manufacturer publishes none, so they are declared in a ``<gco>``
extension element of the same URDF (urdfdom and PyBullet skip elements they do not know; one
file describes the whole robot and cannot drift from a sidecar)::

    <gco>
      <limits joint="joint_a1" acceleration="5.445"/>   <!-- rad/s^2 -->
    </gco>

(written by tools/make_kuka_urdf.py). A joint without one is an error, not a silent default.

Ours against the optimum. :func:`trajectory` is what plan files hold, PyBullet executes
and the exporters write: constant joint velocity between waypoints, within the limits at every
segment and waypoint, as the samples alone show them (:func:`sampled_rates`,
:func:`limit_violation`). :func:`toppra_duration` times the same waypoints with TOPP-RA (a cubic
spline through them, the same velocity and acceleration limits); ``bench/timing.py`` compares
the two: ours is within 0.1 % on smooth paths and within 7 % on GCOT plans (median 3 %).
TOPP-RA's solution sampled at the waypoints (:func:`toppra_trajectory`) is not a substitute:
its spline rounds corners the polyline through the samples must turn, so the samples'
accelerations exceed the limits (by up to about 30 % on GCOT plans), and slowed to within them
(:func:`slowdown`) it is longer than ours on most plans.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np



@dataclass
class JointLimits:
    """The limits a trajectory was timed with, per joint, in the URDF's joint order."""

    joint_names: list[str]
    velocity: np.ndarray          # rad/s (the URDF's <limit velocity>)
    acceleration: np.ndarray      # rad/s^2 (the robot description's <gco><limits>)
    velocity_scale: float = 1.0   # the fraction of both the timing used (accelerations x s^2)
    source: str = ""              # where they were declared (the URDF path)

    def to_dict(self) -> dict:
        return dict(joint_names=list(self.joint_names), velocity=np.asarray(self.velocity).tolist(),
                    acceleration=np.asarray(self.acceleration).tolist(),
                    velocity_scale=float(self.velocity_scale), source=self.source)

    @classmethod
    def from_dict(cls, d: dict, dof: int, where: str) -> "JointLimits":
        try:
            names = [str(n) for n in d["joint_names"]]
            vel = np.asarray(d["velocity"], float)
            acc = np.asarray(d["acceleration"], float)
            scale = float(d.get("velocity_scale", 1.0))
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"{where}: 'trajectory.limits' is malformed ({exc})") from None
        if len(names) != dof or vel.shape != (dof,) or acc.shape != (dof,) \
                or not (np.all(vel > 0) and np.all(acc > 0)) or not 0 < scale <= 1:
            raise ValueError(f"{where}: 'trajectory.limits' must name {dof} joints with positive "
                             "velocity and acceleration limits and a velocity_scale in (0, 1]")
        return cls(names, vel, acc, scale, str(d.get("source", "")))


@dataclass
class TimedTrajectory:
    """What a controller is sent: a time per waypoint and the joints' positions, velocities and
    accelerations there (rad, rad/s, rad/s^2; N x dof), computed by gco.timed_trajectory
    (``timing``; ``toppra`` for :func:`toppra_trajectory`, the comparison)."""

    time: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    limits: JointLimits
    timing: str = "gco.timed_trajectory"
    #: the motion parts, [{name, first, last}] over the samples, timed from rest to rest; the
    #: joints stop between two (gco.cycle); None: one part, the skill
    parts: list | None = None

    @property
    def duration(self) -> float:
        return float(self.time[-1])

    @property
    def part_list(self) -> list[dict]:
        return self.parts or [dict(name="skill", first=0, last=len(self.time) - 1)]



def limits_of(urdf: str | Path, robot) -> JointLimits:
    """The velocity (URDF) and acceleration (``<gco><limits>``) limits of `robot`'s joints."""
    urdf = Path(urdf)
    try:
        root = ET.parse(urdf).getroot()
    except (OSError, ET.ParseError) as exc:
        raise ValueError(f"{urdf}: cannot read the robot description ({exc})") from None
    declared = {}
    for el in root.findall("./gco/limits"):
        try:
            declared[el.get("joint")] = float(el.get("acceleration"))
        except (TypeError, ValueError):
            raise ValueError(f"{urdf}: <gco><limits joint=... acceleration=...> needs a number, "
                             f"got {el.attrib}") from None
    names = list(robot.joint_names)
    missing = [n for n in names if n not in declared]
    if missing:
        raise ValueError(f"{urdf}: no acceleration limit declared for {', '.join(missing)} "
                         "(<gco><limits joint=\"...\" acceleration=\"rad/s^2\"/></gco>)")
    acc = np.array([declared[n] for n in names])
    vel = np.asarray(robot.velocity_limits, float)
    if not (np.all(np.isfinite(acc)) and np.all(acc > 0)):
        raise ValueError(f"{urdf}: acceleration limits must be positive, got {acc.tolist()}")
    if not (np.all(np.isfinite(vel)) and np.all(vel > 0)):
        raise ValueError(f"{urdf}: every joint needs a positive <limit velocity>, got {vel.tolist()}")
    return JointLimits(names, vel, acc, 1.0, str(urdf))


#: joint steps at most this long (rad, every joint) are one waypoint to a controller
SAME_WAYPOINT = 1e-9


def distinct(q: np.ndarray) -> np.ndarray:
    """The rows of joint path `q` that move from the one before (any joint by more than
    SAME_WAYPOINT): a controller needs strictly increasing times, and a repeated waypoint would
    be timed in no time."""
    keep = np.concatenate([[True], np.abs(np.diff(q, axis=0)).max(axis=1) > SAME_WAYPOINT])
    if not keep[-1]:  # end exactly where the path ends
        keep[np.flatnonzero(keep)[-1]] = False
        keep[-1] = True
    return q[keep] if keep.sum() >= 2 else q[[0, -1]]


def trajectory(q: np.ndarray, limits: JointLimits, velocity_scale: float | None = None) -> TimedTrajectory:
    """The timed trajectory of joint path `q` within `limits` (gco.timed_trajectory, C++)."""
    from . import _core

    scale = limits.velocity_scale if velocity_scale is None else float(velocity_scale)
    tr = _core.timed_trajectory(np.asarray(q, float), limits.velocity, limits.acceleration, scale)
    used = JointLimits(list(limits.joint_names), np.asarray(limits.velocity, float).copy(),
                       np.asarray(limits.acceleration, float).copy(), scale, limits.source)
    c = np.ascontiguousarray  # Eigen's column-major matrices, as rows
    return TimedTrajectory(c(tr.time), c(tr.positions), c(tr.velocities), c(tr.accelerations), used)


def _toppra(q: np.ndarray, limits: JointLimits, scale: float, max_err: float, at_waypoints: bool):
    """TOPP-RA's problem for the waypoints `q`: a cubic spline in joint-space arc length
    (repeated waypoints dropped), the joints' velocity and acceleration limits x scale (x
    scale^2), on the grid TOPP-RA proposes for an interpolation error of `max_err` (plus the
    waypoints themselves if `at_waypoints`). Returns (instance, path, grid, keep, ss)."""
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint
    from toppra.interpolator import propose_gridpoints

    step = np.linalg.norm(np.diff(q, axis=0), axis=1)
    keep = np.concatenate([[True], step > 1e-12])
    ss = np.concatenate([[0.0], np.cumsum(step[keep[1:]])])
    if len(ss) < 2:
        raise ValueError("the path has no length")
    path = ta.SplineInterpolator(ss, q[keep])
    vel = np.asarray(limits.velocity, float) * scale
    acc = np.asarray(limits.acceleration, float) * scale * scale
    pc_vel = constraint.JointVelocityConstraint(np.column_stack([-vel, vel]))
    pc_acc = constraint.JointAccelerationConstraint(np.column_stack([-acc, acc]))
    grid = propose_gridpoints(path, max_err_threshold=max_err, max_iteration=100,
                              max_seg_length=0.05)
    if at_waypoints:  # the limits are enforced at grid points: make every waypoint one
        grid = np.asarray(grid, float)
        k = np.clip(np.searchsorted(ss, grid), 1, len(ss) - 1)
        near = np.minimum(np.abs(grid - ss[k - 1]), np.abs(grid - ss[k])) < 1e-9
        grid = np.union1d(grid[~near], ss)
    instance = algo.TOPPRA([pc_vel, pc_acc], path, gridpoints=grid,
                           parametrizer="ParametrizeConstAccel")
    return instance, path, grid, keep, ss


def toppra_duration(q: np.ndarray, limits: JointLimits, max_err: float = 1e-4) -> float:
    """Duration (s) of TOPP-RA's time-optimal parameterization of the path through the
    waypoints `q` (:func:`_toppra`, on its own grid), at rest at both ends."""
    instance = _toppra(np.asarray(q, float), limits, limits.velocity_scale, max_err, False)[0]
    jnt = instance.compute_trajectory(0, 0)
    if jnt is None:
        raise RuntimeError("TOPP-RA found no feasible parameterization")
    return float(jnt.duration)


def toppra_trajectory(q: np.ndarray, limits: JointLimits, velocity_scale: float | None = None,
                      max_err: float = 1e-4) -> TimedTrajectory:
    """TOPP-RA's time-optimal timing of the path through `q`, sampled at the waypoints (what a
    plan file would hold if it carried TOPP-RA's timing): the positions are `q` itself; the
    time, velocity and acceleration at each waypoint are those of TOPP-RA's solution there
    (every waypoint a grid point, where TOPP-RA enforces the limits; the time from the path
    velocity, constant path acceleration between grid points; the path acceleration TOPP-RA
    chose from the waypoint on). A repeated waypoint shares its predecessor's sample.
    RuntimeError if TOPP-RA finds no parameterization. Within the limits at the waypoints, but
    not necessarily between the samples (:func:`limit_violation`)."""
    q = np.asarray(q, float)
    scale = limits.velocity_scale if velocity_scale is None else float(velocity_scale)
    instance, path, grid, keep, ss = _toppra(q, limits, scale, max_err, True)
    sdd, sd, _ = instance.compute_parameterization(0, 0)
    if sd is None or not np.all(np.isfinite(sd)):
        raise RuntimeError(f"TOPP-RA found no feasible parameterization "
                           f"({instance.problem_data.return_code})")
    x, ds = sd ** 2, np.diff(grid)
    with np.errstate(divide="ignore"):
        t = np.concatenate([[0.0], np.cumsum(2 * ds / (sd[:-1] + sd[1:]))])
    if not np.all(np.isfinite(t)):
        raise RuntimeError("TOPP-RA's solution stops inside the path")
    i = np.searchsorted(grid, ss)                 # the waypoints' grid points (exact members)
    uw = sdd[np.minimum(i, len(sdd) - 1)]         # the path acceleration from each waypoint on
    d1, d2 = path(ss, 1), path(ss, 2)
    j = np.cumsum(keep) - 1                       # each waypoint's kept waypoint
    used = JointLimits(list(limits.joint_names), np.asarray(limits.velocity, float).copy(),
                       np.asarray(limits.acceleration, float).copy(), scale, limits.source)
    return TimedTrajectory(t[i][j], q.copy(), (d1 * sd[i, None])[j],
                           (d2 * x[i, None] + d1 * uw[:, None])[j], used, timing="toppra")


# ------------------------------------------------------------------ checking a timing
#: relative tolerance of :func:`limit_violation`: rounding (our timing keeps 1e-9 to its
#: limits, TOPP-RA's solver works to about 1e-9); what is beyond it is a violation
LIMIT_TOLERANCE = 1e-6


def sampled_rates(time: np.ndarray, positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """What the samples alone say (a controller that interpolates them, PyBullet's playback):
    each segment's constant velocity (dq / dt, (N-1) x dof) and at each waypoint the change
    between the velocities of the segments beside it over half their durations, starting and
    ending at rest (N x dof). Repeated samples (a zero-length step in no time) count once: the
    segment is skipped, the second sample gets the first one's acceleration. ValueError for a
    step in no time."""
    t, q = np.asarray(time, float), np.asarray(positions, float)
    n, dof = q.shape
    dt, dq = np.diff(t), np.diff(q, axis=0)
    if np.any(dq[dt <= 0] != 0):
        raise ValueError("the samples move in no time")
    moving = dt > 0
    vel = np.zeros((n - 1, dof))
    vel[moving] = dq[moving] / dt[moving, None]
    first = np.concatenate([[True], moving])      # the first sample at its time
    v = np.vstack([np.zeros(dof), vel[moving], np.zeros(dof)])   # at rest before and after
    h = np.concatenate([[0.0], dt[moving], [0.0]])
    span = 0.5 * (h[:-1] + h[1:])
    acc = (v[1:] - v[:-1]) / np.where(span > 0, span, np.inf)[:, None]
    return vel, acc[np.cumsum(first) - 1]


def limit_ratios(tr: TimedTrajectory) -> dict[str, np.ndarray]:
    """|rate| / limit (x velocity_scale, x velocity_scale^2), per waypoint or segment and joint:
    the recorded ``velocities`` and ``accelerations``, and the :func:`sampled_rates`
    (``sampled velocities``, ``sampled accelerations``)."""
    s = tr.limits.velocity_scale
    vel = np.asarray(tr.limits.velocity, float) * s
    acc = np.asarray(tr.limits.acceleration, float) * s * s
    seg, fd = sampled_rates(tr.time, tr.positions)
    return {"velocities": np.abs(tr.velocities) / vel, "accelerations": np.abs(tr.accelerations) / acc,
            "sampled velocities": np.abs(seg) / vel, "sampled accelerations": np.abs(fd) / acc}


def limit_violation(tr: TimedTrajectory, tolerance: float = LIMIT_TOLERANCE) -> str:
    """Why `tr` is not within its limits x (1 + tolerance), everywhere :func:`limit_ratios`
    looks, or "" if it is."""
    t = np.asarray(tr.time, float)
    if not (np.all(np.isfinite(t)) and t[0] == 0 and np.all(np.diff(t) >= 0)):
        return "its times do not start at 0 and increase"
    try:
        ratios = limit_ratios(tr)
    except ValueError as exc:
        return str(exc)
    for what, r in ratios.items():
        if r.size and not (np.all(np.isfinite(r)) and r.max() <= 1 + tolerance):
            k, j = np.unravel_index(np.argmax(np.where(np.isfinite(r), r, np.inf)), r.shape)
            return (f"{what}: joint {tr.limits.joint_names[j]} at {r[k, j]:.6g} x its limit "
                    f"({'segment' if what == 'sampled velocities' else 'waypoint'} {k})")
    return ""


def slowdown(tr: TimedTrajectory) -> float:
    """The least factor c >= 1 by which `tr`'s times must be stretched (velocities / c,
    accelerations / c^2) for it to be within its limits everywhere :func:`limit_ratios`
    looks."""
    c = 1.0
    for what, r in limit_ratios(tr).items():
        if r.size:
            worst = float(r.max())
            c = max(c, worst if "velocities" in what else np.sqrt(worst))
    return c
