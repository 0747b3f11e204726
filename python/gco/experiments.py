"""The paper's experiments (Tables 1-3): Python orchestrates, the C++ core plans.

Each case is planned by :class:`gco.Planner` (encoding to IK, timed in C++) and executed in
the PyBullet worksite, whose outcome classes are Table 1's. Starts and targets come from this
module's own seeded samplers, separate from the expert's stream (see :mod:`gco.expert`).

- ``phase1``: the 3 bundled cylinders x 50 starts sampled on each first cross-section,
  methods GC and GCO (one critical orientation, and every near-plane waypoint).
- ``table2``: GCO with 1, 10, 100, 204 critical orientations, every near-plane waypoint and
  every section, on the phase-1 cases.
- ``phase2``: 10 starts outside the cylinder x 10 target cells no demonstration used,
  methods GCT and GCOT.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable, Iterable, Sequence

import numpy as np

from . import _core
from .atomic import write_json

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

EXPERIMENT_STREAM = 0x6578_7074  # "expt": spawn key of the experiments' samplers


def planner_options(method: str, worksite, seed: int = 0) -> "_core.PlannerOptions":
    """PlannerOptions for a table's method name (see PHASE1_METHODS and friends)."""
    base, _, variant = method.partition("-")
    if base not in ("GC", "GCO", "GCT", "GCOT"):
        raise ValueError(f"unknown method '{method}'")
    o = _core.PlannerOptions(method=base, seed=int(seed))
    o.plane_point = [0.0, 0.0, worksite.plane_height]
    o.plane_normal = [0.0, 0.0, 1.0]
    # Half the largest diagonal of the tile's bounding box (the paper's near-plane rule).
    o.component_half_diagonal = float(np.linalg.norm(worksite.tile_size)) / 2.0
    o.insertion_window = INSERTION_WINDOW
    if base in ("GCO", "GCOT"):
        variant = variant or ("near" if base == "GCOT" else "1")
        if variant == "1":
            o.policy = _core.CriticalPolicy.Single
        elif variant == "near":
            o.policy = _core.CriticalPolicy.NearPlane
        elif variant == "every":
            o.policy = _core.CriticalPolicy.EverySection
        elif variant.isdigit():
            o.policy = _core.CriticalPolicy.NearPlane
            o.k = int(variant)
        else:
            raise ValueError(f"unknown critical-orientation variant in '{method}'")
    elif variant:
        raise ValueError(f"method '{method}' takes no variant")
    return o


# Demos all end at the seated pose (the last sections collapse) and start apart: the
# insertion point is searched in the middle 90% of the sections.
INSERTION_WINDOW = (0.05, 0.95)


# ------------------------------------------------------------------------------- skills
@dataclass
class Skill:
    """What is learnt from the demonstrations of one target cell."""

    cell: tuple[int, int]
    aligned: "_core.AlignedSet"
    cylinder: "_core.GeneralizedCylinder"
    report: object = None


def learn(demonstrations: Sequence["_core.Demonstration"], cell: tuple[int, int],
          options: "_core.PreprocessOptions | None" = None) -> Skill:
    """Preprocess (RDP, resampling, DTW) and encode the cylinder of one cell's demos."""
    pre = _core.preprocess(list(demonstrations), options or _core.PreprocessOptions())
    gc = _core.GeneralizedCylinder.encode(pre.aligned)
    return Skill(tuple(cell), pre.aligned, gc, pre.report)


def load_demonstrations(bundle: str | Path) -> dict[tuple[int, int], list]:
    """The demonstrations of an NPZ bundle (or of a directory's demos.npz), by target cell."""
    from .demos import load_bundle

    path = Path(bundle)
    b = load_bundle(path / "demos.npz" if path.is_dir() else path)
    return {cell: b.for_cell(cell) for cell in b.target_cells}


def learn_bundle(bundle: str | Path) -> dict[tuple[int, int], Skill]:
    """One skill per target cell of a demonstration bundle (gco.demos format)."""
    return {cell: learn(demos, cell) for cell, demos in sorted(load_demonstrations(bundle).items())}


def nearest_skill(skills: dict[tuple[int, int], Skill], worksite, cell) -> Skill:
    """The skill to adapt for a target cell: the demonstration cell on the same side of the
    robot (Worksite.demonstration_cell_for), since the tile is tilted toward the robot."""
    demo_cell = worksite.demonstration_cell_for(*cell)
    if demo_cell not in skills:
        raise ValueError(f"no demonstrations for cell {demo_cell} (needed for target {tuple(cell)})")
    return skills[demo_cell]


# ------------------------------------------------------------------------------- cases
@dataclass
class Case:
    """One planning + execution case."""

    index: int
    method: str
    skill_cell: tuple[int, int]
    target_cell: tuple[int, int]
    start: np.ndarray          # tool0 pose (7,)
    seed: int

    def as_dict(self) -> dict:
        d = asdict(self)
        d["start"] = [float(v) for v in self.start]
        return d


def _rng(seed: int, *key: int) -> np.random.Generator:
    ss = np.random.SeedSequence(entropy=[int(seed), *map(int, key)], spawn_key=(EXPERIMENT_STREAM,))
    return np.random.Generator(np.random.PCG64(ss))


def phase1_starts(skill: Skill, count: int, seed: int) -> list[np.ndarray]:
    """`count` start poses sampled uniformly on the first cross-section of the skill's
    cylinder, oriented as the demonstrations' average there."""
    rng = _rng(seed, 1, *skill.cell)
    q0 = _core.average_quaternion(np.asarray(skill.aligned.orientations)[:, 0, :])
    out = []
    for _ in range(count):
        p = skill.cylinder.sample(0, int(rng.integers(0, 2**63)))
        out.append(np.concatenate([p, q0]))
    return out


def phase2_starts(worksite, cell: tuple[int, int], count: int, seed: int,
                  cylinder=None) -> list[np.ndarray]:
    """`count` start poses outside the cylinder: the tile level under the grid, 0.35-0.60 m
    from the target cell centre (horizontally, on the robot's side, within ±50°), its top
    0.35-0.60 m under the grid plane, yawed within ±20°. These lie beyond the expert's start
    region (0.10-0.30 m, 0.26-0.34 m) by construction."""
    rng = _rng(seed, 2, *cell)
    c = worksite.cell_center(*cell)
    toward = np.asarray(worksite.base_pose[:2], float) - c[:2]
    heading = math.atan2(toward[1], toward[0])
    out = []
    while len(out) < count:
        a = heading + math.radians(rng.uniform(-50.0, 50.0))
        r = rng.uniform(0.35, 0.60)
        depth = rng.uniform(0.35, 0.60)
        p = np.array([c[0] + r * math.cos(a), c[1] + r * math.sin(a),
                      worksite.plane_height - depth - float(worksite.tile_size[2])])
        if cylinder is not None and cylinder.contains(p):
            continue
        yaw = math.radians(rng.uniform(-20.0, 20.0))
        out.append(np.concatenate([p, [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]]))
    return out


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
@dataclass
class Result:
    case: Case
    status: str
    plan_status: str
    plan_ms: float
    times: dict
    volumetric_difference: float = float("nan")
    message: str = ""
    predicted_collision: str = ""

    def as_dict(self) -> dict:
        d = {k: v for k, v in asdict(self).items() if k != "case"}
        d["case"] = self.case.as_dict()
        return d


class _Context:
    """Per-process state: the worksite, its robot and FCL scene, the planner, the skills and
    one PyBullet world, reused across cases."""

    def __init__(self, scene_path, bundle_dir):
        from .sim import World
        from .worksite import load_worksite

        self.worksite = load_worksite(scene_path)
        self.robot = self.worksite.robot()
        self.planner = _core.Planner(self.robot, self.worksite.fcl_scene(self.robot))
        self.skills = learn_bundle(bundle_dir)
        self.world = World(self.worksite)


_CONTEXT: _Context | None = None
_CONTEXT_KEY = None


def _context(scene_path, bundle_dir) -> _Context:
    global _CONTEXT, _CONTEXT_KEY
    key = (str(scene_path), str(bundle_dir))
    if _CONTEXT is None or _CONTEXT_KEY != key:
        _CONTEXT = _Context(scene_path, bundle_dir)
        _CONTEXT_KEY = key
    return _CONTEXT


def run_case(case: Case, scene_path=None, bundle_dir=None, execute: bool = True) -> Result:
    """Plans one case and executes it in PyBullet."""
    ctx = _context(scene_path, bundle_dir or default_bundle())
    ws = ctx.worksite
    skill = ctx.skills[case.skill_cell]
    _, target_tool = ws.cell_target(*case.target_cell)
    options = planner_options(case.method, ws, case.seed)
    plan = ctx.planner.plan(skill.aligned, case.start, target_tool, options)
    times = plan.times.as_dict()
    predicted = ""
    if plan.status == _core.PlanStatus.Collision:
        c = plan.collision.first
        predicted = f"{c.body} hit {c.obstacle} at waypoint {c.waypoint}"
    result = Result(case, "ik_failed", str(plan.status.name), times["plan_ms"], times,
                    predicted_collision=predicted)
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


def _run_star(args):
    case, scene_path, bundle_dir = args
    return run_case(case, scene_path, bundle_dir)


def run_cases(cases: Sequence[Case], jobs: int = 1, scene_path=None, bundle_dir=None,
              progress: Callable[[int, int], None] | None = None) -> list[Result]:
    """Runs cases, in `jobs` processes when > 1 (each with its own PyBullet world)."""
    bundle_dir = bundle_dir or default_bundle()
    args = [(c, scene_path, bundle_dir) for c in cases]
    results: list[Result] = []
    if jobs <= 1:
        for i, a in enumerate(args):
            results.append(_run_star(a))
            if progress:
                progress(i + 1, len(args))
        return results
    import multiprocessing as mp

    with mp.get_context("spawn").Pool(jobs) as pool:
        for i, r in enumerate(pool.imap(_run_star, args, chunksize=2)):
            results.append(r)
            if progress:
                progress(i + 1, len(args))
    return results


def default_bundle() -> Path:
    here = Path(__file__).resolve().parent
    installed = here / "data" / "demos"
    return installed if installed.is_dir() else here.parents[1] / "data" / "demos"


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


def write_json_atomic(path: str | Path, data) -> None:
    write_json(path, data)


class Progress:
    """A one-line progress bar on stderr."""

    def __init__(self, label: str, stream=sys.stderr):
        self.label = label
        self.stream = stream
        self.t0 = time.perf_counter()

    def __call__(self, done: int, total: int) -> None:
        width = 30
        filled = int(width * done / max(total, 1))
        rate = done / max(time.perf_counter() - self.t0, 1e-9)
        eta = (total - done) / rate if rate > 0 else 0
        self.stream.write(f"\r{self.label} [{'#' * filled}{'.' * (width - filled)}] "
                          f"{done}/{total}  eta {eta:5.0f} s")
        if done == total:
            self.stream.write("\n")
        self.stream.flush()


def run_experiment(name: str, starts: int | None = None, seed: int = 0, jobs: int = 1,
                   scene_path=None, bundle_dir=None, out: str | Path | None = None,
                   methods: Sequence[str] | None = None, quiet: bool = False) -> dict:
    """Runs phase1 / table2 / phase2, prints the table and writes --out JSON."""
    from .worksite import load_worksite

    worksite = load_worksite(scene_path)
    skills = learn_bundle(bundle_dir or default_bundle())
    if name == "phase1":
        cases = phase1_cases(skills, methods or PHASE1_METHODS, starts or 50, seed)
    elif name == "table2":
        cases = phase1_cases(skills, methods or TABLE2_METHODS, starts or 50, seed)
    elif name == "phase2":
        cases = phase2_cases(skills, worksite, methods or PHASE2_METHODS, starts or 10, seed)
    else:
        raise ValueError(f"unknown experiment '{name}' (phase1, table2, phase2)")
    progress = None if quiet else Progress(name)
    results = run_cases(cases, jobs, scene_path, bundle_dir, progress)
    summary = summarize(results)
    if not quiet:
        print(format_table(name, summary))
    data = {"experiment": name, "seed": seed, "methods": summary,
            "paper": PAPER.get(name, {}), "cases": [r.as_dict() for r in results]}
    if out:
        write_json_atomic(out, data)
    return data
