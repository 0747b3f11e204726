"""``gco experiment hitl``: obstacle scenes, collision detection before execution, refinement.

For each obstacle scene (:data:`HITL_SCENES`), the affected target cells are those where the
unrefined GCOT plan of at least one of the starts collides with one of the scene's obstacles
(not the grid). For every affected cell x `starts` starts (the phase-2 sampler, keeping starts
where the tile is clear of the obstacles):

1. plan GCOT without refinement and execute it in PyBullet anyway: every PyBullet collision
   must have been predicted by the FCL validation (the detection rate);
2. refine with the obstacle-aware expert demonstrator (:func:`gco.refine.refine`, at most
   `max_rounds` corrective demonstrations) and execute the refined plan when it is collision
   free (a plan that still collides is not executed: it counts as ``collided``).

Reported per scene and overall: cases, PyBullet collisions of the unrefined plans and how many
of them were predicted, success without and with refinement, rounds used; and, per method in
the experiments' JSON convention, ``GCOT`` (no refinement) and ``GCOT+HITL``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from . import _core
from .experiments import (Case, Progress, Result, default_bundle, load_demonstrations,
                          learn, nearest_skill, phase2_starts, planner_options, summarize,
                          format_table, write_json_atomic)
from .refine import DEFAULT_CLEARANCE
from .worksite import SCENES_DIR, load_worksite

HITL_SCENES = ("duct_over_cell.toml", "sprinkler_pipe.toml", "cable_tray.toml")
GRID_PREFIXES = ("main_tee_", "cross_tee_", "slab")


def scene_obstacles(worksite) -> set[str]:
    return {name for name, _, _ in worksite.obstacles}


def hitl_starts(worksite, cell, count: int, seed: int) -> list[np.ndarray]:
    """Phase-2 starts for `cell` whose tile is clear of every obstacle (a start inside an
    obstacle is no case); drawn from the same seeded sampler, skipping the blocked ones."""
    tile = worksite.fcl_scene()
    out: list[np.ndarray] = []
    n = count
    while len(out) < count:
        n *= 2
        out = [s for s in phase2_starts(worksite, cell, n, seed) if tile.check_pose(s) is None][:count]
        if n > 64 * count:
            raise ValueError(f"cell {cell}: fewer than {count} collision-free starts")
    return out


@dataclass
class HitlCase:
    index: int
    scene: str
    cell: tuple[int, int]
    skill_cell: tuple[int, int]
    start: np.ndarray
    seed: int


@dataclass
class HitlResult:
    case: HitlCase
    predicted: bool                 # the unrefined plan's FCL validation reported a collision
    predicted_what: str
    unrefined: str                  # PyBullet outcome of the unrefined plan
    unrefined_contact: str
    refined: str                    # outcome after refinement ("collided" if still colliding)
    rounds: int                     # corrective demonstrations used
    refined_status: str
    plan_ms: float
    refined_plan_ms: float
    demonstrate_s: float
    rounds_detail: list = field(default_factory=list)

    def as_dict(self) -> dict:
        d = dict(self.__dict__)
        c = self.case
        d["case"] = dict(index=c.index, scene=c.scene, cell=list(c.cell),
                         skill_cell=list(c.skill_cell), start=[float(v) for v in c.start],
                         seed=c.seed)
        return d


class _Ctx:
    def __init__(self, scene_path, bundle_dir, clearance, expert_clearance):
        from .refine import ExpertDemonstrator, validation_scene
        from .sim import World

        self.ws = load_worksite(scene_path)
        self.robot = self.ws.robot()
        self.planner = _core.Planner(self.robot, validation_scene(self.ws, self.robot, clearance))
        self.raw = load_demonstrations(bundle_dir)
        self.world = World(self.ws)
        self.demonstrator = ExpertDemonstrator(clearance=expert_clearance)


_CTX: dict = {}


def _ctx(scene_path, bundle_dir, clearance, expert_clearance) -> _Ctx:
    key = (str(scene_path), str(bundle_dir), float(clearance), float(expert_clearance))
    if key not in _CTX:
        _CTX[key] = _Ctx(scene_path, bundle_dir, clearance, expert_clearance)
    return _CTX[key]


def run_hitl_case(case: HitlCase, scene_path, bundle_dir, max_rounds: int = 3,
                  shift_ratio: float = 0.9, clearance: float = DEFAULT_CLEARANCE,
                  expert_clearance: float = DEFAULT_CLEARANCE,
                  follow_guide: bool = True) -> HitlResult:
    from .refine import describe_collision, refine

    ctx = _ctx(scene_path, bundle_dir, clearance, expert_clearance)
    ws = ctx.ws
    raw = ctx.raw[case.skill_cell]
    _, target = ws.cell_target(*case.cell)
    options = planner_options("GCOT", ws, case.seed)
    plan = ctx.planner.plan(learn(raw, case.skill_cell).aligned, case.start, target, options)
    predicted = plan.status == _core.PlanStatus.Collision
    if plan.status == _core.PlanStatus.IkFailed:
        unref, contact = "ik_failed", ""
    else:
        out = ctx.world.execute(plan.joints, case.cell, robot=ctx.robot)
        unref = out.status
        contact = str(out.first_contact) if out.first_contact else ""
    ctx.demonstrator.seed = case.seed
    ctx.demonstrator.calls = 0
    res = refine(ctx.planner, ws, raw, case.cell, case.start, ctx.demonstrator,
                 max_rounds=max_rounds, skill_cell=case.skill_cell, shift_ratio=shift_ratio,
                 follow_guide=follow_guide, seed=case.seed)
    final = res.plan
    if final.status == _core.PlanStatus.Ok:
        refined = ctx.world.execute(final.joints, case.cell, robot=ctx.robot).status
    elif final.status == _core.PlanStatus.IkFailed:
        refined = "ik_failed"
    else:
        refined = "collided"  # still predicted to collide: not executed
    return HitlResult(case, predicted, describe_collision(plan), unref, contact, refined,
                      res.demonstrations_added, final.status.name, float(plan.times.plan_ms),
                      float(final.times.plan_ms), float(sum(r.demonstrate_s for r in res.rounds)),
                      [r.as_dict() for r in res.rounds])


def _star(args):
    return run_hitl_case(*args)


def hitl_cases(scenes: Sequence[str | Path], starts: int, seed: int, bundle_dir,
               cells: dict | None = None,
               clearance: float = DEFAULT_CLEARANCE) -> list[tuple[HitlCase, Path]]:
    """The cases of every scene: affected cells x `starts` starts."""
    from .refine import validation_scene

    raw = load_demonstrations(bundle_dir)
    skills = {c: learn(d, c) for c, d in sorted(raw.items())}
    out = []
    plain = scene_obstacles(load_worksite())
    for scene in scenes:
        path = Path(scene)
        if not path.is_file():
            path = SCENES_DIR / str(scene)
        ws = load_worksite(path)
        robot = ws.robot()
        planner = _core.Planner(robot, validation_scene(ws, robot, clearance))
        mine = scene_obstacles(ws) - plain
        for cell in (cells or {}).get(path.name, ws.target_cells):
            cell = tuple(cell)
            skill = nearest_skill(skills, ws, cell)
            _, target = ws.cell_target(*cell)
            ss = hitl_starts(ws, cell, starts, seed)
            hit = False
            for k, st in enumerate(ss):
                # Screened with the very plans the cases will run (same seed per start).
                p = planner.plan(skill.aligned, st, target,
                                 planner_options("GCOT", ws, seed * 100_003 + k))
                if p.status == _core.PlanStatus.Collision and p.collision.first.obstacle in mine:
                    hit = True
                    break
            if not hit:
                continue
            for k, st in enumerate(ss):
                out.append((HitlCase(len(out), path.name, cell, skill.cell, st,
                                     seed * 100_003 + k), path))
    return out


def summarize_hitl(results: Sequence[HitlResult]) -> dict:
    def block(rs):
        collided = [r for r in rs if r.unrefined in ("collided", "unable_to_pass")]
        return dict(
            cases=len(rs),
            cells=sorted({tuple(r.case.cell) for r in rs}),
            unrefined_collisions=len(collided),
            predicted_of_those=sum(r.predicted for r in collided),
            predicted_total=sum(r.predicted for r in rs),
            unrefined_success=sum(r.unrefined == "success" for r in rs),
            refined_success=sum(r.refined == "success" for r in rs),
            refined_success_rate=100.0 * sum(r.refined == "success" for r in rs) / max(len(rs), 1),
            unrefined_success_rate=100.0 * sum(r.unrefined == "success" for r in rs) / max(len(rs), 1),
            rounds_mean=float(np.mean([r.rounds for r in rs])) if rs else 0.0,
            rounds_max=max((r.rounds for r in rs), default=0),
            rounds_histogram={str(k): sum(r.rounds == k for r in rs)
                              for k in range(0, max(3, max((r.rounds for r in rs), default=0)) + 1)},
            demonstrate_s_mean=float(np.mean([r.demonstrate_s for r in rs])) if rs else 0.0,
        )

    scenes = {s: block([r for r in results if r.case.scene == s])
              for s in dict.fromkeys(r.case.scene for r in results)}
    return dict(scenes=scenes, total=block(list(results)))


def as_method_results(results: Sequence[HitlResult], follow_guide: bool = True) -> list[Result]:
    """The two methods in the experiments' Result form (for summarize / format_table); the
    refined one is ``GCOT+HITL``, or ``GCOT+HITL-paper`` with the paper's first-waypoint shift."""
    refined = "GCOT+HITL" if follow_guide else "GCOT+HITL-paper"
    out = []
    for r in results:
        c = r.case
        for method, status, ms in (("GCOT", r.unrefined, r.plan_ms),
                                   (refined, r.refined, r.refined_plan_ms)):
            case = Case(c.index, method, c.skill_cell, c.cell, c.start, c.seed)
            out.append(Result(case, status, "", ms, {}))
    return out


def format_hitl(summary: dict) -> str:
    head = (f"{'scene':<20} {'cells':<8} {'cases':>5} {'PB coll':>7} {'predicted':>9} "
            f"{'ok unref':>8} {'ok refined':>10} {'rate %':>7} {'rounds 0/1/2/3..':>15} "
            f"{'demo s':>7}")
    lines = ["hitl: collisions predicted before execution, refinement (GCOT, expert "
             "demonstrator)", head, "-" * len(head)]
    rows = list(summary["scenes"].items()) + [("all", summary["total"])]
    for name, s in rows:
        cells = ",".join(f"{a}{b}" for a, b in s["cells"]) if name != "all" else ""
        h = s["rounds_histogram"]
        lines.append(
            f"{name.replace('.toml', ''):<20} {cells:<8} {s['cases']:>5} "
            f"{s['unrefined_collisions']:>7} {s['predicted_of_those']:>5}/{s['unrefined_collisions']:<3} "
            f"{s['unrefined_success']:>8} {s['refined_success']:>10} "
            f"{s['refined_success_rate']:>7.1f} {'/'.join(str(h[k]) for k in sorted(h, key=int)):>15} "
            f"{s['demonstrate_s_mean']:>7.1f}")
    return "\n".join(lines)


def run_hitl(starts: int | None = None, seed: int = 0, jobs: int = 1, bundle_dir=None,
             out=None, scenes: Sequence[str] | None = None, quiet: bool = False,
             max_rounds: int = 3, shift_ratio: float = 0.9, clearance: float = DEFAULT_CLEARANCE,
             expert_clearance: float = DEFAULT_CLEARANCE, follow_guide: bool = True) -> dict:
    """Runs the hitl experiment, prints the tables and writes --out JSON."""
    bundle_dir = Path(bundle_dir or default_bundle())
    cases = hitl_cases(scenes or HITL_SCENES, starts or 10, seed, bundle_dir, clearance=clearance)
    if not cases:
        raise ValueError("no target cell of the given scenes is affected by their obstacles")
    args = [(c, p, bundle_dir, max_rounds, shift_ratio, clearance, expert_clearance,
             follow_guide) for c, p in cases]
    progress = None if quiet else Progress("hitl")
    results: list[HitlResult] = []
    t0 = time.perf_counter()
    if jobs <= 1:
        for i, a in enumerate(args):
            results.append(_star(a))
            if progress:
                progress(i + 1, len(args))
    else:
        import multiprocessing as mp

        with mp.get_context("spawn").Pool(jobs) as pool:
            for i, r in enumerate(pool.imap(_star, args, chunksize=1)):
                results.append(r)
                if progress:
                    progress(i + 1, len(args))
    summary = summarize_hitl(results)
    methods = summarize(as_method_results(results, follow_guide))
    if not quiet:
        print(format_hitl(summary))
        print()
        print(format_table("hitl", methods))
        print(f"({len(results)} cases in {time.perf_counter() - t0:.0f} s)")
    data = {"experiment": "hitl", "seed": seed, "max_rounds": max_rounds, "clearance": clearance,
            "expert_clearance": expert_clearance,
            "shift_ratio": shift_ratio, "follow_guide": follow_guide, "hitl": summary,
            "methods": methods,
            "cases": [r.as_dict() for r in results]}
    if out:
        write_json_atomic(out, data)
    return data
