"""The paper's experiments (Tables 1-3): Python orchestrates, the C++ core plans.

Each case is planned by :class:`gco.Planner` (encoding to IK, timed in C++) and executed in
the PyBullet worksite, whose outcome classes are Table 1's. Starts and targets come from the
seeded samplers of :mod:`gco.starts`, separate from the expert's stream (see :mod:`gco.expert`).

- ``phase1``: the 3 bundled cylinders x 50 starts sampled on each first cross-section,
  methods GC and GCO (one critical orientation, and every near-plane waypoint).
- ``table2``: GCO with 1, 10, 100, 204 critical orientations, every near-plane waypoint and
  every section, on the phase-1 cases.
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
from ..skill import learn_bundle, nearest_skill, planner_options
from ..starts import phase1_starts, phase2_starts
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

FAILURE_CLASSES = ("collided", "unable_to_pass", "exceeded_threshold", "ik_failed")

# Method names of the tables: GC, GCT, GCOT, and GCO-<k> with k = 1 (the paper's single
# critical orientation), a number of near-plane waypoints, "near" (all of them) or "every"
# (every section). GCOT uses every near-plane waypoint.
PHASE1_METHODS = ("GC", "GCO-1", "GCO-near")
TABLE2_METHODS = ("GCO-1", "GCO-10", "GCO-100", "GCO-204", "GCO-near", "GCO-every")
PHASE2_METHODS = ("GCT", "GCOT")


# ------------------------------------------------------------------------------- cases
def phase1_cases(skills: dict, methods: Iterable[str], starts: int = 50, seed: int = 0) -> list[Case]:
    cases: list[Case] = []
    for cell, skill in sorted(skills.items()):
        for k, start in enumerate(phase1_starts(skill, starts, seed)):
            for m in methods:
                cases.append(Case(len(cases), m, cell, cell, start, seed * 100_003 + k))
    return cases


def phase2_cases(skills: dict, worksite, methods: Iterable[str], starts: int = 10,
                 seed: int = 0, targets: Sequence[tuple[int, int]] | None = None) -> list[Case]:
    targets = list(targets or worksite.target_cells)
    used = set(skills)
    for t in targets:
        if tuple(t) in used:
            raise ValueError(f"target cell {tuple(t)} was used by a demonstration")
    cases: list[Case] = []
    for cell in targets:
        skill = nearest_skill(skills, worksite, cell)
        for k, start in enumerate(phase2_starts(worksite, tuple(cell), starts, seed)):
            for m in methods:
                cases.append(Case(len(cases), m, skill.cell, tuple(cell), start, seed * 100_003 + k))
    return cases




# ------------------------------------------------------------------------------- running
def predicted_collision(plan) -> str:
    """What the FCL validation predicted for a plan ("" when nothing)."""
    if plan.status != _core.PlanStatus.Collision:
        return ""
    c = plan.collision.first
    return f"{c.body} hit {c.obstacle} at waypoint {c.waypoint}"


def plan_and_execute(case: Case, ctx, execute: bool = True) -> Result:
    """Plans one case with the context's planner and executes it in its PyBullet world (a plan
    predicted to collide too; one whose IK failed is not executed)."""
    ws = ctx.worksite
    skill = ctx.skills[case.skill_cell]
    _, target_tool = ws.cell_target(*case.target_cell)
    options = planner_options(case.method, ws, case.seed)
    plan = ctx.planner.plan(skill.aligned, case.start, target_tool, options)
    times = plan.times.as_dict()
    result = Result(case, "ik_failed", str(plan.status.name), times["plan_ms"], times,
                    predicted_collision=predicted_collision(plan))
    if plan.status == _core.PlanStatus.IkFailed:
        result.message = f"IK failed at waypoint {plan.first_ik_failure}"
        return result
    if not execute:
        result.status = "planned"
        return result
    outcome = ctx.world.execute(plan.joints, case.target_cell, robot=ctx.robot)
    result.status = outcome.status
    result.volumetric_difference = float(outcome.volumetric_difference)
    result.message = outcome.message
    return result


def run_table_case(case: Case, settings: Settings) -> list[Result]:
    """The case function of the tables: plan, execute (see :func:`plan_and_execute`)."""
    return [plan_and_execute(case, context(case, settings), settings.execute)]


def run_case(case: Case, scene_path=None, bundle_dir=None, execute: bool = True) -> Result:
    """Plans one case and executes it in PyBullet (in this process)."""
    settings = Settings(scene_path=None if scene_path is None else str(scene_path),
                        bundle_dir=None if bundle_dir is None else str(bundle_dir),
                        execute=execute)
    return run_table_case(case, settings)[0]


# ------------------------------------------------------------------------------- reporting
def summarize(results: Sequence[Result]) -> dict:
    """Per method: cases, success, failures by class, success_rate (%), median/mean plan ms."""
    out: dict[str, dict] = {}
    for method in dict.fromkeys(r.case.method for r in results):
        rs = [r for r in results if r.case.method == method]
        ms = np.array([r.plan_ms for r in rs], float)
        failures = {k: sum(r.status == k for r in rs) for k in FAILURE_CLASSES}
        success = sum(r.status == "success" for r in rs)
        out[method] = dict(cases=len(rs), success=success, failures=failures,
                           success_rate=100.0 * success / len(rs) if rs else 0.0,
                           median_plan_ms=float(np.median(ms)) if len(ms) else float("nan"),
                           mean_plan_ms=float(np.mean(ms)) if len(ms) else float("nan"))
    return out


def format_table(name: str, summary: dict) -> str:
    """The paper's layout, ours beside the paper's figures (labelled as reported)."""
    paper = PAPER.get(name, {})
    head = (f"{'method':<10} {'success':>7} {'collided':>8} {'no pass':>7} {'> thr':>5} "
            f"{'IK fail':>7} {'rate %':>7} {'median ms':>10} {'mean ms':>9} | paper (reported)")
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
        lines.append(f"{method:<10} {s['success']:>7} {f['collided']:>8} {f['unable_to_pass']:>7} "
                     f"{f['exceeded_threshold']:>5} {f['ik_failed']:>7} {s['success_rate']:>7.1f} "
                     f"{s['median_plan_ms']:>10.2f} {s['mean_plan_ms']:>9.2f} | {ref}")
    for method, p in paper.items():
        if method not in summary:
            rate = f"{p['success_rate']:.1f} %"
            lines.append(f"{method:<10} {'':>7} {'':>8} {'':>7} {'':>5} {'':>7} {'':>7} "
                         f"{'':>10} {'':>9} | {p.get('success', '')} ok, {rate} (reported only)")
    return "\n".join(lines)


def run_experiment(name: str, starts: int | None = None, seed: int = 0, jobs: int = 1,
                   scene_path=None, bundle_dir=None, out: str | Path | None = None,
                   methods: Sequence[str] | None = None, quiet: bool = False) -> dict:
    """Runs phase1 / table2 / phase2, prints the table and writes --out JSON."""
    from ..worksite import load_worksite

    settings = Settings(scene_path=None if scene_path is None else str(scene_path),
                        bundle_dir=None if bundle_dir is None else str(bundle_dir))
    worksite = load_worksite(scene_path)
    skills = learn_bundle(settings.bundle())
    if name == "phase1":
        cases = phase1_cases(skills, methods or PHASE1_METHODS, starts or 50, seed)
    elif name == "table2":
        cases = phase1_cases(skills, methods or TABLE2_METHODS, starts or 50, seed)
    elif name == "phase2":
        cases = phase2_cases(skills, worksite, methods or PHASE2_METHODS, starts or 10, seed)
    else:
        raise ValueError(f"unknown experiment '{name}' (phase1, table2, phase2)")
    progress = None if quiet else Progress(name)
    results = run_cases(run_table_case, cases, settings, jobs, progress)
    summary = summarize(results)
    if not quiet:
        print(format_table(name, summary))
    data = {"experiment": name, "seed": seed, "methods": summary,
            "paper": PAPER.get(name, {}), "cases": [r.as_dict() for r in results]}
    if out:
        write_json(out, data)
    return data
