"""``gco room``: a whole room in one job. Stations (gco.stations), an order that keeps every cell
installable, a validated plan per cell (the skill and its whole cycle, each against the tiles
installed before it), and the room executed in one PyBullet world where the tiles stay.

Order: the stations in the platform's tour; at each station its cells farthest first, so the
arm never works past a tile it has just seated. Every cell's plan is validated against every
tile before it in that order (FCL: the skill, the transfers, the retract), which makes the
plans independent once the order is fixed: they run on the local pool or on Ray
(gco.experiments.runner). A cell whose plan an earlier tile blocks moves before that tile,
and the cells in between are planned again; a cell no skill of its station passes is tried
from the other chosen stations that cover it. Whatever is still not installed is named with
its reason.
"""

from __future__ import annotations

import io
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._pose import compose, pose, quat_rotate
from .atomic import write_bytes
from .room import Room, load_room

#: Plan-file and room.json format of a room run.
ROOM_FORMAT = "gco-room-1"
#: Skills tried per cell, nearest first (of 3 bundled x 4 bearings)
MAX_SKILLS = 4
#: A person's rate for lay-in tiles: 0.14 tradesman-hours per m^2 of tiles set into an exposed
#: grid (Methvin, construction man-hour norms, "Grid suspended ceilings"), 0.36 m^2 a 600 x 600
#: tile: 19.8 tiles per hour.
HUMAN_TILES_PER_HOUR = 1.0 / (0.14 * 0.36)


@dataclass(frozen=True)
class RoomSettings:
    """What every cell's planning shares (picklable)."""

    room_path: str
    bundle_dir: str | None = None
    seed: int = 0


@dataclass(frozen=True)
class CellTask:
    cell: tuple[int, int]
    station: tuple[float, float, float]
    installed: tuple = ()           # ((cell, size, pose), ...) seated before it


@dataclass
class CellPlan:
    cell: tuple[int, int]
    station: tuple[float, float, float]
    ok: bool
    reason: str = ""
    blocker: str = ""               # an installed tile named by the failure, if any
    skill_cell: tuple | None = None
    record: object = None           # gco.planfile.PlanRecord of a validated plan
    cycle_s: float = float("nan")
    plan_s: float = 0.0
    task: object = None             # the CellTask it answers


def rotated(demonstration, quarter_turns: int, about_xy):
    """A demonstration turned by quarter_turns x 90 degrees about the vertical through
    `about_xy` (positions and orientations). Exact for the robot that made it turned with it
    on a square grid, which maps onto itself: the same motion, seen at another bearing. The
    positions turn by exact integer cosines and sines (not gco._pose.compose_rows, whose
    quaternion rotation leaves a 1e-16 m error), so a quarter turn of a position is exact."""
    from . import _core
    from ._pose import quat_axis_angle, quat_mul

    k = int(quarter_turns) % 4
    a = k * math.pi / 2
    c, s = round(math.cos(a)), round(math.sin(a))
    P = np.array(demonstration.positions, float)
    d = P[:, :2] - np.asarray(about_xy, float)
    P[:, :2] = np.asarray(about_xy, float) + np.stack([c * d[:, 0] - s * d[:, 1],
                                                       s * d[:, 0] + c * d[:, 1]], 1)
    q = quat_axis_angle((0.0, 0.0, 1.0), a)
    Q = np.array([quat_mul(q, o) for o in np.asarray(demonstration.orientations, float)])
    return _core.Demonstration(np.asarray(demonstration.time, float), P, Q)


class _Context:
    """Per-process state: the room and the skill library. Each bundled skill serves the four
    bearings: its demonstrations turned about the base of the robot that made them
    (:func:`rotated`), keyed (cell, quarter turns)."""

    def __init__(self, settings: RoomSettings):
        from .demos import default_bundle, load_demonstrations
        from .skill import learn
        from .worksite import load_worksite

        self.room = load_room(settings.room_path)
        bundle = Path(settings.bundle_dir) if settings.bundle_dir else default_bundle()
        self.bundle = bundle
        self.demonstrations = load_demonstrations(bundle, urdf=self.room.scene.urdf)
        # where each skill was demonstrated from: the bundle's own scene (its base and cells)
        self.skill_scene = load_worksite(None)
        square = bool(self.room.scene.module[0] == self.room.scene.module[1])
        base = self.skill_scene.base_pose[:2]
        self.skills, self.where = {}, {}
        for cell, demos in sorted(self.demonstrations.items()):
            for k in range(4 if square else 1):
                if k == 2 and not square:
                    continue
                key = (tuple(cell), k)
                self.skills[key] = learn([rotated(d, k, base) for d in demos], cell)
                rel = self.skill_scene.cell_center(*cell)[:2] - base
                a = k * math.pi / 2
                self.where[key] = np.array([math.cos(a) * rel[0] - math.sin(a) * rel[1],
                                            math.sin(a) * rel[0] + math.cos(a) * rel[1]])


_CONTEXTS: dict = {}


def _context(settings: RoomSettings) -> _Context:
    key = (settings.room_path, settings.bundle_dir)
    if key not in _CONTEXTS:
        _CONTEXTS[key] = _Context(settings)
    return _CONTEXTS[key]


def skill_order(ctx: _Context, station, cell) -> list:
    """The skills to adapt for `cell` from `station`, best first: each where its
    demonstrations were made as seen from the robot that made them, moved to this station;
    the nearest in bearing and reach first (gco.worksite.nearest_in_bearing_and_reach)."""
    from .worksite import nearest_in_bearing_and_reach

    base = np.asarray(station[:2], float)
    target = np.asarray(ctx.room.cells[cell].centre, float)
    left = sorted(ctx.skills)
    out = []
    while left:
        k = nearest_in_bearing_and_reach(base, target, [base + ctx.where[c] for c in left])[0]
        out.append(left.pop(k))
    return out


def plan_cell(task: CellTask, settings: RoomSettings) -> list[CellPlan]:
    """One cell's validated plan (skill and cycle) against the tiles installed before it, or
    why there is none (a module-level function: the executors pickle it)."""
    from . import _core
    from .cycle import CycleFailed, plan_cycle
    from .planfile import plan_record
    from .refine import describe_collision
    from .skill import planner_options
    from .starts import clear_starts
    from .worksite import DEFAULT_CLEARANCE

    t0 = time.perf_counter()
    ctx = _context(settings)
    room = ctx.room
    cell = tuple(task.cell)
    ws = room.worksite(task.station, cell, installed=task.installed)
    robot = ws.robot()
    planner = _core.Planner(robot, ws.fcl_scene(robot, clearance=DEFAULT_CLEARANCE))
    seed = settings.seed
    reasons, blocker = [], ""
    try:
        start = clear_starts(ws, cell, 1, seed, planner=planner)[0]
    except ValueError as exc:
        return [CellPlan(cell, task.station, False, str(exc), plan_s=time.perf_counter() - t0)]
    _, target = ws.cell_target(*cell)
    for skill_cell in skill_order(ctx, task.station, cell)[:MAX_SKILLS]:
        name = f"skill of {skill_cell[0]} turned {skill_cell[1] * 90} deg"
        plan = planner.plan(ctx.skills[skill_cell].aligned, start, target,
                            planner_options("GCOT", ws, seed))
        if plan.status == _core.PlanStatus.IkFailed:
            reasons.append(f"{name}: IK fails at waypoint {plan.first_ik_failure}")
            continue
        if plan.status == _core.PlanStatus.Collision:
            what = describe_collision(plan)
            reasons.append(f"{name}: {what}")
            if plan.collision.first.obstacle.startswith("installed_"):
                blocker = blocker or plan.collision.first.obstacle
            continue
        try:
            cycle = plan_cycle(ws, robot, np.asarray(plan.joints), cell, seed=seed)
        except CycleFailed as exc:
            reasons.append(f"{name}: no cycle ({exc})")
            if "installed_" in str(exc):
                blocker = blocker or str(exc).split("installed_")[1].split()[0].strip("()")
                blocker = "installed_" + blocker
            continue
        rec = plan_record(plan, ws, cell, start, robot=robot,
                          demonstrations=ctx.demonstrations,
                          demonstrations_path=ctx.bundle, cycle=cycle,
                          extra=dict(skill_cell=list(skill_cell[0])))
        return [CellPlan(cell, task.station, True, skill_cell=skill_cell, record=rec,
                         cycle_s=float(rec.cycle["cycle_s"]), plan_s=time.perf_counter() - t0)]
    return [CellPlan(cell, task.station, False, "; ".join(reasons) or "no skill to adapt",
                     blocker=blocker, plan_s=time.perf_counter() - t0)]


# ------------------------------------------------------------------------------ the order
def _far_first(room: Room, station, cells) -> list:
    s = np.asarray(station[:2], float)
    return sorted(cells, key=lambda c: (-float(np.hypot(*(room.cells[c].centre - s))), c))


@dataclass
class RoomPlan:
    room: Room
    stations: list                    # [(x, y, yaw)] in visiting order
    order: list                       # [(cell, station index)]
    plans: dict                       # cell -> CellPlan (the last one tried)
    uncovered: dict                   # cell -> reason no station installs it
    lower_bound: int = 0
    optimal: bool = True
    candidates: int = 0
    times: dict = field(default_factory=dict)


def _still_valid(plan, task) -> bool:
    return (plan is not None and plan.ok and plan.task is not None
            and plan.task.station == task.station
            and {c for c, _, _ in task.installed} <= {c for c, _, _ in plan.task.installed})


def _installed(room: Room, order, plans, upto: int) -> tuple:
    out = []
    for cell, _ in order[:upto]:
        p = plans.get(cell)
        if p is None or p.ok:  # a tile not yet planned is assumed to be there: conservative
            rc = room.cells[cell]
            out.append((cell, tuple(float(v) for v in rc.size), tuple(room.seated_pose(cell))))
    return tuple(out)


def plan_room(room_path, bundle_dir=None, seed: int = 0, jobs: int = 1, executor: str = "local",
              address=None, progress=None) -> RoomPlan:
    """Stations, order and every cell's validated plan (see the module docstring)."""
    from .executors import run_cases
    from .stations import choose_stations, coverage

    t0 = time.perf_counter()
    room = load_room(room_path)
    cov, verifier = coverage(room, jobs=jobs, executor=executor, address=address)
    cover, assignment = choose_stations(room, cov, verifier)
    t_st = time.perf_counter()
    stations = [(cov.candidates[j][0], cov.candidates[j][1], yaw)
                for j, yaw in zip(cover.stations, cover.yaws)]
    covering = {c: [k for k, j in enumerate(cover.stations) if c in cov.covers[j]]
                for c in assignment}
    order = []
    for k, j in enumerate(cover.stations):
        mine = [c for c, a in assignment.items() if a == j]
        order.extend((c, k) for c in _far_first(room, stations[k], mine))
    settings = RoomSettings(str(Path(room_path).resolve()) if room_path else str(room.path),
                            None if bundle_dir is None else str(bundle_dir), int(seed))
    plans: dict = {}

    def run(indices):
        tasks = [CellTask(order[i][0], stations[order[i][1]], _installed(room, order, plans, i))
                 for i in indices]
        # a validated plan stays valid from its station with fewer tiles before it (each is an
        # obstacle: a path clear of all is clear of some); a failed one is tried again
        tasks = [t for t in tasks if not _still_valid(plans.get(t.cell), t)]
        for t, r in zip(tasks, run_cases(plan_cell, tasks, settings, jobs=jobs,
                                         executor=executor, address=address,
                                         progress=progress)):
            r.task = t
            plans[r.cell] = r

    run(range(len(order)))
    # repairs, in order: a cell an earlier tile blocks goes before that tile; a cell its
    # station cannot install goes to another chosen station that covers it
    tried = {c: {k for c2, k in order if c2 == c} for c in assignment}
    for _ in range(3):
        first = None
        for c in [c for c, _ in order if not plans[c].ok]:
            i = next(m for m, (c2, _) in enumerate(order) if c2 == c)
            p = plans[c]
            pos = next((m for m, (c2, _) in enumerate(order)
                        if p.blocker == f"installed_{c2[0]}_{c2[1]}"), None)
            if pos is not None and pos < i:
                order.insert(pos, order.pop(i))
                first = pos if first is None else min(first, pos)
                continue
            other = [s for s in covering.get(c, []) if s not in tried[c]]
            if other:
                tried[c].add(other[0])
                order.pop(i)
                at = 1 + max((m for m, (_, s) in enumerate(order) if s == other[0]), default=-1)
                order.insert(at, (c, other[0]))
                first = min(i, at) if first is None else min(first, i, at)
        if first is None:
            break
        run(range(first, len(order)))  # from the first cell whose tiles before it changed
    t_pl = time.perf_counter()
    out = RoomPlan(room, stations, order, plans, dict(cov.reasons), cover.lower_bound,
                   cover.optimal, len(cov.candidates))
    out.times = dict(stations_s=t_st - t0, plans_s=t_pl - t_st, plan_s=t_pl - t0,
                     checks=cov.checks, room_checks=cov.room_checks, cover_rounds=cover.rounds)
    return out


# ---------------------------------------------------------------------------- execution
class RoomWorld:
    """One PyBullet world for the whole room: the robot moves with its platform from station
    to station, each cell's tile comes from the feed at its own size, and every seated tile
    stays, as a static body named ``installed_<row>_<col>`` (an obstacle like the others)."""

    def __init__(self, room: Room, station):
        from .sim import World

        self.room = room
        self.world = World(room.worksite(station))
        self.world.release()
        self._remove_tile()
        self.feed = {i: n for i, n in self.world.static.items() if n.startswith("feed_")}

    def _remove_tile(self):
        w = self.world
        if w.tile is not None:
            w._call(w.p.removeBody, w.tile)
            w.tile = None

    def move(self, station) -> None:
        w = self.world
        ws = self.room.worksite(station)
        bp = ws.base_pose
        # PyBullet places a base by its inertial frame, not its link frame
        info = w._call(w.p.getDynamicsInfo, w.robot, -1)
        com = compose(bp, pose(info[3], info[4]))
        w._call(w.p.resetBasePositionAndOrientation, w.robot, list(com[:3]), list(com[3:]))
        frames = {n: (s, p) for n, s, p in ws.feed.frame(bp, ws.tile_size)} if ws.feed else {}
        for i, n in self.feed.items():
            if n in frames:
                p = frames[n][1]
                w._call(w.p.resetBasePositionAndOrientation, i, list(p[:3]), list(p[3:]))
        w.ws = ws

    def install(self, cell, station, trajectory):
        """Executes one cell's cycle with a fresh tile of the cell's size; a seated tile stays
        (made static), another is taken away. Returns the outcome."""
        from .cycle import execution_events

        w = self.world
        ws = self.room.worksite(station, cell)
        w.ws, w.tile_size = ws, np.asarray(ws.tile_size, float)
        events = execution_events(ws, trajectory)
        w.tile = w._box(w.tile_size, events["feed_tile"], mass=ws.tile_mass,
                        rgba=[0.93, 0.92, 0.86, 1])
        w._call(w.p.changeDynamics, w.tile, -1, lateralFriction=0.6)
        out = w.execute(trajectory.positions, cell, times=trajectory.time, robot=w.ws.robot(),
                        **events)
        if out.success:
            w._call(w.p.changeDynamics, w.tile, -1, mass=0.0)
            w.static[w.tile] = f"installed_{cell[0]}_{cell[1]}"
            w.tile = None
        else:
            self._remove_tile()
        return out

    def close(self):
        self.world.close()


def execute_room(rp: RoomPlan, progress=None) -> dict:
    """Plays every validated cell in order in one world; cell -> gco.outcome.Outcome."""
    outcomes = {}
    todo = [(c, k) for c, k in rp.order if rp.plans[c].ok]
    if not todo:
        return outcomes
    rw = RoomWorld(rp.room, rp.stations[todo[0][1]])
    try:
        here = None
        for n, (c, k) in enumerate(todo):
            if k != here:
                rw.move(rp.stations[k])
                here = k
            outcomes[c] = rw.install(c, rp.stations[k], rp.plans[c].record.trajectory)
            if progress is not None:
                progress(n + 1, len(todo))
    finally:
        rw.close()
    return outcomes


# ------------------------------------------------------------------------------ outputs
def _cell_entries(rp: RoomPlan, outcomes: dict) -> list[dict]:
    room = rp.room
    order = {c: n for n, (c, _) in enumerate((c, k) for c, k in rp.order if rp.plans[c].ok)}
    station_of = {c: k for c, k in rp.order}
    out = []
    for cell in sorted(room.cells):
        rc = room.cells[cell]
        e = dict(cell=list(cell), size=[round(float(v), 4) for v in rc.size[:2]],
                 cut=list(rc.cut), status="skipped", reason=rc.skipped, station=None,
                 order=None, outcome=None, volumetric_difference_cm3=None, cycle_s=None,
                 plan=None)
        if rc.installable:
            p = rp.plans.get(cell)
            if p is None:
                e.update(status="failed", reason=rp.uncovered.get(cell, "no station covers it"))
            else:
                e["station"] = station_of.get(cell)
                o = outcomes.get(cell)
                if not p.ok:
                    e.update(status="failed", reason=f"no validated plan: {p.reason}")
                else:
                    e.update(order=order[cell], cycle_s=round(p.cycle_s, 3),
                             plan=f"plans/cell_{cell[0]}_{cell[1]}.json",
                             skill=dict(cell=list(p.skill_cell[0]),
                                        turn_deg=90 * int(p.skill_cell[1])))
                    if o is None:
                        e.update(status="failed", reason="not executed")
                    else:
                        e.update(status="installed" if o.success else "failed",
                                 outcome=o.status, reason="" if o.success else
                                 f"executed: {o.status}{', ' + o.message if o.message else ''}",
                                 volumetric_difference_cm3=round(
                                     float(o.volumetric_difference) * 1e6, 3))
        out.append(e)
    return out


def tiles_per_hour(rp: RoomPlan, outcomes: dict) -> tuple[float, float, float]:
    """(tiles per hour, s of cycles, s of platform moves): the installed tiles over the timed
    cycles of every executed cell plus the platform's straight moves between stations at its
    speed (and one turn of pi/2 per 1.5 s where its yaw changes)."""
    cycles = sum(rp.plans[c].cycle_s for c in outcomes)
    moves = 0.0
    for a, b in zip(rp.stations, rp.stations[1:]):
        moves += math.hypot(b[0] - a[0], b[1] - a[1]) / rp.room.platform.speed
        moves += abs(math.remainder(b[2] - a[2], 2 * math.pi)) / (math.pi / 2) * 1.5
    installed = sum(o.success for o in outcomes.values())
    total = cycles + moves
    return (3600.0 * installed / total if total > 0 else 0.0), cycles, moves


def room_record(rp: RoomPlan, outcomes: dict, execute_s: float) -> dict:
    room = rp.room
    cells = _cell_entries(rp, outcomes)
    installable = [e for e in cells if e["status"] != "skipped"]
    installed = [e for e in cells if e["status"] == "installed"]
    tph, cycles, moves = tiles_per_hour(rp, outcomes)
    stations = []
    for k, st in enumerate(rp.stations):
        x, y = room.to_room(np.array(st[:2]))
        stations.append(dict(pose=[round(float(x), 4), round(float(y), 4),
                                   round(math.degrees(st[2] + room.direction) % 360.0, 3)],
                             cells=[list(c) for c, s in rp.order if s == k and rp.plans[c].ok]))
    return dict(
        format=ROOM_FORMAT, room=dict(name=room.name, file=str(room.path)),
        stations=stations, cells=cells,
        summary=dict(cells=len(cells), installable=len(installable), installed=len(installed),
                     success_rate=round(100.0 * len(installed) / len(installable), 2)
                     if installable else 0.0,
                     stations=len(rp.stations), stations_lower_bound=int(rp.lower_bound),
                     stations_optimal=bool(rp.optimal), candidates=rp.candidates,
                     tiles_per_hour=round(tph, 1),
                     human_tiles_per_hour=round(HUMAN_TILES_PER_HOUR, 1),
                     human_source="Methvin construction man-hour norms, grid suspended "
                     "ceilings: tiles set into an exposed grid, 0.14 tradesman-hours per m^2",
                     cycles_s=round(cycles, 1),
                     platform_moves_s=round(moves, 1),
                     platform_speed=room.platform.speed,
                     plan_s=round(rp.times["plan_s"], 2), stations_s=round(rp.times["stations_s"], 2),
                     execute_s=round(execute_s, 2)))


def room_figure(rp: RoomPlan, record: dict, path) -> None:
    """The top-down map: walls, columns, fixtures, every cell coloured by its status with its
    order number, the stations and their reach."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Polygon

    room = rp.room
    colours = {"installed": "#6fbf73", "failed": "#e06666", "skipped": "#c9c9c9"}
    fig, ax = plt.subplots(figsize=(10, 10 * (np.ptp(room.outline[:, 1]) + 1)
                                    / (np.ptp(room.outline[:, 0]) + 1)))
    for e in record["cells"]:
        rc = room.cells[tuple(e["cell"])]
        half = np.asarray(rc.size[:2], float) / 2
        corners = rc.centre + np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * half
        ax.add_patch(Polygon(room.to_room(corners), closed=True, fc=colours[e["status"]],
                             ec="white", lw=0.8))
        label = "" if e["order"] is None else str(e["order"] + 1)
        if e["status"] == "skipped":
            label = "F" if ("troffer" in e["reason"] or "diffuser" in e["reason"]) else "-"
        x, y = room.to_room(rc.centre)
        ax.text(x, y, label, ha="center", va="center", fontsize=7)
    for kind, cells, (name, size, p) in room.fixtures:
        c = p[:2]
        h = np.asarray(size[:2]) / 2
        pts = c + np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * h
        ax.add_patch(Polygon(room.to_room(pts), closed=True, fc="#fff2a8", ec="#b59b00",
                             lw=1, hatch="//"))
    ax.add_patch(Polygon(room.to_room(room.outline), closed=True, fill=False, ec="black", lw=3))
    for ring in room.columns:
        ax.add_patch(Polygon(room.to_room(ring), closed=True, fc="#555555", ec="black"))
    for name, size, p in room.scene.obstacles:
        if name.startswith(("wall_", "column_", "fixture_")):
            continue
        h = np.asarray(size[:2]) / 2
        pts = np.array([p[:2] + quat_rotate(p[3:], [a * h[0], b * h[1], 0.0])[:2]
                        for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))])
        ax.add_patch(Polygon(room.to_room(pts), closed=True, fill=False, ec="#3b6ea8", lw=1.5,
                             ls="--"))
        ax.text(*room.to_room(p[:2]), name, color="#3b6ea8", fontsize=7, ha="center")
    reach = math.sqrt(max(float(room.scene.robot().reach) ** 2
                          - (room.scene.seated_height - room.platform.lift) ** 2, 0.0))
    for k, st in enumerate(rp.stations):
        x, y = room.to_room(np.array(st[:2]))
        ax.add_patch(Circle((x, y), reach, fill=False, ec="#1f4e9c", lw=0.8, ls=":"))
        ax.plot([x], [y], marker="s", ms=9, color="#1f4e9c")
        ax.text(x, y - 0.25, f"S{k + 1}", color="#1f4e9c", ha="center", fontsize=9,
                weight="bold")
    s = record["summary"]
    ax.set_title(f"{room.name}: {s['installed']}/{s['installable']} installable cells installed "
                 f"({s['success_rate']:g} %), {s['stations']} stations (optimum, bound "
                 f"{s['stations_lower_bound']}), {s['tiles_per_hour']:g} tiles/h\n"
                 "green installed (its order), red failed, grey skipped (F fixture, - cut by "
                 "hand), squares stations, dotted their reach", fontsize=9)
    lo, hi = room.to_room(room.outline).min(0), room.to_room(room.outline).max(0)
    ax.set_xlim(lo[0] - 0.3, hi[0] + 0.3)
    ax.set_ylim(lo[1] - 0.3, hi[1] + 0.3)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    write_bytes(path, buf.getvalue())


def run_room(room_path, out, bundle_dir=None, seed: int = 0, jobs: int = 1,
             executor: str = "local", address=None, quiet: bool = False) -> dict:
    """Plans, executes and writes one room (see the module docstring): DIR/room.json, a plan
    file per installed cell under DIR/plans, DIR/room.png. Returns the room record."""
    from .atomic import write_json
    from .executors import Progress
    from .planfile import save_plan

    out = Path(out)
    rp = plan_room(room_path, bundle_dir, seed, jobs, executor, address,
                   progress=None if quiet else Progress("room: plans"))
    t0 = time.perf_counter()
    outcomes = execute_room(rp, progress=None if quiet else Progress("room: execution"))
    execute_s = time.perf_counter() - t0
    rec = room_record(rp, outcomes, execute_s)
    (out / "plans").mkdir(parents=True, exist_ok=True)
    for cell, p in rp.plans.items():
        if p.ok:
            save_plan(out / "plans" / f"cell_{cell[0]}_{cell[1]}.json", p.record)
    write_json(out / "room.json", rec)
    room_figure(rp, rec, out / "room.png")
    return rec
