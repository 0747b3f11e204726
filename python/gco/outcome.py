"""The outcome of an execution (the paper's Table 1 classes), as a pure function.

:func:`classify_outcome` decides the class from what an execution recorded, the contacts with
the static bodies and the settled tile pose, and nothing else: :meth:`gco.sim.World.execute`
plays the path in PyBullet and hands its record here, and tests can call it without PyBullet.

- ``ik_failed``: the joint path has waypoints whose IK did not converge (nothing is executed).
- ``unable_to_pass``: the tile first touched the grid from below (its centre under the grid
  plane) tilted less than ``level_tilt`` (default 30 degrees): oriented so that it cannot fit
  the opening (the shallowest tilt that passes this grid, with the best twist, is 22-25
  degrees), pressed against the tees (the paper's GC failures: position-only IK leaves the
  tile at 16-26 degrees on the bundled demonstrations, all 12 fail this way).
- ``hit_robot``: the tile inside the robot that carries it (any link but the tool that holds
  it) or the robot inside itself (non-adjacent links), deeper than the contact tolerance, at
  any moment: such a motion is physically impossible, so it outranks every other class.
- ``collided``: any other contact of the tile or a robot link with a tee, the slab or an
  obstacle (the first one is reported with its waypoint).
- ``exceeded_threshold``: no collision, but the settled tile's volumetric difference to the
  seated target is above the threshold (value reported).
- ``success``: no collision and volumetric difference <= threshold.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from ._pose import quat_angle
from .worksite import is_grid

SUCCESS = "success"
COLLIDED = "collided"
UNABLE_TO_PASS = "unable_to_pass"
EXCEEDED_THRESHOLD = "exceeded_threshold"
IK_FAILED = "ik_failed"
HIT_ROBOT = "hit_robot"
OUTCOMES = (SUCCESS, COLLIDED, UNABLE_TO_PASS, EXCEEDED_THRESHOLD, IK_FAILED, HIT_ROBOT)

#: The tilt (rad) under which a first grid contact from below is ``unable_to_pass``.
LEVEL_TILT = math.radians(30.0)


@dataclass
class Contact:
    time: float
    waypoint: int
    body: str            # what was hit: a static body (tee, slab, obstacle) or a robot link
    part: str            # "tile" or the robot link name
    depth: float         # penetration depth, m (positive)
    tile_pose: np.ndarray | None = None  # the tile's pose (7,) when the contact was seen
    kind: str = "obstacle"  # "obstacle", "robot" (the tile in a link) or "self" (link in link)

    def __str__(self) -> str:  # pragma: no cover - cosmetic
        return f"{self.part} hit {self.body} at waypoint {self.waypoint} (t={self.time:.2f} s)"


@dataclass
class Outcome:
    """The result of one execution."""

    status: str
    volumetric_difference: float = float("nan")
    threshold: float = float("nan")
    final_tile_pose: np.ndarray | None = None
    target_tile_pose: np.ndarray | None = None
    first_contact: Contact | None = None
    contacts: list[Contact] = field(default_factory=list)
    max_tile_height: float = float("nan")   # highest lowest-corner z of the tile, m
    duration: float = 0.0                     # s of simulated motion
    ik_failure: int = -1                      # first failing waypoint when status is ik_failed
    message: str = ""

    @property
    def success(self) -> bool:
        return self.status == SUCCESS

    def to_dict(self) -> dict:
        """JSON-ready summary (poses as lists, the first contact as a dict)."""
        fc = self.first_contact
        return {
            "status": self.status,
            "volumetric_difference_m3": self.volumetric_difference,
            "threshold_m3": self.threshold,
            "final_tile_pose": None if self.final_tile_pose is None else list(map(float, self.final_tile_pose)),
            "target_tile_pose": None if self.target_tile_pose is None else list(map(float, self.target_tile_pose)),
            "first_contact": None if fc is None else {"time": fc.time, "waypoint": fc.waypoint,
                                                      "body": fc.body, "part": fc.part,
                                                      "depth": fc.depth, "kind": fc.kind},
            "contacts": len(self.contacts),
            "max_tile_height": self.max_tile_height,
            "duration_s": self.duration,
            "ik_failure": self.ik_failure,
            "message": self.message,
        }


def classify_outcome(contacts: Sequence[Contact], final_tile_pose: np.ndarray,
                     target_tile_pose: np.ndarray, tile_size: np.ndarray, plane_height: float,
                     level_tilt: float = LEVEL_TILT) -> Outcome:
    """The class of an execution from its recorded contacts (in order, the intended seating
    contact already left out, each with the tile pose it was seen at) and the settled tile
    pose; the volumetric difference and its threshold are the C++ core's."""
    from . import _core

    tile_size = np.asarray(tile_size, float)
    final = np.asarray(final_tile_pose, float)
    target = np.asarray(target_tile_pose, float)
    threshold = float(_core.volumetric_threshold(tile_size))
    vd = float(_core.volumetric_difference(_core.OrientedBox("desired", tile_size, target),
                                           _core.OrientedBox("placed", tile_size, final)))
    out = Outcome(status=SUCCESS, volumetric_difference=vd, threshold=threshold,
                  final_tile_pose=final_tile_pose, target_tile_pose=target_tile_pose,
                  contacts=list(contacts))
    robot = [c for c in contacts if c.kind != "obstacle"]
    if robot:
        out.first_contact = robot[0]
        out.status = HIT_ROBOT
        out.message = str(robot[0])
    elif contacts:
        first = contacts[0]
        out.first_contact = first
        tp = np.asarray(first.tile_pose, float)
        # a robot link's contact is never "cannot fit the opening"
        tilt = quat_angle(tp[3:], np.array([0, 0, 0, 1.0])) if first.part == "tile" else 90.0
        from_below = float(tp[2]) < plane_height
        if is_grid(first.body) and from_below and tilt < level_tilt:
            out.status = UNABLE_TO_PASS
            out.message = (f"the tile met the grid from below tilted only "
                           f"{math.degrees(tilt):.0f} degrees: it cannot fit the opening "
                           f"({first})")
        else:
            out.status = COLLIDED
            out.message = str(first)
    elif vd > threshold:
        out.status = EXCEEDED_THRESHOLD
        out.message = f"volumetric difference {vd * 1e6:.1f} cm^3 > {threshold * 1e6:.1f} cm^3"
    return out
