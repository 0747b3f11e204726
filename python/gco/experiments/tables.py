"""The paper's experiments (Tables 1-3): Python orchestrates, the C++ core plans.

Each case is planned by :class:`gco.Planner` (encoding to IK, timed in C++) and executed in
the PyBullet worksite, whose outcome classes are Table 1's. Starts and targets come from the
seeded samplers of :mod:`gco.starts`, separate from the expert's stream (see :mod:`gco.expert`).

- ``phase1``: the 3 bundled cylinders x 50 starts sampled on each first cross-section,
  methods GC and GCO (one critical orientation, and every near-plane waypoint).
- ``table2``: GCO with 1, 10, 100, 204 critical orientations spread evenly (``GCO-<k>``) and
  placed adaptively (``GCO-<k>-adaptive``), every near-plane waypoint and every section, on the
  phase-1 cases; each k also as a fraction of the near-plane set.
- ``phase2``: 10 starts outside the cylinder x 10 target cells no demonstration used,
  methods GCT and GCOT.
- ``hitl``: obstacle scenes, collisions predicted before execution, refinement
  (:mod:`gco.experiments.hitl`).

Every experiment runs its cases through :func:`gco.experiments.runner.run_cases`, with one
:class:`~gco.experiments.records.Case` and one :class:`~gco.experiments.records.Result`
record.
"""

from __future__ import annotations

from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from .. import _core
from ..atomic import write_json
from ..scenecheck import skipped_record, usable_cells
from ..skill import learn_bundle, planner_options, skill_choice
from ..starts import case_seed, phase1_starts, phase2_starts
from .records import Case, Result
from .runner import Progress, Settings, context, run_cases

# The paper's figures, as reported (Liang et al. 2021, Tables 1-3). CTRL is the visual RL of
# Liang et al. 2020a, not reproduced here.
PAPER = {
    "phase1": {
        "GCO-1": dict(success=113, failure=37, success_rate=75.3, failures={"collided": 37}),
        # The paper's multiple critical orientations: 204, every near-plane waypoint there.
        "GCO-near": dict(success=147, failure=3, success_rate=98.0, failures={"collided": 3}),
        "GC": dict(success=24, failure=126, success_rate=16.0,
                   failures={"unable_to_pass": 103, "exceeded_threshold": 23}),
        "CTRL": dict(success=107, failure=43, success_rate=71.3,
                     failures={"unable_to_pass": 23, "exceeded_threshold": 8}),
    },
    "table2": {
        "GCO-1": dict(mean_plan_ms=11250.0, failure=37, success_rate=75.3),
        "GCO-10": dict(mean_plan_ms=19630.0, failure=33, success_rate=78.0),
        "GCO-100": dict(mean_plan_ms=65470.0, failure=19, success_rate=87.3),
        "GCO-204": dict(mean_plan_ms=184910.0, failure=3, success_rate=98.0),
    },
    "phase2": {
        "GCOT": dict(success=82, failure=18, success_rate=82.0, failures={"collided": 18}),
        "GCT": dict(success=3, failure=97, success_rate=3.0, failures={"unable_to_pass": 97}),
        "CTRL": dict(success=66, failure=34, success_rate=66.0,
                     failures={"unable_to_pass": 24, "exceeded_threshold": 10}),
    },
}

FAILURE_CLASSES = ("collided", "unable_to_pass", "exceeded_threshold", "ik_failed", "hit_robot",
                   "no_transfer")

# Method names of the tables: GC, GCT, GCOT, and GCO-<k> with k = 1 (the paper's single
# critical orientation), a number of near-plane waypoints, "near" (all of them) or "every"
# (every section). GCOT uses every near-plane waypoint.
PHASE1_METHODS = ("GC", "GCO-1", "GCO-near")
TABLE2_METHODS = ("GCO-1", "GCO-10", "GCO-100", "GCO-204",
                  "GCO-1-adaptive", "GCO-10-adaptive", "GCO-100-adaptive", "GCO-204-adaptive",
                  "GCO-near", "GCO-every")
PHASE2_METHODS = ("GCT", "GCOT")


# ------------------------------------------------------------------------------- cases
def _start_checker(worksite):
    """The worksite (default: the default one) and a planner on it that checks starts."""
    from ..worksite import load_worksite

    worksite = worksite or load_worksite()
    robot = worksite.robot()
    return worksite, _core.Planner(robot, worksite.fcl_scene(robot))


def phase1_cases(skills: dict, methods: Iterable[str], starts: int = 50, seed: int = 0,
                 planner=None, worksite=None, rejected: list | None = None) -> list[Case]:
    """Only physically possible starts (checked by `planner`, default: one on `worksite`, default:
    the default worksite); the rejected draws go to `rejected`."""
    if planner is None:
        worksite, planner = _start_checker(worksite)
    cases: list[Case] = []
    for cell, skill in sorted(skills.items()):
        drawn = phase1_starts(skill, starts, seed, planner, worksite)
        if rejected is not None:
            rejected.extend(drawn.rejections)
        for k, start in enumerate(drawn):
            for m in methods:
                cases.append(Case(len(cases), m, cell, cell, start, case_seed(seed, k)))
    return cases


def phase2_cases(skills: dict, worksite, methods: Iterable[str], starts: int = 10,
                 seed: int = 0, targets: Sequence[tuple[int, int]] | None = None,
                 planner=None, rejected: list | None = None) -> list[Case]:
    if planner is None:
        worksite, planner = _start_checker(worksite)
    targets = list(worksite.target_cells if targets is None else targets)
    used = set(skills)
    for t in targets:
        if tuple(t) in used:
            raise ValueError(f"target cell {tuple(t)} was used by a demonstration")
    cases: list[Case] = []
    for cell in targets:
        choice = skill_choice(skills, worksite, cell)
        drawn = phase2_starts(worksite, tuple(cell), starts, seed, planner=planner)
        if rejected is not None:
            rejected.extend(drawn.rejections)
        for k, start in enumerate(drawn):
            for m in methods:
                cases.append(Case(len(cases), m, choice.cell, tuple(cell), start,
                                  case_seed(seed, k), skill_choice=choice.as_dict()))
    return cases




# ------------------------------------------------------------------------------- running
def predicted_collision(plan) -> str:
    """What the FCL validation predicted for a plan ("" when nothing)."""
    if plan.status != _core.PlanStatus.Collision:
        return ""
    c = plan.collision.first
    return f"{c.body} hit {c.obstacle} ({c.kind}) at waypoint {c.waypoint}"


def _near_plane_count(plan, options) -> int:
    """Waypoints of the plan within the component's half diagonal of the installation plane."""
    n = np.asarray(options.plane_normal, float)
    n = n / np.linalg.norm(n)
    z = np.asarray(plan.poses)[:, :3] @ n
    h = float(np.dot(options.plane_point, n))
    return int(np.count_nonzero(np.abs(z - h) <= options.component_half_diagonal))


def plan_and_execute(case: Case, ctx, execute: bool = True, skills: dict | None = None,
                     adjust=None, method: str | None = None, target_tool=None,
                     planner=None, cycle: bool = False) -> Result:
    """Plans one case with the context's planner and executes it in its PyBullet world (a plan
    predicted to collide too; one whose IK failed is not executed). `skills` replaces the
    context's, `adjust(options)` changes the method's planner options, and a method name may
    end in ``/<setting>`` (the robustness experiment's variants of one method); `method`
    (default: the case's), `target_tool` (default: the drawn cell's) and `planner` (default:
    the context's) replace the case's. With `cycle` and a scene with a [feed], the whole cycle
    around a validated plan (gco.cycle: feed, OMPL transfers, release, retract) is planned and
    executed; a cycle that cannot be planned is the outcome ``no_transfer``."""
    ws = ctx.worksite
    skill = (skills if skills is not None else ctx.skills)[case.skill_cell]
    if target_tool is None:
        _, target_tool = ws.cell_target(*case.target_cell)
    options = planner_options((method or case.method).partition("/")[0], ws, case.seed)
    if adjust is not None:
        adjust(options)
    plan = (planner or ctx.planner).plan(skill.aligned, case.start, target_tool, options)
    times = plan.times.as_dict()
    if options.policy == _core.CriticalPolicy.NearPlane and options.k > 0:
        # k as a count and as a fraction of this plan's near-plane set (the bundles differ).
        near = _near_plane_count(plan, options)
        times["critical"] = len(plan.critical_indices)
        times["critical_fraction"] = len(plan.critical_indices) / near if near else float("nan")
    result = Result(case, "ik_failed", str(plan.status.name), times["plan_ms"], times,
                    predicted_collision=predicted_collision(plan))
    if plan.status == _core.PlanStatus.IkFailed:
        result.message = f"IK failed at waypoint {plan.first_ik_failure}"
        return result
    if not execute:
        result.status = "planned"
        return result
    if cycle and ws.feed is not None and plan.status == _core.PlanStatus.Ok:
        # a plan validation refused is never run as a cycle: it is executed alone, to see how
        # it fails (Table 1's classes)
        from ..cycle import CycleFailed, cycle_trajectory, execution_events, plan_cycle
        from ..timing import limits_of

        try:
            c = plan_cycle(ws, ctx.robot, np.asarray(plan.joints), case.target_cell,
                           seed=case.seed)
        except CycleFailed as exc:
            result.status, result.message = "no_transfer", str(exc)
            return result
        tr, durations = cycle_trajectory(c, limits_of(ws.urdf, ctx.robot))
        for name in ("transfer_in", "transfer_out"):
            t = c.transfers[name]
            times[f"{name}_ms"] = t.planning_ms + t.simplify_ms
        times["cycle_s"] = tr.duration
        outcome = ctx.world.execute(tr.positions, case.target_cell, times=tr.time,
                                    robot=ctx.robot, **execution_events(ws, tr))
    else:
        outcome = ctx.world.execute(plan.joints, case.target_cell, robot=ctx.robot)
    result.status = outcome.status
    result.volumetric_difference = float(outcome.volumetric_difference)
    result.message = outcome.message
    return result


def run_table_case(case: Case, settings: Settings) -> list[Result]:
    """The case function of the tables: plan, execute (see :func:`plan_and_execute`)."""
    return [plan_and_execute(case, context(case, settings), settings.execute,
                             cycle=settings.cycle)]


def run_case(case: Case, scene_path=None, bundle_dir=None, execute: bool = True) -> Result:
    """Plans one case and executes it in PyBullet (in this process)."""
    settings = Settings(scene_path=None if scene_path is None else str(scene_path),
                        bundle_dir=None if bundle_dir is None else str(bundle_dir),
                        execute=execute)
    return run_table_case(case, settings)[0]


# ------------------------------------------------------------------------------- reporting
def summarize(results: Sequence[Result]) -> dict:
    """Per method: cases, success, failures by class, success_rate (%), median/mean plan ms,
    and median validation ms (tube check + sweep) beside it: the time to a validated plan."""
    out: dict[str, dict] = {}
    for method in dict.fromkeys(r.case.method for r in results):
        rs = [r for r in results if r.case.method == method]
        ms = np.array([r.plan_ms for r in rs], float)
        vs = np.array([r.times.get("validation_ms", np.nan) for r in rs], float)
        failures = {k: sum(r.status == k for r in rs) for k in FAILURE_CLASSES}
        success = sum(r.status == "success" for r in rs)
        out[method] = dict(cases=len(rs), success=success, failures=failures,
                           success_rate=100.0 * success / len(rs) if rs else 0.0,
                           median_plan_ms=float(np.median(ms)) if len(ms) else float("nan"),
                           mean_plan_ms=float(np.mean(ms)) if len(ms) else float("nan"),
                           median_validation_ms=float(np.median(vs)) if len(vs) else float("nan"))
        cycles = [r.times["cycle_s"] for r in rs if "cycle_s" in r.times]
        if cycles:  # phase 2 executes whole cycles
            transfers = [r.times[k] for r in rs for k in ("transfer_in_ms", "transfer_out_ms")
                         if k in r.times]
            out[method]["median_cycle_s"] = float(np.median(cycles))
            out[method]["median_transfer_ms"] = float(np.median(transfers))
        critical = [r.times.get("critical_fraction") for r in rs if "critical_fraction" in r.times]
        if critical:
            out[method]["median_critical"] = float(np.median([r.times["critical"] for r in rs]))
            out[method]["median_critical_fraction"] = float(np.median(critical))
    return out


def format_table(name: str, summary: dict) -> str:
    """The paper's layout, ours beside the paper's figures (labelled as reported)."""
    paper = PAPER.get(name, {})
    head = (f"{'method':<16} {'success':>7} {'collided':>8} {'no pass':>7} {'> thr':>5} "
            f"{'IK fail':>7} {'robot':>5} {'rate %':>7} {'plan ms':>8} {'valid. ms':>9} "
            f"{'k / near':>9} | paper (reported)")
    lines = [f"{name}", head, "-" * len(head)]
    for method, s in summary.items():
        f = s["failures"]
        p = paper.get(method)
        ref = ""
        if p:
            parts = []
            if "success" in p:
                parts.append(f"{p['success']} ok")
            parts.append(f"{p['success_rate']:.1f} %")
            if "mean_plan_ms" in p:
                parts.append(f"{p['mean_plan_ms'] / 1000:.2f} s")
            ref = ", ".join(parts)
        frac = s.get("median_critical_fraction")
        frac = f"{100 * frac:.1f} %" if frac is not None else ""
        lines.append(f"{method:<16} {s['success']:>7} {f['collided']:>8} {f['unable_to_pass']:>7} "
                     f"{f['exceeded_threshold']:>5} {f['ik_failed']:>7} {f['hit_robot']:>5} "
                     f"{s['success_rate']:>7.1f} {s['median_plan_ms']:>8.2f} "
                     f"{s['median_validation_ms']:>9.2f} {frac:>9} | {ref}")
    for method, s in summary.items():
        if "median_cycle_s" in s:
            lines.append(f"  {method}: whole cycles executed (feed, transfers, skill, release, "
                         f"retract), median {s['median_cycle_s']:.1f} s a cycle, transfers "
                         f"planned in {s['median_transfer_ms']:.0f} ms (median); "
                         f"{s['failures']['no_transfer']} without a transfer")
    for method, p in paper.items():
        if method not in summary:
            rate = f"{p['success_rate']:.1f} %"
            lines.append(f"{method:<16} {'':>7} {'':>8} {'':>7} {'':>5} {'':>7} {'':>5} {'':>7} "
                         f"{'':>8} {'':>9} {'':>9} | {p.get('success', '')} ok, {rate} (reported only)")
    return "\n".join(lines)


def run_experiment(name: str, starts: int | None = None, seed: int = 0, jobs: int = 1,
                   scene_path=None, bundle_dir=None, out: str | Path | None = None,
                   methods: Sequence[str] | None = None, quiet: bool = False,
                   executor: str = "local", address: str | None = None) -> dict:
    """Runs phase1 / table2 / phase2, prints the table and writes --out JSON (cases run by
    `executor`, see :func:`gco.experiments.runner.run_cases`)."""
    from ..worksite import load_worksite

    # Phase 2 (new starts and targets, as a cell runs) executes the whole cycle.
    settings = Settings(scene_path=None if scene_path is None else str(scene_path),
                        bundle_dir=None if bundle_dir is None else str(bundle_dir),
                        cycle=name == "phase2")
    worksite = load_worksite(scene_path)
    skills = learn_bundle(settings.bundle(), urdf=worksite.urdf)
    robot = worksite.robot()
    planner = _core.Planner(robot, worksite.fcl_scene(robot))
    rejected: list[str] = []
    if name not in ("phase1", "table2", "phase2"):
        raise ValueError(f"unknown experiment '{name}' (phase1, table2, phase2)")
    # Cells the robot cannot seat a tile in or start under (gco check-scene) are skipped with
    # a warning and counted, rather than failing mid-run.
    if name == "phase2":
        targets, skipped = usable_cells(worksite, worksite.target_cells, "target")
    else:
        kept, skipped = usable_cells(worksite, sorted(skills), "demonstration")
        skills = {c: skills[c] for c in kept}
    if name == "phase1":
        cases = phase1_cases(skills, methods or PHASE1_METHODS, starts or 50, seed, planner,
                             worksite, rejected)
    elif name == "table2":
        cases = phase1_cases(skills, methods or TABLE2_METHODS, starts or 50, seed, planner,
                             worksite, rejected)
    else:
        cases = phase2_cases(skills, worksite, methods or PHASE2_METHODS, starts or 10, seed,
                             targets=targets, planner=planner, rejected=rejected)
    if not cases:
        raise RuntimeError(f"{name}: every cell failed the scene check (gco check-scene "
                           f"{worksite.path.name}), nothing to run")
    progress = None if quiet else Progress(name)
    results = run_cases(run_table_case, cases, settings, jobs, progress, executor=executor,
                        address=address)
    summary = summarize(results)
    if not quiet:
        print(format_table(name, summary))
        print(f"starts: {len(rejected)} draws rejected as physically impossible (out of reach, "
              f"the tile in the robot or the robot in itself at the start), redrawn")
    data = {"experiment": name, "seed": seed, "methods": summary,
            "rejected_starts": {"count": len(rejected), "reasons": rejected},
            "skipped_cells": skipped_record(skipped),
            "paper": PAPER.get(name, {}), "cases": [r.as_dict() for r in results]}
    if out:
        write_json(out, data)
    return data
