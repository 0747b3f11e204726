"""A skill: what is learnt from the demonstrations of one target cell, and how it is planned.

:func:`learn` preprocesses (RDP, resampling, DTW) and encodes the generalized cylinder of one
cell's demonstrations; :func:`nearest_skill` picks the skill to adapt for a new target cell
(nearest in bearing and reach from the robot base); :func:`planner_options` builds the
:class:`gco.PlannerOptions` of a method name of the paper's tables (GC, GCT, GCOT, GCO-<k>,
GCO-<k>-adaptive) for a worksite.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from . import _core

# Demos all end at the seated pose (the last sections collapse) and start apart: the
# insertion point is searched in the middle 90% of the sections.
INSERTION_WINDOW = (0.05, 0.95)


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


def learn_bundle(bundle: str | Path, urdf=None) -> dict[tuple[int, int], Skill]:
    """One skill per target cell of a demonstration bundle (gco.demos format)."""
    from .demos import load_demonstrations

    return {cell: learn(demos, cell) for cell, demos in sorted(load_demonstrations(bundle, urdf).items())}


def nearest_skill(skills: dict[tuple[int, int], Skill], worksite, cell) -> Skill:
    """The skill to adapt for a target cell: the one whose demonstration cell is nearest the
    target in bearing and reach from the robot base (:meth:`Worksite.skill_choice`, among the
    cells that have demonstrations), since the tile is tilted toward the robot."""
    return skills[skill_choice(skills, worksite, cell).cell]


def skill_choice(skills, worksite, cell):
    """The :class:`gco.worksite.SkillChoice` of :func:`nearest_skill` (what to report)."""
    if not skills:
        raise ValueError(f"no demonstrations to adapt for target {tuple(cell)}")
    return worksite.skill_choice(*cell, cells=sorted(skills))


def planner_options(method: str, worksite, seed: int = 0) -> "_core.PlannerOptions":
    """PlannerOptions for a table's method name: GC, GCT, GCOT, and GCO-<k> with k = 1 (the
    paper's single critical orientation), a number of near-plane waypoints spread evenly,
    "near" (all of them) or "every" (every section), and GCO-<k>-adaptive: k near-plane
    waypoints placed where the slerp between them departs most from the demonstrations
    (gco.place_keys). GCOT uses every near-plane waypoint."""
    base, _, variant = method.partition("-")
    if base not in ("GC", "GCO", "GCT", "GCOT"):
        raise ValueError(f"unknown method '{method}'")
    o = _core.PlannerOptions(method=base, seed=int(seed))
    o.plane_point = [0.0, 0.0, worksite.plane_height]
    o.plane_normal = [0.0, 0.0, 1.0]
    # Half the largest diagonal of the tile's bounding box (the paper's near-plane rule).
    o.component_half_diagonal = _core.component_half_diagonal(worksite.tile_size)
    o.insertion_window = INSERTION_WINDOW
    # Goal anchoring's equivalent seated yaws: a square tile looks the same turned by 90°.
    sx, sy = (float(v) for v in worksite.tile_size[:2])
    o.seat_symmetry = 4 if abs(sx - sy) < 1e-6 else 2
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
        elif variant.endswith("-adaptive") and variant[:-len("-adaptive")].isdigit():
            o.policy = _core.CriticalPolicy.NearPlane
            o.k = int(variant[:-len("-adaptive")])
            o.spread = _core.Spread.Adaptive
        else:
            raise ValueError(f"unknown critical-orientation variant in '{method}'")
    elif variant:
        raise ValueError(f"method '{method}' takes no variant")
    return o


def preprocess_notes(skills: dict) -> list[str]:
    """One line per dropped demonstration and per warning of each skill's preprocess report."""
    lines = []
    for cell, skill in sorted(skills.items()):
        r = skill.report
        if r is None:
            continue
        for text in list(r.drop_reasons) + list(r.warnings):
            lines.append(f"cell {cell[0]},{cell[1]}: {text}")
    return lines
