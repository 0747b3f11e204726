"""``gco experiment asbuilt``: GCOT on as-built grids, blind and with the cell measured.

Each phase-2 case (a target cell no demonstration used, a start outside the cylinder) is run
on one as-built site per tolerance level: the scene's ``[tolerance]`` table with its
installation errors scaled so that a tee's lateral departure from the drawing has sigma 0, 2,
5, 10 mm (grid offset, and its rotation and plane height in proportion; the parts' own
tolerances as in the table; 0 is the drawing, :meth:`gco.asbuilt.Tolerance.at_level`).
The draw is keyed by the case's seed and target cell, so every level and both methods of a
case meet the same site, only further off at a higher level.

- ``GCOT@<mm>mm``: the plan knows the design only (planned and validated on it) and is
  executed in the as-built world;
- ``GCOT+sensing@<mm>mm``: the target cell is measured first (:mod:`gco.sensing`, a simulated
  line laser in the as-built world), the plan targets the measured seat (GCOT's adaptation to
  a new target) and is validated on the grid as measured.

Writes the table, JSON in the other experiments' ``methods`` / ``cases`` shape (each sensing
case with its estimate's error against the real cell), and a plot of success against level.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Sequence

import numpy as np

from .. import _core
from ..atomic import write_json
from ..scenecheck import skipped_record, usable_cells
from ..skill import learn_bundle
from .records import Case, Result
from .runner import Progress, Settings, context, run_cases
from .tables import phase2_cases, plan_and_execute, summarize

LEVELS_MM = (0.0, 2.0, 5.0, 10.0)
_METHOD = re.compile(r"^GCOT(\+sensing)?@([0-9.]+)mm$")


def method_name(level_mm: float, sensing: bool) -> str:
    return f"GCOT{'+sensing' if sensing else ''}@{level_mm:g}mm"


def parse_method(name: str) -> tuple[float, bool]:
    """(level in mm, sensing) of a method name ``GCOT[+sensing]@<mm>mm``."""
    m = _METHOD.match(name)
    if not m:
        raise ValueError(f"not an asbuilt method: '{name}' (GCOT@<mm>mm or GCOT+sensing@<mm>mm)")
    return float(m.group(2)), bool(m.group(1))


def case_site(ws, case: Case):
    """The as-built site of a case: its level's tolerance, keyed by the case's seed and cell."""
    level_mm, _ = parse_method(case.method)
    tolerance = ws.tolerance.at_level(level_mm / 1000.0)
    return ws.as_built((case.seed, *case.target_cell), tolerance)


def run_asbuilt_case(case: Case, settings: Settings) -> list[Result]:
    from ..sensing import SimulatedLineLaser, measure_cell

    ctx = context(case, settings, as_built=lambda ws: case_site(ws, case))
    ws = ctx.worksite
    _, sensing = parse_method(case.method)
    if not sensing:
        return [plan_and_execute(case, ctx, settings.execute, method="GCOT")]
    level_mm, _ = parse_method(case.method)
    noise_seed = np.random.SeedSequence([case.seed, *case.target_cell, int(level_mm * 1000)])
    sensor = SimulatedLineLaser(ctx.world, ctx.robot, seed=int(noise_seed.generate_state(1)[0]))
    try:
        estimate = measure_cell(sensor, ws, case.target_cell)
    except RuntimeError as exc:  # an edge outside the scan: the robot stops, nothing installed
        return [Result(case, "sensing_failed", "", 0.0, {}, message=str(exc))]
    planner = _core.Planner(ctx.robot, ws.fcl_scene(ctx.robot, clearance=settings.clearance,
                                                    as_built=estimate.as_built(ws)))

    def on_measured_plane(options) -> None:
        options.plane_point = [0.0, 0.0, estimate.plane_height]

    result = plan_and_execute(case, ctx, settings.execute, method="GCOT",
                              adjust=on_measured_plane, target_tool=estimate.target_tool(ws),
                              planner=planner)
    error = estimate.error(ws, ctx.world.seat(case.target_cell))
    result.sensing = dict(error, center=[float(v) for v in estimate.center],
                          yaw=estimate.yaw, opening=[float(v) for v in estimate.opening],
                          returns=estimate.returns, beams=estimate.beams)
    return [result]


def asbuilt_cases(skills, worksite, levels: Sequence[float], starts: int, seed: int,
                  targets=None) -> list[Case]:
    """Every phase-2 case (target cell x start) at every level, blind and with sensing."""
    base = phase2_cases(skills, worksite, ["GCOT"], starts, seed, targets=targets)
    cases = []
    for c in base:
        for level in levels:
            for sensing in (False, True):
                cases.append(Case(len(cases), method_name(level, sensing), c.skill_cell,
                                  c.target_cell, c.start, c.seed, skill_choice=c.skill_choice))
    return cases


def sensing_errors(results: Sequence[Result]) -> dict:
    """Per sensing method: median and max horizontal error (mm), max |dz| (mm), max |dyaw|
    (deg) of the estimated against the real seat."""
    out = {}
    for method in dict.fromkeys(r.case.method for r in results if r.sensing):
        es = [r.sensing for r in results if r.case.method == method and r.sensing]
        h = np.array([e["horizontal"] for e in es]) * 1000
        out[method] = dict(measured=len(es), median_horizontal_mm=float(np.median(h)),
                           max_horizontal_mm=float(np.max(h)),
                           max_dz_mm=float(np.max([abs(e["dz"]) for e in es]) * 1000),
                           max_dyaw_deg=float(np.degrees(np.max([abs(e["dyaw"]) for e in es]))))
    return out


def format_asbuilt(summary: dict, errors: dict, levels: Sequence[float]) -> str:
    head = (f"{'tee offset':>10} {'GCOT %':>7} {'+sensing %':>10} {'cases':>6} "
            f"{'est. err median / max mm':>25} {'dz max mm':>9} {'yaw max deg':>11}")
    lines = ["asbuilt (sigma of each tee's departure from the drawing)", head, "-" * len(head)]
    for level in levels:
        blind = summary.get(method_name(level, False))
        sensed = summary.get(method_name(level, True))
        e = errors.get(method_name(level, True))
        err = (f"{e['median_horizontal_mm']:.2f} / {e['max_horizontal_mm']:.2f}" if e else "")
        lines.append(f"{f'{level:g} mm':>10} "
                     f"{blind['success_rate'] if blind else float('nan'):>7.1f} "
                     f"{sensed['success_rate'] if sensed else float('nan'):>10.1f} "
                     f"{(blind or sensed)['cases']:>6} {err:>25} "
                     f"{e['max_dz_mm'] if e else float('nan'):>9.2f} "
                     f"{e['max_dyaw_deg'] if e else float('nan'):>11.3f}")
    return "\n".join(lines)


def asbuilt_figure(summary: dict, levels: Sequence[float], path: Path) -> Path:
    """Success (%) against tolerance level, blind and with sensing."""
    from ..plots import _pyplot, _save

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(4.2, 3.0))
    for sensing, style in ((False, "--"), (True, "-")):
        ys = [summary.get(method_name(lv, sensing), {}).get("success_rate", np.nan)
              for lv in levels]
        ax.plot(list(levels), ys, style, marker="o",
                label="GCOT + sensing" if sensing else "GCOT (design only)")
    ax.set_xlabel("tee offset sigma (mm), rotation and height in proportion")
    ax.set_ylabel("success %")
    ax.set_ylim(-5, 105)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return _save(fig, path)


def run_asbuilt(starts: int | None = None, seed: int = 0, jobs: int = 1, scene_path=None,
                bundle_dir=None, out: str | Path | None = None, quiet: bool = False,
                levels: Sequence[float] = LEVELS_MM, targets=None, executor: str = "local",
                address: str | None = None) -> dict:
    """The sweep (see the module docstring): `starts` per target cell (default 3)."""
    from ..worksite import load_worksite

    worksite = load_worksite(scene_path)
    if any(lv > 0 for lv in levels) and worksite.tolerance.grid_offset == 0:
        raise ValueError(f"{worksite.path.name}: the [tolerance] table has no grid_offset to "
                         "scale the levels from")
    settings = Settings(scene_path=None if scene_path is None else str(scene_path),
                        bundle_dir=None if bundle_dir is None else str(bundle_dir))
    skills = learn_bundle(settings.bundle())
    # cells the robot cannot seat a tile in or start under are skipped and counted
    targets, skipped = usable_cells(worksite, worksite.target_cells if targets is None
                                    else [tuple(c) for c in targets], "target")
    if not targets:
        raise RuntimeError(f"asbuilt: every target cell failed the scene check (gco check-scene "
                           f"{worksite.path.name}), nothing to run")
    cases = asbuilt_cases(skills, worksite, levels, starts or 3, seed, targets)
    progress = None if quiet else Progress("asbuilt")
    results = run_cases(run_asbuilt_case, cases, settings, jobs, progress, executor=executor,
                        address=address)
    summary = summarize(results)
    errors = sensing_errors(results)
    t = worksite.tolerance
    data = {"experiment": "asbuilt", "seed": seed, "levels_mm": list(levels),
            "tolerance": dict(tee_offset=t.tee_offset, tee_twist_deg=float(np.degrees(t.tee_twist)),
                              grid_offset=t.grid_offset,
                              grid_rotation_deg=float(np.degrees(t.grid_rotation)),
                              plane_height=t.plane_height, tile_size=t.tile_size, seed=t.seed),
            "methods": summary, "sensing_error": errors,
            "skipped_cells": skipped_record(skipped),
            "cases": [r.as_dict() for r in results]}
    if not quiet:
        print(format_asbuilt(summary, errors, levels))
    if out:
        write_json(out, data)
        asbuilt_figure(summary, levels, Path(out).with_suffix(".png"))
    return data
