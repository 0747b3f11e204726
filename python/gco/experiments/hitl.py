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

Scenes are files (``--scenes``) and/or a generated set (``--generated N``,
:func:`gco.obstacles.generate_scenes` from the experiment's seed, one case each: the start
the generator broke the plan of).

Reported per scene and overall: cases, PyBullet collisions of the unrefined plans and how many
of them were predicted, success without and with refinement, rounds used, the median time from
the first refusal to a validated plan (the expert demonstrating), the rho each validated plan
kept, and every case not refined with the obstacle that blocked it; and, per method in
the experiments' JSON convention, ``GCOT`` (no refinement) and ``GCOT+HITL``: every case gives
one :class:`~gco.experiments.records.Result` of each.
"""


from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path
from typing import Sequence

import numpy as np

from .. import _core
from ..atomic import write_json
from ..refine import DEFAULT_SHIFT_RATIO, refine
from ..scenecheck import usable_cells
from ..skill import learn, planner_options, skill_choice
from ..starts import clear_starts
from ..worksite import DEFAULT_CLEARANCE, SCENES_DIR, load_worksite
from .records import Case, Result
from .runner import Progress, Settings, context, run_cases
from .tables import format_table, plan_and_execute, predicted_collision, summarize

HITL_SCENES = ("duct_over_cell.toml", "sprinkler_pipe.toml", "cable_tray.toml")
UNREFINED = "GCOT"


def refined_method(follow_guide: bool = True, search_shift_ratio: bool | None = None) -> str:
    """``GCOT+HITL``, or ``GCOT+HITL-paper`` with the paper's first-waypoint shift; each with
    rho searched (gco.refine.SHIFT_RATIOS) with the extension and fixed with the paper's
    reading, and ``/rho-fixed`` or ``/rho-search`` when the other is asked for."""
    name = "GCOT+HITL" if follow_guide else "GCOT+HITL-paper"
    if search_shift_ratio is None or bool(search_shift_ratio) == bool(follow_guide):
        return name
    return name + ("/rho-search" if search_shift_ratio else "/rho-fixed")


def searches_shift_ratio(method: str, follow_guide: bool) -> bool:
    """Whether the refined method `method` (see refined_method) searches rho."""
    _, _, variant = method.partition("/")
    return variant == "rho-search" if variant else bool(follow_guide)


def scene_obstacles(worksite) -> set[str]:
    return {name for name, _, _ in worksite.obstacles}


def run_hitl_case(case: Case, settings: Settings) -> list[Result]:
    """The unrefined GCOT plan executed anyway, then the refined one (executed when collision
    free; one still predicted to collide counts as ``collided``): two results."""
    ctx = context(case, settings)
    unrefined = plan_and_execute(replace(case, method=UNREFINED), ctx)
    ctx.demonstrator.seed = case.seed
    ctx.demonstrator.calls = 0
    res = refine(ctx.planner, ctx.worksite, ctx.demonstrations[case.skill_cell], case.target_cell,
                 case.start, ctx.demonstrator, max_rounds=settings.max_rounds,
                 skill_cell=case.skill_cell, shift_ratio=settings.shift_ratio,
                 follow_guide=settings.follow_guide, seed=case.seed,
                 search_shift_ratio=searches_shift_ratio(case.method, settings.follow_guide))
    final = res.plan
    times = dict(final.times.as_dict(), refusal_to_plan_s=res.refusal_to_plan_s,
                 shift_ratio=res.rounds[-1].shift_ratio)
    refined = Result(case, "collided", final.status.name, float(final.times.plan_ms),
                     times, predicted_collision=predicted_collision(final),
                     refinement=[r.as_dict() for r in res.rounds],
                     rounds=res.demonstrations_added,
                     demonstrate_s=float(sum(r.demonstrate_s for r in res.rounds)))
    blocker = ""
    if final.status == _core.PlanStatus.Ok:
        out = ctx.world.execute(final.joints, case.target_cell, robot=ctx.robot)
        refined.status = out.status
        refined.volumetric_difference = float(out.volumetric_difference)
        refined.message = out.message
        if out.first_contact is not None:  # validated, yet PyBullet saw a contact
            blocker = out.first_contact.body
    else:
        if final.status == _core.PlanStatus.IkFailed:
            refined.status = "ik_failed"
        # every refused case names what blocked it: the demonstrator's word when it found no
        # way, else what the last plan hit
        last = res.rounds[-1].collision
        blocker = res.blocked_by or (final.collision.first.obstacle
                                     if final.status == _core.PlanStatus.Collision else "")
        refined.message = (f"not executed: blocked by {blocker or 'nothing named'}: {last}")
    refined.times["blocked_by"] = "" if refined.status == "success" else blocker
    return [unrefined, refined]


def hitl_cases(scenes: Sequence[str | Path], starts: int, seed: int, bundle_dir,
               cells: dict | None = None, clearance: float = DEFAULT_CLEARANCE,
               follow_guide: bool = True, skipped: list | None = None,
               search_shift_ratio: bool | None = None,
               starts_of: dict | None = None) -> list[Case]:
    """The cases of every scene: affected cells x `starts` starts (`starts_of[scene path]`
    where given: 1 for a generated scene). Cells that fail the scene check
    (:mod:`gco.scenecheck`) are skipped with a warning, their checks appended to `skipped` as
    (scene file name, CellCheck)."""
    from ..demos import load_demonstrations

    raw = load_demonstrations(bundle_dir)
    skills = {c: learn(d, c) for c, d in sorted(raw.items())}
    method = refined_method(follow_guide, search_shift_ratio)
    out: list[Case] = []
    plain = scene_obstacles(load_worksite())
    for scene in scenes:
        path = Path(scene)
        if not path.is_file():
            path = SCENES_DIR / str(scene)
        ws = load_worksite(path)
        robot = ws.robot()
        planner = _core.Planner(robot, ws.fcl_scene(robot, clearance=clearance))
        mine = scene_obstacles(ws) - plain
        listed = [tuple(c) for c in (cells or {}).get(path.name, ws.target_cells)]
        usable, bad = usable_cells(ws, listed, "target")
        if skipped is not None:
            skipped.extend((path.name, c) for c in bad)
        for cell in usable:
            choice = skill_choice(skills, ws, cell)
            skill = skills[choice.cell]
            _, target = ws.cell_target(*cell)
            ss = clear_starts(ws, cell, (starts_of or {}).get(str(scene), starts), seed,
                              planner=planner)
            hit = False
            for k, st in enumerate(ss):
                # Screened with the very plans the cases will run (same seed per start).
                p = planner.plan(skill.aligned, st, target,
                                 planner_options(UNREFINED, ws, seed * 100_003 + k))
                if p.status == _core.PlanStatus.Collision and p.collision.first.obstacle in mine:
                    hit = True
                    break
            if not hit:
                continue
            for k, st in enumerate(ss):
                out.append(Case(len(out), method, skill.cell, cell, st, seed * 100_003 + k,
                                scene=str(path), skill_choice=choice.as_dict()))
    return out


def _pairs(results: Sequence[Result]) -> list[tuple[Result, Result]]:
    """(unrefined, refined) of every case, in case order."""
    by_case: dict[int, dict[bool, Result]] = {}
    for r in results:
        by_case.setdefault(r.case.index, {})[r.case.method == UNREFINED] = r
    return [(d[True], d[False]) for _, d in sorted(by_case.items())]


def summarize_hitl(results: Sequence[Result]) -> dict:
    def block(ps):
        n = max(len(ps), 1)
        collided = [u for u, _ in ps if u.status in ("collided", "unable_to_pass")]
        rounds = [r.rounds for _, r in ps]
        # from the first refusal to a validated plan, with the expert demonstrating (s)
        waits = [r.times["refusal_to_plan_s"] for _, r in ps
                 if r.times.get("refusal_to_plan_s") is not None]
        # rho of the validated refined plans
        kept = [r.times["shift_ratio"] for _, r in ps if r.status == "success"
                and r.times.get("shift_ratio") is not None]
        return dict(
            cases=len(ps),
            cells=sorted({tuple(r.case.target_cell) for _, r in ps}),
            unrefined_collisions=len(collided),
            predicted_of_those=sum(u.predicted for u in collided),
            predicted_total=sum(u.predicted for u, _ in ps),
            unrefined_success=sum(u.status == "success" for u, _ in ps),
            refined_success=sum(r.status == "success" for _, r in ps),
            refined_success_rate=100.0 * sum(r.status == "success" for _, r in ps) / n,
            unrefined_success_rate=100.0 * sum(u.status == "success" for u, _ in ps) / n,
            rounds_mean=float(np.mean(rounds)) if ps else 0.0,
            rounds_max=max(rounds, default=0),
            rounds_histogram={str(k): sum(x == k for x in rounds)
                              for k in range(0, max(3, max(rounds, default=0)) + 1)},
            demonstrate_s_mean=float(np.mean([r.demonstrate_s for _, r in ps])) if ps else 0.0,
            refusal_to_plan_s_median=(float(np.median(waits)) if waits else None),
            refusal_to_plan_s_max=(float(np.max(waits)) if waits else None),
            shift_ratios={f"{k:g}": sum(1 for x in kept if x == k) for k in sorted(set(kept))},
            failures=[dict(scene=Path(r.case.scene).name, cell=list(r.case.target_cell),
                           case=r.case.index, status=r.status,
                           blocked_by=r.times.get("blocked_by", ""), message=r.message)
                      for _, r in ps if r.status != "success"],
        )

    pairs = _pairs(results)
    names = [Path(r.case.scene).name for _, r in pairs]
    scenes = {s: block([p for p, n in zip(pairs, names) if n == s]) for s in dict.fromkeys(names)}
    return dict(scenes=scenes, total=block(pairs))


def format_hitl(summary: dict) -> str:
    head = (f"{'scene':<20} {'cells':<8} {'cases':>5} {'PB coll':>7} {'predicted':>9} "
            f"{'ok unref':>8} {'ok refined':>10} {'rate %':>7} {'rounds 0/1/2/3..':>15} "
            f"{'demo s':>7} {'to plan s':>9}")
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
            f"{s['demonstrate_s_mean']:>7.1f} {_seconds(s['refusal_to_plan_s_median']):>9}")
    t = summary["total"]
    lines.append(f"to plan s: median seconds from the first refusal to a validated plan; rho of "
                 "the validated refined plans: "
                 + (", ".join(f"{k} x{v}" for k, v in t["shift_ratios"].items()) or "none"))
    for f in t["failures"]:
        lines.append(f"not refined: {f['scene'].replace('.toml', '')} cell {tuple(f['cell'])} "
                     f"case {f['case']}: {f['status']}, blocked by "
                     f"{f['blocked_by'] or 'nothing named'}")
    return "\n".join(lines)


def _seconds(v) -> str:
    return "-" if v is None else f"{v:.1f}"


def run_hitl(starts: int | None = None, seed: int = 0, jobs: int = 1, bundle_dir=None,
             out=None, scenes: Sequence[str] | None = None, quiet: bool = False,
             max_rounds: int = 3, shift_ratio: float = DEFAULT_SHIFT_RATIO,
             clearance: float = DEFAULT_CLEARANCE, expert_clearance: float = DEFAULT_CLEARANCE,
             follow_guide: bool = True, executor: str = "local",
             address: str | None = None, search_shift_ratio: bool | None = None,
             generated: int = 0, generated_dir=None) -> dict:
    """Runs the hitl experiment, prints the tables and writes --out JSON.

    `scenes` (default: the three bundled ones, unless `generated` is given) and `generated`
    obstacle scenes of `seed` (:func:`gco.obstacles.generate_scenes`, one case each), written
    to `generated_dir` (default: a temporary directory, removed after the run)."""
    import tempfile

    settings = Settings(bundle_dir=None if bundle_dir is None else str(bundle_dir),
                        clearance=clearance, expert_clearance=expert_clearance,
                        max_rounds=max_rounds, shift_ratio=shift_ratio, follow_guide=follow_guide)
    skipped: list = []
    scene_list = list(scenes or ([] if generated else HITL_SCENES))
    starts_of: dict = {}
    made: list = []
    with tempfile.TemporaryDirectory(prefix="gco-scenes-") as tmp:
        if generated:
            from ..obstacles import generate_scenes

            made = generate_scenes(generated, seed, generated_dir or tmp,
                                   bundle_dir=settings.bundle(), clearance=clearance)
            scene_list += [str(g.path) for g in made]
            starts_of = {str(g.path): 1 for g in made}
        return _run_hitl(scene_list, starts_of, made, starts, seed, jobs, out, quiet, settings,
                         skipped, search_shift_ratio, executor, address)


def _run_hitl(scene_list, starts_of, made, starts, seed, jobs, out, quiet, settings, skipped,
              search_shift_ratio, executor, address) -> dict:
    max_rounds, shift_ratio = settings.max_rounds, settings.shift_ratio
    clearance, expert_clearance = settings.clearance, settings.expert_clearance
    follow_guide = settings.follow_guide
    cases = hitl_cases(scene_list, starts or 10, seed, settings.bundle(),
                       clearance=clearance, follow_guide=follow_guide, skipped=skipped,
                       search_shift_ratio=search_shift_ratio, starts_of=starts_of)
    if not cases:
        raise ValueError("no target cell of the given scenes is affected by their obstacles")
    progress = None if quiet else Progress("hitl")
    t0 = time.perf_counter()
    results = run_cases(run_hitl_case, cases, settings, jobs, progress, chunksize=1,
                        executor=executor, address=address)
    summary = summarize_hitl(results)
    methods = summarize(results)
    if not quiet:
        print(format_hitl(summary))
        print()
        print(format_table("hitl", methods))
        print(f"({len(cases)} cases in {time.perf_counter() - t0:.0f} s)")
    data = {"experiment": "hitl", "seed": seed, "max_rounds": max_rounds, "clearance": clearance,
            "expert_clearance": expert_clearance,
            "shift_ratio": shift_ratio, "follow_guide": follow_guide,
            "search_shift_ratio": searches_shift_ratio(cases[0].method, follow_guide),
            "generated": [g.as_dict() for g in made], "hitl": summary,
            "methods": methods,
            "skipped_cells": {"count": len(skipped),
                              "cells": [dict(c.as_dict(), scene=name) for name, c in skipped]},
            "cases": [r.as_dict() for r in results]}
    if out:
        write_json(out, data)
    return data
