"""Where the platform stands: which cells each candidate base pose can install, and the fewest
stations that cover every installable cell (an exact set cover, scipy's ``milp``: HiGHS).

A station installs a cell when what ``gco check-scene`` checks holds there
(:class:`gco.scenecheck.SceneChecker`: IK and manipulability at the seat, IK along the
expert's typical demonstration of the cell, links and tile clear of the grid and the slab)
and, beyond it, when the seat's configuration and that demonstration's joint path are clear
of what the room adds (walls, columns, wall angle, fixtures and obstacles; the services grown
by the plans' clearance), swept continuously.

Two facts keep this exact and cheap:

1. The check against the grid and the slab depends only on where the cell lies as the robot
   sees it, so it is computed once per distinct (seat offset, tile, grid angle) in the base
   frame and shared by every station that sees a cell the same way (on a lattice aligned with
   the grid, most do).
2. What the room adds can only remove pairs: coverage against the grid alone is a superset of
   the true coverage. The cover is solved on the superset, the chosen stations' pairs are then
   checked against the room (with every other station of a cell found wanting), and the cover
   is solved again, until the chosen stations are proven. Its optimum is then the optimum on
   the true coverage, since that is a subset of every superset solved on, and the solver's
   bound proves it.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from ._pose import compose, pose
from .room import Room
from .worksite import is_grid, is_structure

#: Cache keys round base-frame offsets and sizes to 0.1 mm.
_KEY_DIGITS = 4
#: The room's sweep of the expert's typical demonstration takes every 5th of its waypoints
#: (at 50 Hz: every 0.1 s, a few mm apart) and sweeps continuously between them.
SUBSAMPLE = 5


@dataclass
class Coverage:
    """The candidates, which cells each installs, and why a cell is installed by none."""

    candidates: list[tuple[float, float, float]]
    covers: list[set] = field(default_factory=list)          # per candidate, its cells
    reasons: dict = field(default_factory=dict)              # cell -> why no candidate installs it
    checks: int = 0                                          # full checks run (cache misses)
    room_checks: int = 0                                     # room sweeps run


@dataclass
class Cover:
    """The chosen stations and the proof that they are the fewest."""

    stations: list[int]                # candidate indices, in visiting order
    lower_bound: int                   # the solver's proven bound on the optimum
    rounds: int                        # solves until the chosen stations were proven
    optimal: bool
    yaws: list = field(default_factory=list)   # each station's yaw: its feed clear


def candidates(room: Room) -> list[tuple[float, float, float]]:
    """Base positions (x, y) on the lattice (every `resolution` m from the outline's lower
    corner, half a step in) where the platform stands at one of the yaws at least
    (:meth:`Room.stands`), each as (x, y, the first such yaw). What a station installs does
    not depend on its yaw: the platform turns the base and a1 turns the arm back, the same arm
    pose in the room; the yaw is chosen for the cycle once its cells are known
    (:func:`station_yaw`)."""
    lo, hi = room.outline.min(0), room.outline.max(0)
    res = room.resolution
    out = []
    for y in np.arange(lo[1] + res / 2, hi[1], res):
        for x in np.arange(lo[0] + res / 2, hi[0], res):
            yaw = next((a for a in room.yaws if room.stands(float(x), float(y), a)), None)
            if yaw is not None:
                out.append((float(x), float(y), float(yaw)))
    return out


def require_stand(room: Room) -> list[tuple[float, float, float]]:
    """candidates(room), or ValueError when the platform fits nowhere."""
    cands = candidates(room)
    if not cands:
        m = room.platform.margin
        raise ValueError(f"{room.path}: the platform ({room.platform.footprint[0]:g} x "
                         f"{room.platform.footprint[1]:g} m, {m:g} m margin) fits nowhere in "
                         "the room at the stations' lattice")
    return cands


def yaws_by_cost(room: Room, xy, cells) -> list[float]:
    """The yaws the platform stands at here, the one that turns a1 least between the feed and
    the cells (summed over them: the transfers' share of every cycle) first."""
    feed = room.scene.feed
    at = 0.0 if feed is None else math.atan2(feed.position[1], feed.position[0])
    out = []
    for yaw in room.yaws:
        if not room.stands(float(xy[0]), float(xy[1]), yaw):
            continue
        cost = 0.0
        for c in cells:
            d = np.asarray(room.cells[c].centre, float) - np.asarray(xy[:2], float)
            cost += abs(math.remainder(math.atan2(d[1], d[0]) - yaw - at, 2 * math.pi))
        out.append((round(cost, 9), yaw))
    return [y for _, y in sorted(out)]


def feed_problem(room: Room, station) -> str:
    """Why the cycle's lines at the feed (gco.cycle.feed_lines) fail with the platform at
    `station` (a wall or a column by the feed), or "" when they are clear."""
    from .cycle import CycleFailed, feed_lines

    import dataclasses

    from .worksite import DEFAULT_CLEARANCE

    ws = room.worksite(station)
    if ws.feed is None:
        return ""
    # the walls and columns by the feed kept at the plans' clearance (seen ~1 mm closer in
    # PyBullet than in FCL): exact elsewhere, where border tiles seat a few mm from them
    grown = [(n, np.asarray(s, float) + (2 * DEFAULT_CLEARANCE if n.startswith(("wall_", "column_"))
                                         and "angle" not in n else 0.0), p)
             for n, s, p in ws.obstacles]
    ws = dataclasses.replace(ws, obstacles=grown)
    robot = ws.robot()
    # the installing posture (elbow up, wrist as the skills hold it): a level tile 0.3 m
    # under the grid, 1.2 m out along the base's x
    like_pose = compose(ws.base_pose, pose([1.2, 0.0, ws.plane_height - ws.base_pose[2] - 0.3],
                                           [0.0, 0.0, 0.0, 1.0]))
    from .sim import a1_seed

    ik = robot.inverse_kinematics(like_pose, a1_seed(robot, ws, like_pose))
    if not ik.ok():
        return "the arm cannot hold a tile in its installing posture here"
    try:
        feed_lines(ws, robot, np.asarray(ik.q, float))
    except CycleFailed as exc:
        return f"at the feed: {exc}"
    return ""


def _grid_angle(room: Room, yaw: float) -> float:
    """The grid's orientation in the base frame, modulo its symmetry (90 degrees for square
    cells, 180 for rectangular ones), rounded: part of the cache key."""
    period = math.pi / 2 if room.scene.module[0] == room.scene.module[1] else math.pi
    return round((-yaw) % period, 6) % round(period, 6)


class _Reference:
    """SceneCheckers on the room's grid and slab alone (no walls, fixtures or obstacles), one
    per station pose and tile size, and the cache of their checks by the cell as the robot sees
    it."""

    def __init__(self, room: Room):
        self.room = room
        self.bare = dataclasses.replace(room.scene, obstacles=[], feed=None)
        self.cache: dict = {}
        self.runs = 0

    def key(self, station, cell) -> tuple:
        x, y, yaw = station
        rc = self.room.cells[cell]
        d = np.asarray(rc.centre, float) - (x, y)
        c, s = math.cos(-yaw), math.sin(-yaw)
        local = (round(c * d[0] - s * d[1], _KEY_DIGITS), round(s * d[0] + c * d[1], _KEY_DIGITS))
        # the tile's own extent in the base frame, and where the grid's lines fall
        size = np.abs([c * rc.size[0] - s * rc.size[1], s * rc.size[0] + c * rc.size[1]])
        offset = np.asarray(rc.centre, float) - self.room.scene.origin
        phase = tuple(round(float(v), _KEY_DIGITS) for v in np.mod(offset, self.room.scene.module))
        return (local, tuple(np.round(size, _KEY_DIGITS)), _grid_angle(self.room, yaw), phase,
                rc.cut and tuple(sorted(rc.cut)))

    def check(self, station, cell):
        from .scenecheck import SceneChecker

        k = self.key(station, cell)
        hit = self.cache.get(k)
        if hit is None:
            rc = self.room.cells[cell]
            ws = dataclasses.replace(self.bare, base_pose=self.room.base_pose(*station),
                                     tile_size=np.asarray(rc.size, float),
                                     seats={cell: np.asarray(rc.centre, float)})
            hit = SceneChecker(ws).check(cell)
            self.cache[k] = hit
            self.runs += 1
        return hit


class _RoomScene:
    """What the room adds, as FCL scenes with the robot at one station: the structure it adds
    (walls, columns, wall angle) and its services grown by the plans' clearance."""

    def __init__(self, room: Room, station):
        from . import _core
        from .worksite import DEFAULT_CLEARANCE

        ws = room.worksite(station)
        self.robot = ws.robot()
        self.scene = _core.Scene()
        for name, size, p in ws.obstacles:
            grow = 0.0 if is_structure(name) else DEFAULT_CLEARANCE
            self.scene.add_obstacle(_core.OrientedBox(name, np.asarray(size, float) + 2 * grow,
                                                      np.asarray(p, float)))
        self.tile_in_tool = ws.tile_in_tool
        self.scene.set_robot(self.robot)

    def problem(self, check, tile_size) -> str:
        from . import _core

        # the cell's own tile (a cut one is smaller), held as the worksite holds it
        self.scene.set_carried(_core.OrientedBox("tile", np.asarray(tile_size, float),
                                                 self.tile_in_tool))
        q = check.seat_joints
        if q is not None:
            c = self.scene.check_configuration(np.asarray(q, float))
            if c is not None and not is_grid(c.obstacle):
                return f"at the seat, {c.body} hits {c.obstacle}"
        path = check.path_joints
        if path is not None and len(path) > 1:
            # every SUBSAMPLE-th waypoint, swept continuously between: the demonstration is
            # the check's proxy for the plan, which is validated in full later
            path = np.asarray(path, float)
            path = np.vstack([path[::SUBSAMPLE], path[-1:]])
            rep = self.scene.sweep_joints(path, True, False)
            if not rep.collision_free:
                f = rep.first
                return (f"on the expert's typical demonstration (waypoint {f.waypoint}), "
                        f"{f.body} hits {f.obstacle}")
        return ""


def _reference_check(task, settings) -> list:
    """One reference check (a module-level function: the executors pickle it)."""
    key = settings
    if key not in _REFERENCES:
        from .room import load_room

        _REFERENCES.clear()
        _REFERENCES[key] = _Reference(load_room(key))
    station, cell = task
    return [_REFERENCES[key].check(station, cell)]


_REFERENCES: dict = {}


def coverage(room: Room, reach: float | None = None, jobs: int = 1, executor: str = "local",
             address=None) -> tuple[Coverage, "_Verifier"]:
    """Which cells each candidate installs against the grid and slab alone (a superset of the
    truth, see the module's docstring), and the verifier that narrows it to the room. The
    distinct checks run on `jobs` local processes or on Ray (gco.experiments.runner)."""
    from .executors import run_cases

    cands = require_stand(room)
    ref = _Reference(room)
    if reach is None:  # no seat farther from the base than the arm's reach can be installed
        ws = room.scene
        dz = ws.seated_height - room.platform.lift
        reach = math.sqrt(max(float(ws.robot().reach) ** 2 - dz * dz, 0.0))
    cells = room.installable
    pairs = [(i, cell) for i, st in enumerate(cands) for cell in cells
             if math.hypot(*(np.asarray(room.cells[cell].centre) - st[:2])) <= reach]
    todo = {}
    for i, cell in pairs:
        todo.setdefault(ref.key(cands[i], cell), (cands[i], cell))
    keys = list(todo)
    results = run_cases(_reference_check, [todo[k] for k in keys], str(room.path), jobs=jobs,
                        executor=executor, address=address, chunksize=8)
    ref.cache.update(zip(keys, results))
    ref.runs = len(keys)
    cov = Coverage(cands, [set() for _ in cands])
    first_problem: dict = {}
    for i, cell in pairs:
        chk = ref.check(cands[i], cell)
        if chk.ok:
            cov.covers[i].add(cell)
        elif cell not in first_problem:
            first_problem[cell] = chk.problems[0]
    cov.checks = ref.runs
    for cell in cells:
        if not any(cell in c for c in cov.covers):
            cov.reasons[cell] = (f"no station installs it: {first_problem[cell]}"
                                 if cell in first_problem else
                                 "no station can stand within the arm's reach of it")
    return cov, _Verifier(room, ref)


class _Verifier:
    """Checks (station, cell) pairs against what the room adds, once each."""

    def __init__(self, room: Room, ref: _Reference):
        self.room, self.ref = room, ref
        self.scenes: dict = {}
        self.done: dict = {}
        self.feeds: dict = {}

    def feed_yaw(self, xy, cells):
        """The first yaw of yaws_by_cost whose feed is clear, or None."""
        for yaw in yaws_by_cost(self.room, xy, cells):
            k = (float(xy[0]), float(xy[1]), float(yaw))
            if k not in self.feeds:
                self.feeds[k] = feed_problem(self.room, k)
            if not self.feeds[k]:
                return yaw
        return None

    def problem(self, station, cell) -> str:
        k = (station, cell)
        if k not in self.done:
            sc = self.scenes.get(station)
            if sc is None:
                sc = self.scenes[station] = _RoomScene(self.room, station)
            self.done[k] = sc.problem(self.ref.check(station, cell), self.room.cells[cell].size)
        return self.done[k]


def set_cover(sets: list[set], universe: set, time_limit: float = 30.0) -> tuple[list[int], int, bool]:
    """The fewest sets whose union is `universe`: a 0-1 program, min sum(x) subject to every
    element covered at least once, solved exactly by scipy's milp (HiGHS). Returns the chosen
    indices, the solver's proven lower bound (rounded up) and whether the optimum is proven.
    ValueError when some element is in no set."""
    try:
        from scipy.optimize import Bounds, LinearConstraint, milp
        from scipy.sparse import coo_matrix
    except ImportError:
        raise RuntimeError("the stations' set cover needs scipy >= 1.9 (milp): "
                           "pip install 'gco[room]'") from None

    elems = sorted(universe)
    index = {e: k for k, e in enumerate(elems)}
    missing = [e for e in elems if not any(e in s for s in sets)]
    if missing:
        raise ValueError(f"set cover: {missing[0]} is in no set")
    if not elems:
        return [], 0, True
    rows, cols = [], []
    for j, s in enumerate(sets):
        for e in s:
            if e in index:
                rows.append(index[e])
                cols.append(j)
    a = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(len(elems), len(sets))).tocsr()
    res = milp(np.ones(len(sets)), constraints=LinearConstraint(a, lb=1, ub=np.inf),
               integrality=np.ones(len(sets)), bounds=Bounds(0, 1),
               options={"time_limit": time_limit, "presolve": True})
    if res.x is None:
        raise RuntimeError(f"set cover: HiGHS found no solution ({res.message})")
    chosen = [j for j in range(len(sets)) if res.x[j] > 0.5]
    bound = getattr(res, "mip_dual_bound", None)
    bound = len(chosen) if bound is None or not math.isfinite(bound) else int(math.ceil(bound - 1e-6))
    return chosen, bound, res.status == 0


def choose_stations(room: Room, cov: Coverage, verifier: _Verifier) -> tuple[Cover, dict]:
    """The fewest stations covering every installable cell the room lets some station install,
    proven against the room (module docstring). Returns the cover and the assignment of each
    covered cell to the chosen station that installs it with the best seat (nearest)."""
    covers = [set(c) for c in cov.covers]
    yaws: dict = {}
    rounds = 0
    while True:
        rounds += 1
        universe = set().union(*covers) if covers else set()
        chosen, bound, optimal = set_cover(covers, universe)
        refused = []
        for j in chosen:
            if j not in yaws:
                yaws[j] = verifier.feed_yaw(cov.candidates[j][:2], covers[j])
            if yaws[j] is None:  # no yaw clears the feed here: no station
                why = next((v for (x, y, _), v in verifier.feeds.items()
                            if (x, y) == cov.candidates[j][:2] and v), "the feed is blocked")
                for cell in covers[j]:
                    cov.reasons.setdefault(cell, f"no station installs it: {why}")
                refused.extend(covers[j])
                covers[j] = set()
                continue
            for cell in sorted(covers[j]):
                why = verifier.problem(cov.candidates[j], cell)
                if why:
                    refused.append(cell)
                    covers[j].discard(cell)
                    cov.reasons.setdefault(cell, f"no station installs it: {why}")
        if not refused:
            break
        for cell in set(refused):  # every other station of a refused cell, at once
            for j, s in enumerate(covers):
                if cell in s and verifier.problem(cov.candidates[j], cell):
                    s.discard(cell)
    for cell in list(cov.reasons):
        if any(cell in s for s in covers):
            del cov.reasons[cell]
    cov.covers = covers
    cov.room_checks = len(verifier.done)
    assignment = {}
    for cell in sorted(universe):
        best = min((j for j in chosen if cell in covers[j]),
                   key=lambda j: (math.hypot(*(np.asarray(room.cells[cell].centre)
                                               - cov.candidates[j][:2])), j))
        assignment[cell] = best
    order = _tour(room, cov, chosen)
    return Cover(order, bound, rounds, optimal, [yaws[j] for j in order]), assignment


def _tour(room: Room, cov: Coverage, chosen: list[int]) -> list[int]:
    """The stations in the order the platform visits them: nearest neighbour from the one
    nearest the datum (the door)."""
    left = sorted(chosen)
    if not left:
        return []
    here = np.zeros(2)
    out = []
    while left:
        j = min(left, key=lambda j: (float(np.hypot(*(np.asarray(cov.candidates[j][:2]) - here))), j))
        out.append(j)
        left.remove(j)
        here = np.asarray(cov.candidates[j][:2])
    return out


__all__ = ["Cover", "Coverage", "candidates", "choose_stations", "coverage", "set_cover"]
