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

Ours against the optimum. :func:`trajectory` is what plan files hold and PyBullet executes:
constant joint velocity between waypoints, within the limits at every segment and waypoint.
:func:`toppra_duration` times the same waypoints with TOPP-RA (a cubic spline through them,
the same velocity and acceleration limits); ``bench/timing.py`` compares the two. Where both
time the same path (smooth paths, densely sampled) ours is within 0.2 % of TOPP-RA's optimum.
On planned paths they time two readings of the waypoints: ours the polyline, whose every
corner (the IK's uneven steps) must turn within the acceleration limits, TOPP-RA a cubic
spline that rounds those corners off; measured on GCOT plans ours takes 16-20 % longer.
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
    accelerations there (rad, rad/s, rad/s^2; N x dof), computed by gco.timed_trajectory."""

    time: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    limits: JointLimits
    timing: str = "gco.timed_trajectory"

    @property
    def duration(self) -> float:
        return float(self.time[-1])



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


def trajectory(q: np.ndarray, limits: JointLimits, velocity_scale: float | None = None) -> TimedTrajectory:
    """The timed trajectory of joint path `q` within `limits` (gco.timed_trajectory, C++)."""
    from . import _core

    scale = limits.velocity_scale if velocity_scale is None else float(velocity_scale)
    tr = _core.timed_trajectory(np.asarray(q, float), limits.velocity, limits.acceleration, scale)
    used = JointLimits(list(limits.joint_names), np.asarray(limits.velocity, float).copy(),
                       np.asarray(limits.acceleration, float).copy(), scale, limits.source)
    c = np.ascontiguousarray  # Eigen's column-major matrices, as rows
    return TimedTrajectory(c(tr.time), c(tr.positions), c(tr.velocities), c(tr.accelerations), used)


def toppra_duration(q: np.ndarray, limits: JointLimits, max_err: float = 1e-4) -> float:
    """Duration (s) of TOPP-RA's time-optimal parameterization of the path through the
    waypoints `q`: a cubic spline in joint-space arc length (repeated waypoints dropped), the
    joints' velocity and acceleration limits x velocity_scale, at rest at both ends, on the grid
    TOPP-RA proposes for an interpolation error of `max_err`."""
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint
    from toppra.interpolator import propose_gridpoints

    q = np.asarray(q, float)
    step = np.linalg.norm(np.diff(q, axis=0), axis=1)
    q = q[np.concatenate([[True], step > 1e-12])]
    ss = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))])
    path = ta.SplineInterpolator(ss, q)
    s = limits.velocity_scale
    vel = np.asarray(limits.velocity, float) * s
    acc = np.asarray(limits.acceleration, float) * s * s
    pc_vel = constraint.JointVelocityConstraint(np.column_stack([-vel, vel]))
    pc_acc = constraint.JointAccelerationConstraint(np.column_stack([-acc, acc]))
    grid = propose_gridpoints(path, max_err_threshold=max_err, max_iteration=100,
                              max_seg_length=0.05)
    instance = algo.TOPPRA([pc_vel, pc_acc], path, gridpoints=grid,
                           parametrizer="ParametrizeConstAccel")
    jnt = instance.compute_trajectory(0, 0)
    if jnt is None:
        raise RuntimeError("TOPP-RA found no feasible parameterization")
    return float(jnt.duration)
