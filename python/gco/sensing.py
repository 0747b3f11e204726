"""Sensing the real opening of a target cell before the tile goes up, and the cell it implies.

The planner knows the design; a real grid is off it (:mod:`gco.asbuilt`). Before the tile is
picked up, the robot holds its tool level under the target cell and a tool-mounted line laser
(a profiler) sweeps lines of beams across each of the cell's four flange edges. Each line is a
profile: beams that return from the flange's underside (the lowest surface there) against beams
that pass the opening and return from higher up (the web, the plenum). The innermost underside
return of a line, and the last beam that passed before it, bracket the edge. From 3 lines per
edge: the four edges (lines in the grid plane), their mean heading (the cell's yaw), the cell's
centre midway between opposite edges, and the plane's height (the median underside return).
:meth:`CellEstimate.seat` is the tile pose the planner then targets (GCOT adapts to it), and
:meth:`CellEstimate.as_built` the grid it validates against.

The interface a real sensor replaces is one method, :meth:`RangeSensor.ranges`: ranges along
given beam directions from the sensor at a pose. :class:`SimulatedLineLaser` implements it with
PyBullet's ``rayTestBatch`` in the judging world, with modelled noise: Gaussian range noise per
beam and the robot's pose error (one offset of the sensor per scan, the arm's absolute
accuracy); the beam spacing sets the edge's resolution (half a spacing at worst). Bullet's ray
test rounds a box's edges by its collision margin, so every edge reads ~1.5 mm inside the
flange's end and the opening ~3 mm narrow; the centre, midway between edges, does not move.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from ._pose import compose, inverse, pose, quat_axis_angle, quat_rotate
from .asbuilt import AsBuilt

#: Defaults of a measurement (m): sensor 0.35 m under the grid plane, beams 0.5 mm apart on the
#: plane over +-50 mm around each drawn edge, 3 lines per edge 0.3 m apart.
STANDOFF = 0.35
SPACING = 0.0005
WINDOW = 0.05
LINE_OFFSETS = (-0.15, 0.0, 0.15)
#: Beams returning within this height (m) of the lowest returns are the flange's underside:
#: above the range noise, below the flange thickness (3 mm: the web starts above it).
UNDERSIDE_BAND = 0.0015


class RangeSensor(Protocol):
    """What a cell measurement needs from a sensor: ranges (m) along unit `directions` (N, 3),
    in the sensor frame, from the sensor at `sensor_pose` (7,) in the world, nan where a beam
    returns nothing. The sensor's z axis points up at the grid."""

    def ranges(self, sensor_pose: np.ndarray, directions: np.ndarray) -> np.ndarray: ...


@dataclass
class SimulatedLineLaser:
    """A tool-mounted line laser in a :class:`gco.sim.World`: PyBullet ray casts with noise.

    Parameters
    ----------
    world : gco.sim.World
        The judging (as-built) world; its robot is moved to the scan pose (IK with `robot`)
        and its tile put aside, since the scan is made before the tile is picked up.
    robot : gco.Robot, optional
        Solves the scan pose; without it the arm stays where it is (the beams start at the
        sensor either way).
    range_noise : m, sigma of each beam's range.
    pose_noise : m, sigma (per axis) of the sensor's real position against the commanded one,
        drawn once per scan (the arm's absolute accuracy).
    max_range : m.
    seed : the noise's seed.
    mount : the sensor's pose in the tool (tcp) frame: at the suction face, looking along z.
    """

    world: object
    robot: object = None
    range_noise: float = 0.0003
    pose_noise: float = 0.0003
    max_range: float = 2.0
    seed: int = 0
    mount: np.ndarray = field(default_factory=lambda: pose([0.0, 0.0, 0.001]))

    def __post_init__(self):
        for key in ("range_noise", "pose_noise", "max_range"):
            v = getattr(self, key)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{key} must be a finite number >= 0, got {v}")
        self.rng = np.random.default_rng(self.seed)

    def _hold_scan_pose(self, sensor_pose: np.ndarray) -> None:
        from .sim import seed_configuration

        w = self.world
        w.release()
        w.place_probe(pose([0.0, 0.0, -10.0]))  # the tile still lies at the pick-up place
        if self.robot is not None:
            tool = compose(sensor_pose, inverse(self.mount))
            w.set_joints(seed_configuration(self.robot, w.ws, tool))

    def ranges(self, sensor_pose: np.ndarray, directions: np.ndarray) -> np.ndarray:
        w = self.world
        sensor_pose = np.asarray(sensor_pose, float)
        d = np.asarray(directions, float)
        if d.ndim != 2 or d.shape[1] != 3 or not np.all(np.isfinite(d)):
            raise ValueError(f"directions: expected finite (N, 3), got {d.shape}")
        if np.any(np.linalg.norm(d, axis=1) < 1e-12):
            raise ValueError("directions: a zero direction")
        self._hold_scan_pose(sensor_pose)
        origin = sensor_pose[:3] + self.rng.normal(0.0, self.pose_noise, 3)
        world_d = np.array([quat_rotate(sensor_pose[3:], v / np.linalg.norm(v)) for v in d])
        ends = origin + world_d * self.max_range
        out = np.full(len(d), np.nan)
        for i, (body, frac) in enumerate(w.ray_test(origin, ends)):
            if body >= 0 and body not in (w.robot, w.tile):  # not nothing, not its own arm
                out[i] = frac * self.max_range
        noisy = out + self.rng.normal(0.0, self.range_noise, len(out))
        return np.where(np.isfinite(out), noisy, np.nan)


@dataclass
class CellEstimate:
    """A measured cell: where its opening really is (world frame, m and rad).

    `center` is the opening's centre on the measured plane, `yaw` the edges' mean heading
    (0: along the drawing), `opening` the (x, y) clear widths, `edges` each edge's points
    (name -> (3, 2) x, y), `returns` / `beams` how many beams gave a range."""

    cell: tuple[int, int]
    center: np.ndarray
    yaw: float
    plane_height: float
    opening: np.ndarray
    edges: dict
    returns: int
    beams: int

    def seat(self, ws) -> np.ndarray:
        """The seated tile pose in the measured cell (the design's tile on the measured
        flanges)."""
        z = self.plane_height + ws.flange_thickness + float(ws.tile_size[2]) / 2.0
        return pose([self.center[0], self.center[1], z], quat_axis_angle((0, 0, 1), self.yaw))

    def target_tool(self, ws) -> np.ndarray:
        """The tcp pose that holds the tile at :meth:`seat`: the planner's new target."""
        return ws.tool_pose_for_tile(self.seat(ws))

    def as_built(self, ws) -> AsBuilt:
        """The grid as the measurement sees it: the design moved as a whole so the measured
        cell is where it was measured (for the planner's validation scene)."""
        design = ws.cell_center(*self.cell)
        return AsBuilt.rigid(ws, self.center[:2] - design[:2], self.yaw,
                             self.plane_height - ws.plane_height, pivot=design[:2])

    def error(self, ws, true_seat: np.ndarray) -> dict:
        """Estimated minus true seat (the tile pose in the real cell): dx, dy, dz and the
        horizontal error (m), dyaw (rad)."""
        s = np.asarray(true_seat, float)
        e = self.seat(ws)
        true_yaw = 2.0 * math.atan2(s[5], s[6])
        d = e[:3] - s[:3]
        return dict(dx=float(d[0]), dy=float(d[1]), dz=float(d[2]),
                    horizontal=float(np.hypot(d[0], d[1])),
                    dyaw=float((self.yaw - true_yaw + math.pi) % (2 * math.pi) - math.pi))


def _edge(points: np.ndarray, underside: np.ndarray, crossing: np.ndarray) -> float | None:
    """Position (along the line, outward) of the edge on one profile, or None when the line
    never passes from the opening to the flange. `points` are the beams' lateral positions
    from the cell centre outward, ordered; `underside` says which returned from the flange's
    underside; `crossing` is where each beam crosses the plane."""
    for i in range(1, len(points)):
        if underside[i] and not underside[i - 1]:
            return 0.5 * (crossing[i - 1] + points[i])
    return None


def measure_cell(sensor: RangeSensor, ws, cell: tuple[int, int], standoff: float = STANDOFF,
                 spacing: float = SPACING, window: float = WINDOW,
                 line_offsets=LINE_OFFSETS) -> CellEstimate:
    """Measures the opening of `cell` with `sensor` held level `standoff` under its drawn
    centre (see the module docstring). RuntimeError when an edge is not found within `window`
    of where the drawing has it (the grid is further off than the scan covers)."""
    if not (standoff > 0 and spacing > 0 and window > spacing):
        raise ValueError("standoff, spacing must be > 0 and window > spacing")
    c = np.asarray(ws.cell_center(*cell), float)
    sensor_pose = pose([c[0], c[1], c[2] - standoff])
    half = np.broadcast_to(np.asarray(ws.opening, float), (2,)) / 2.0  # square or [x, y]
    lateral = np.arange(-window, window + spacing / 2, spacing)  # outward from the drawn edge
    # Each (edge, line): beams aimed at the drawn plane along the outward axis.
    segments = []
    for name, axis, sign in (("left", 0, -1), ("right", 0, 1), ("bottom", 1, -1), ("top", 1, 1)):
        for v in line_offsets:
            aim = np.zeros((len(lateral), 3))
            aim[:, axis] = sign * (half[axis] + lateral)
            aim[:, 1 - axis] = v
            aim[:, 2] = standoff
            segments.append((name, axis, sign, v, aim / np.linalg.norm(aim, axis=1)[:, None]))
    dirs = np.concatenate([s[4] for s in segments])
    r = np.asarray(sensor.ranges(sensor_pose, dirs), float)
    if r.shape != (len(dirs),):
        raise ValueError(f"sensor returned {r.shape} ranges for {len(dirs)} beams")
    world_d = np.array([quat_rotate(sensor_pose[3:], d) for d in dirs])
    hits = sensor_pose[:3] + world_d * r[:, None]
    ok = np.isfinite(r)
    if ok.sum() < 10:
        raise RuntimeError(f"cell {cell}: the sensor returned {int(ok.sum())} of {len(r)} beams")
    z = hits[ok, 2]
    lowest = float(np.percentile(z, 5))
    underside = ok & (np.abs(np.where(ok, hits[:, 2], np.inf) - lowest) < UNDERSIDE_BAND)
    plane = float(np.median(hits[underside, 2]))
    # where each beam crosses the measured plane
    t = (plane - sensor_pose[2]) / world_d[:, 2]
    cross = sensor_pose[:3] + world_d * t[:, None]

    edges: dict[str, list] = {}
    k = 0
    for name, axis, sign, v, seg in segments:
        n = len(seg)
        sl = slice(k, k + n)
        k += n
        out_hit = sign * (hits[sl, axis] - c[axis])
        out_cross = sign * (cross[sl, axis] - c[axis])
        e = _edge(np.where(underside[sl], out_hit, out_cross), underside[sl], out_cross)
        if e is None:
            raise RuntimeError(f"cell {cell}: the {name} edge is not within {window * 1000:.0f} mm "
                               f"of the drawing on the line at {v:+.2f} m")
        p = np.zeros(2)
        p[axis] = c[axis] + sign * e
        p[1 - axis] = c[1 - axis] + v
        edges.setdefault(name, []).append(p)
    E = {name: np.array(pts) for name, pts in edges.items()}

    def fit(points: np.ndarray, along: int) -> tuple[float, float]:
        """(a, b) of u = a + b (w - c_w): u the edge's coordinate across, w along the line."""
        w = points[:, along] - c[along]
        b, a = np.polyfit(w, points[:, 1 - along], 1)
        return float(a), float(b)

    (al, bl), (ar, br) = fit(E["left"], 1), fit(E["right"], 1)      # x = a + b (y - cy)
    (ab, bb), (at, bt) = fit(E["bottom"], 0), fit(E["top"], 0)      # y = a + b (x - cx)
    # x edges turn by -atan(b), y edges by +atan(b)
    yaw = float(np.mean([-math.atan(bl), -math.atan(br), math.atan(bb), math.atan(bt)]))
    # the centre line of each pair, x = ax + bx (y - cy) and y = ay + by (x - cx), crossed
    ax, bx = (al + ar) / 2.0, (bl + br) / 2.0
    ay, by = (ab + at) / 2.0, (bb + bt) / 2.0
    A = np.array([[1.0, -bx], [-by, 1.0]])
    rhs = np.array([ax - bx * c[1], ay - by * c[0]])
    cx, cy = np.linalg.solve(A, rhs)
    opening = np.array([(ar - al) * math.cos(yaw), (at - ab) * math.cos(yaw)])
    return CellEstimate(tuple(cell), np.array([cx, cy, plane]), yaw, plane, opening, E,
                        int(ok.sum()), len(r))
