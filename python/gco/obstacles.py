"""Generated obstacle scenes: building services placed across the approach of a target cell.

The three bundled obstacle scenes (``assets/scenes/duct_over_cell.toml``, ``sprinkler_pipe``,
``cable_tray``) were each made by hand around one cell. Refinement must also work where nobody
looked first, so :func:`generate_scenes` makes more from a seeded recipe. Scene ``i`` of seed
``s`` draws from its own stream (``SeedSequence([s, i], spawn_key=OBSTACLE_STREAM)``):

1. an obstacle kind (:data:`KINDS`, one per scene, each as likely);
2. a target cell among the base scene's targets, the experiment's start for it (the phase-2
   sampler of :func:`gco.starts.clear_starts` with seed ``s``, as
   ``gco experiment hitl --seed s`` draws it), whose unrefined GCOT plan validates in the
   base scene, and a point that plan's tile passes: one of its corners or its centre, at a
   waypoint below the grid before the insertion (pipe, tray), just under the grid (sprinkler
   head) or above the grid plane while it passes the opening (duct drop);
3. the obstacle through that point, at that height, its size and extent drawn:
   - ``duct_drop``: a square duct (0.08-0.20 m) from the slab down to 1-5 cm under the point,
     never lower than 6 cm over the grid plane (over the webs), reaching at most DUCT_INTO into
     the target cell's opening;
   - ``pipe``: a 30-80 mm pipe along x or y at the point's height, coming in from one side
     (1.2-2.5 m long) and ending 0.05-0.35 m past the point;
   - ``cable_tray``: a 0.4-1.2 m run of 0.10-0.30 m tray, 5-10 cm deep, the point inside it;
   - ``sprinkler_head``: a 50 mm pendent drop from the grid plane down to just under the
     point, which lies at most SPRINKLER_DROP under the grid;
   the three below the grid stay BELOW_OUTSIDE outside the target cell's module (under the
   opening itself the tilted tile needs all the room there is);
4. kept when the scene loads, the target cell passes the scene check
   (:func:`gco.scenecheck.usable_cells`: the seat and its vertical line clear), the
   unrefined GCOT plan from the experiment's start in the new scene is refused by validation
   on that obstacle, hit by the tile; the robot holding the tile at that start, and the arm
   alone along the whole unrefined plan, are at least START_ROOM farther than the clearance
   from it (FCL distance): the obstacle lies across the tile's approach, not against the
   waiting tile nor in the arm's own way into the cell (which every way in shares: the
   forearm comes up from the robot under the tile). Otherwise the next draw of the same
   stream is tried.

Nothing about refinement is consulted: whether a correction exists is what the experiment
measures. The scenes are TOML files (the base scene's text, its URDF path made relative to
the new file, the one target, the obstacle appended), loaded by :func:`gco.worksite.load_worksite`
like any other.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .atomic import write_text
from .worksite import DEFAULT_CLEARANCE, DEFAULT_SCENE, Worksite, load_worksite

OBSTACLE_STREAM = 0x6F62_7374  # "obst": spawn key of the generator's random stream
KINDS = ("duct_drop", "pipe", "cable_tray", "sprinkler_head")
#: draws tried per scene before giving up (a base scene where nothing breaks a plan)
MAX_DRAWS = 200
#: the robot and the tile at the start stay this far (m) from the obstacle, over the
#: validation clearance: the obstacle lies across the approach, not against the waiting tile
START_ROOM = 0.05
#: how far under the grid plane (m) a pendent sprinkler head reaches, at most
SPRINKLER_DROP = 0.15
#: how far (m) a duct drop's footprint may reach into the target cell's opening: the
#: bundled duct_over_cell.toml's reaches 0.09 m in; one farther in leaves the tilted tile no
#: room to pass under it (a tile would be cut round it on site)
DUCT_INTO = 0.10
#: how far (m) outside the target cell's module a pipe, tray or sprinkler head (below the
#: grid) stays: under the opening itself the tilted tile needs all the room there is to pass
#: (the bundled tray and sprinkler pipe stay 0.06 and 0.08 m outside)
BELOW_OUTSIDE = 0.05


@dataclass
class GeneratedScene:
    """One generated scene: its file, the target cell, the obstacle and the point it crosses."""

    path: Path
    index: int
    kind: str
    cell: tuple[int, int]
    size: np.ndarray
    position: np.ndarray
    point: np.ndarray      # the point of the unrefined plan's tile the obstacle was put through
    waypoint: int          # ... and its waypoint
    refused: str           # what validation said of the unrefined plan in the new scene
    draws: int             # draws it took

    def as_dict(self) -> dict:
        return dict(path=str(self.path), index=self.index, kind=self.kind, cell=list(self.cell),
                    size=self.size.tolist(), position=self.position.tolist(),
                    point=self.point.tolist(), waypoint=self.waypoint, refused=self.refused,
                    draws=self.draws)


def scene_rng(seed: int, index: int) -> np.random.Generator:
    """The generator's own stream for scene `index` of `seed`."""
    ss = np.random.SeedSequence(entropy=[int(seed), int(index)], spawn_key=(OBSTACLE_STREAM,))
    return np.random.Generator(np.random.PCG64(ss))


def _tile_points(ws: Worksite, tool_poses: np.ndarray) -> np.ndarray:
    """(N, 5, 3): the tile's centre and its four top corners at each tool pose."""
    from ._pose import compose, quat_rotate

    sx, sy, sz = (float(v) / 2 for v in ws.tile_size)
    local = [(0.0, 0.0, 0.0)] + [(a * sx, b * sy, sz) for a in (-1, 1) for b in (-1, 1)]
    out = np.empty((len(tool_poses), len(local), 3))
    for i, p in enumerate(tool_poses):
        t = compose(p, ws.tile_in_tool)
        out[i] = [t[:3] + quat_rotate(t[3:], np.array(v)) for v in local]
    return out


def _place(ws: Worksite, kind: str, cell, plan, rng: np.random.Generator):
    """(size, position, point, waypoint) of one obstacle of `kind` through a point of the plan's
    tile (see the module docstring), or None when the plan offers no such point."""
    poses = np.asarray(plan.poses, float)
    ins = int(plan.insertion) if plan.insertion > 0 else len(poses) // 2
    pts = _tile_points(ws, poses)
    z0 = ws.plane_height
    c = ws.cell_center(*cell)
    half_open = np.asarray(ws.opening, float) / 2
    if kind == "duct_drop":
        # while passing the opening: points over the webs, but under the levelled hover
        cand = [(i, j) for i in range(len(poses)) for j in range(5)
                if pts[i, j, 2] > z0 + 0.07 and pts[i, j, 2] < z0 + 0.25]
    else:
        # the approach below the grid, before the insertion point; a pendent head is just
        # under the grid, where the tilted tile's high edge passes
        outside = np.asarray(ws.module, float) / 2 + BELOW_OUTSIDE
        cand = [(i, j) for i in range(ins) for j in range(5) if pts[i, j, 2] < z0 - 0.05
                and np.any(np.abs(pts[i, j, :2] - c[:2]) > outside)]
        if kind == "sprinkler_head":
            cand = [(i, j) for i in range(len(poses)) for j in range(5)
                    if z0 - SPRINKLER_DROP < pts[i, j, 2] < z0 - 0.02
                    and np.any(np.abs(pts[i, j, :2] - c[:2]) > outside)]
    if not cand:
        return None
    i, j = cand[int(rng.integers(len(cand)))]
    p = pts[i, j].copy()
    if kind == "duct_drop":
        w = rng.uniform(0.08, 0.20)
        bottom = max(p[2] - rng.uniform(0.01, 0.05), z0 + 0.06)
        size = np.array([w, w, ws.slab_height - bottom])
        pos = np.array([p[0] + rng.uniform(-w / 3, w / 3), p[1] + rng.uniform(-w / 3, w / 3),
                        (ws.slab_height + bottom) / 2])
        inside = (np.minimum(pos[:2] + w / 2, c[:2] + half_open)
                  - np.maximum(pos[:2] - w / 2, c[:2] - half_open))
        if np.all(inside > 0) and inside.min() > DUCT_INTO:
            return None
    elif kind == "pipe":
        d = rng.uniform(0.03, 0.08)
        length = rng.uniform(1.2, 2.5)
        past = rng.uniform(0.05, 0.35)
        axis = int(rng.integers(2))
        sign = rng.choice([-1.0, 1.0])
        size = np.array([d, d, d])
        size[axis] = length
        pos = p.copy()
        pos[axis] = p[axis] + sign * (past - length / 2)  # one end `past` beyond the point
        pos[2] = p[2] + rng.uniform(-d / 3, d / 3)
    elif kind == "cable_tray":
        axis = int(rng.integers(2))
        size = np.array([rng.uniform(0.10, 0.30), rng.uniform(0.10, 0.30), rng.uniform(0.05, 0.10)])
        size[axis] = rng.uniform(0.4, 1.2)
        pos = p + np.array([rng.uniform(-0.4, 0.4) * size[0], rng.uniform(-0.4, 0.4) * size[1],
                            rng.uniform(-0.3, 0.3) * size[2]])
    else:  # sprinkler_head
        bottom = p[2] - rng.uniform(0.005, 0.03)
        size = np.array([0.05, 0.05, z0 - 0.001 - bottom])
        pos = np.array([p[0] + rng.uniform(-0.015, 0.015), p[1] + rng.uniform(-0.015, 0.015),
                        (z0 - 0.001 + bottom) / 2])
    if kind != "duct_drop":  # below the grid: not under the target cell's module
        gap = np.abs(pos[:2] - c[:2]) - size[:2] / 2 - np.asarray(ws.module, float) / 2
        if np.all(gap < BELOW_OUTSIDE):
            return None
    return size, pos, p, i


def scene_text(base: Path, out_path: Path, cell, kind: str, size, position,
               note: str) -> str:
    """The base scene's text with its URDF path relative to `out_path`, `cell` its one target
    and the obstacle appended."""
    text = base.read_text(encoding="utf-8")

    def urdf(m):
        target = (base.parent / m.group(2)).resolve()
        rel = os.path.relpath(target, out_path.parent.resolve())
        return f'{m.group(1)}"{Path(rel).as_posix()}"'

    text, n = re.subn(r'(?m)^(urdf\s*=\s*)"([^"]+)"', urdf, text, count=1)
    if n != 1:
        raise ValueError(f"{base}: no robot urdf line to rewrite")
    text, n = re.subn(r"(?m)^targets\s*=.*$", f"targets = [[{cell[0]}, {cell[1]}]]", text, count=1)
    if n != 1:
        raise ValueError(f"{base}: no [cells] targets line to rewrite")
    head = f"# Generated by gco.obstacles: {note}\n"
    block = (f"\n# generated: {kind} across the approach of cell ({cell[0]}, {cell[1]})\n"
             f"[[obstacles]]\nname = \"{kind}\"\n"
             f"size = [{', '.join(f'{v:.4f}' for v in size)}]\n"
             f"position = [{', '.join(f'{v:.4f}' for v in position)}]\n"
             "rpy = [0.0, 0.0, 0.0]\n")
    return head + text.rstrip("\n") + "\n" + block


def generate_scenes(count: int, seed: int, out_dir: str | Path, base: str | Path | None = None,
                    bundle_dir=None, clearance: float = DEFAULT_CLEARANCE,
                    max_draws: int = MAX_DRAWS) -> list[GeneratedScene]:
    """`count` obstacle scenes of `seed` written to `out_dir` (see the module docstring); the
    same seed gives the same files. `base` is the scene they are made from (default
    ceiling_t24.toml), `bundle_dir` the demonstrations the skills are learnt from (default
    data/demos). RuntimeError when a scene finds no obstacle that breaks its plan in
    `max_draws` draws."""
    from . import _core
    from .demos import default_bundle, load_demonstrations
    from .expert import obstacle_scene
    from .scenecheck import usable_cells
    from .skill import learn, planner_options, skill_choice
    from .starts import case_seed, clear_starts

    if count < 1:
        raise ValueError(f"count must be >= 1, got {count}")
    base = Path(base) if base is not None else DEFAULT_SCENE
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    ws0 = load_worksite(base)
    raw = load_demonstrations(bundle_dir or default_bundle(), urdf=ws0.urdf)
    skills = {c: learn(d, c) for c, d in sorted(raw.items())}
    robot = ws0.robot()
    planner0 = _core.Planner(robot, ws0.fcl_scene(robot, clearance=clearance))
    plan_seed = case_seed(seed, 0)
    targets = [tuple(c) for c in ws0.target_cells]
    base_plans: dict = {}
    out: list[GeneratedScene] = []
    sink = open(os.devnull, "w")
    try:
        for index in range(count):
            rng = scene_rng(seed, index)
            kind = KINDS[int(rng.integers(len(KINDS)))]  # one kind a scene, as often each
            found = None
            for draw in range(1, max_draws + 1):
                cell = targets[int(rng.integers(len(targets)))]
                if cell not in base_plans:
                    start = clear_starts(ws0, cell, 1, seed, planner=planner0)[0]
                    skill = skills[skill_choice(skills, ws0, cell).cell]
                    plan = planner0.plan(skill.aligned, start, ws0.cell_target(*cell)[1],
                                         planner_options("GCOT", ws0, plan_seed))
                    base_plans[cell] = (skill, plan if plan.status == _core.PlanStatus.Ok else None)
                skill, plan = base_plans[cell]
                if plan is None:
                    continue
                placed = _place(ws0, kind, cell, plan, rng)
                if placed is None:
                    continue
                size, pos, point, wp = placed
                path = out_dir / f"generated_{seed}_{index:02d}_{kind}.toml"
                note = (f"seed {seed}, scene {index}, draw {draw}: a {kind} through the unrefined "
                        f"plan's tile at waypoint {wp} ({', '.join(f'{v:.3f}' for v in point)})")
                write_text(path, scene_text(base, path, cell, kind, size, pos, note))
                ws = load_worksite(path)
                ok, _ = usable_cells(ws, [cell], "target", stream=sink)
                if not ok:
                    continue
                r = ws.robot()
                planner = _core.Planner(r, ws.fcl_scene(r, clearance=clearance))
                start = clear_starts(ws, cell, 1, seed, planner=planner)[0]
                p = planner.plan(skill.aligned, start, ws.cell_target(*cell)[1],
                                 planner_options("GCOT", ws, plan_seed))
                if p.status != _core.PlanStatus.Collision or p.collision.first.obstacle != kind:
                    continue
                if p.collision.first.body != "tile":
                    continue
                alone = obstacle_scene(ws, kind, r)
                q0 = planner.check_start(start, planner_options("GCOT", ws, plan_seed)).ik.q
                if alone.distance_configuration(q0) < clearance + START_ROOM:
                    continue
                alone.clear_carried()  # the arm's own way in: the obstacle is the tile's problem
                if alone.sweep_joints(np.asarray(p.joints), False, True).min_distance < clearance + START_ROOM:
                    continue
                c = p.collision.first
                found = GeneratedScene(path, index, kind, cell, size, pos, point, wp,
                                       f"{c.body} hits {c.obstacle} at waypoint {c.waypoint}",
                                       draw)
                break
            if found is None:
                raise RuntimeError(f"scene {index} of seed {seed}: no obstacle broke the unrefined "
                                   f"plan in {max_draws} draws")
            out.append(found)
    finally:
        sink.close()
    return out
