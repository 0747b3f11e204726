"""Checks every cell of a worksite's ``[cells]`` before anything is planned (``gco check-scene``).

For each demonstration and target cell, the robot must (1) reach the seated tool pose by
full-pose IK, (2) with a manipulability above a floor there (no near-singular seat), (3) without
a link in the grid or the slab there, nor the tile in a link or a link in another, and (4) make
the scripted expert's typical demonstration of the cell (:meth:`gco.expert.Expert.nominal_draw`,
the middle of every range the expert draws from) with IK along all of it, and no link and no
tile in the grid or the slab, swept, from its start to the tilted tile under the opening. The
computation is the C++ core's: :meth:`gco.Planner.check_start` (IK from the pose's seed,
tile-in-robot and self contacts), :meth:`gco.Scene.check_configuration` and
:meth:`gco.Scene.sweep_joints` (links and tile against the structure), IK paths and
:meth:`gco.Robot.manipulability`. Building-services obstacles are left to the plans'
validation: avoiding them is what refinement is for."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import _core
from .worksite import Worksite, is_structure

#: Floor of the seat's manipulability (Yoshikawa's, the linear rows divided by the arm's
#: reach, so it has no unit and serves any arm). The best either bundled arm reaches anywhere
#: (20,000 random configurations within limits) is about 0.1 (KR 120: 0.092, KR 6: 0.127),
#: the KR 120 seats the default scene's cells at 0.055-0.075, and it falls toward 0 at the
#: stretched, folded and wrist singularities: the floor is a tenth of the best.
MIN_MANIPULABILITY = 0.01


@dataclass
class CellCheck:
    """What the check found for one cell: its problems (empty: the cell passes) and the
    seat's manipulability (NaN when IK failed there)."""

    cell: tuple[int, int]
    role: str  # "demonstration" or "target"
    problems: list[str] = field(default_factory=list)
    manipulability: float = float("nan")

    @property
    def ok(self) -> bool:
        return not self.problems

    def as_dict(self) -> dict:
        return {"cell": list(self.cell), "role": self.role, "problems": list(self.problems),
                "manipulability": None if math.isnan(self.manipulability)
                else round(self.manipulability, 5)}

    def __str__(self) -> str:
        head = f"{self.role} cell {self.cell}"
        if self.ok:
            return f"{head}: ok (manipulability {self.manipulability:.4f})"
        return f"{head}: " + "; ".join(self.problems)


class SceneChecker:
    """The robot, a planner and a structure-only scene of one worksite, built once."""

    def __init__(self, worksite: Worksite, min_manipulability: float = MIN_MANIPULABILITY):
        from .expert import Expert
        from .skill import planner_options

        if not (math.isfinite(min_manipulability) and min_manipulability >= 0):
            raise ValueError(f"min_manipulability must be finite and >= 0, got {min_manipulability}")
        self.ws = worksite
        self.min_manipulability = float(min_manipulability)
        self.robot = worksite.robot()
        self.planner = _core.Planner(self.robot, worksite.fcl_scene(self.robot))
        self.options = planner_options("GCO", worksite, 0)
        self.expert = Expert(worksite)
        # The grid and the slab only, with the robot; with and without the carried tile (a
        # seated tile touches the flanges by design).
        self.structure = {carry: _structure_scene(worksite, self.robot, carry)
                          for carry in (False, True)}

    def check(self, cell: tuple[int, int], role: str = "target") -> CellCheck:
        cell = (int(cell[0]), int(cell[1]))
        out = CellCheck(cell, role)
        _, seat = self.ws.cell_target(*cell)
        q = self._stand(seat, "the seat", out, carry=False)
        if q is not None:
            out.manipulability = float(self.robot.manipulability(q, self.robot.reach))
            if out.manipulability < self.min_manipulability:
                out.problems.append(f"manipulability {out.manipulability:.4f} at the seat is "
                                    f"under {self.min_manipulability} (near a singularity)")
        self._approach(cell, out)
        return out

    def _approach(self, cell, out: CellCheck) -> None:
        """The expert's typical demonstration of the cell, as the expert samples it: IK along
        all of it (an arm that cannot follow it through the insertion fails there, not in the
        middle of an experiment), and every link and the tile clear of the structure, swept,
        from its start to the tilted tile under the cell (below the grid; through the opening
        the expert's own draws decide)."""
        try:
            prm = self.expert.nominal_draw(cell)
        except ValueError as exc:  # the expert's motion cannot pass this cell's opening
            out.problems.append(str(exc).removeprefix(f"cell {cell}: "))
            return
        frames = self.expert.keyframes(cell, prm)
        _, P = self.expert.nominal_path(cell, prm, noise=False, frames=frames)
        # start, level under the cell, tilted: the same samples as the whole path's first ones
        approach = len(self.expert.nominal_path(cell, prm, noise=False, frames=frames[:3])[1])
        before = len(out.problems)
        q0 = self._stand(P[0], "the demonstration start", out, carry=True)
        if len(out.problems) > before:  # said already; the path would repeat it
            return
        ik = self.robot.inverse_kinematics_path(P, q0, options=_core.IkOptions())
        q = np.asarray(ik.q)
        if not ik.ok():
            k = int(ik.first_failure)
            where = "on the approach" if k < approach else "through the opening or seating"
            out.problems.append(f"IK fails along the expert's typical demonstration (waypoint "
                                f"{k} of {len(P)}, {where}: {ik.status[k].name})")
            approach = min(approach, k)
        if approach < 2:
            return
        rep = self.structure[True].sweep_joints(q[:approach], True, False)
        if not rep.collision_free:
            c = rep.first
            out.problems.append(f"on the demonstration's approach (waypoint {c.waypoint} of "
                                f"{len(P)}), {c.body} hits {c.obstacle}")

    def _stand(self, tool: np.ndarray, where: str, out: CellCheck, carry: bool):
        """The joints holding the tool at `tool` (None when IK fails); each problem goes to
        out.problems."""
        from .sim import a1_seed

        st = self.planner.check_start(tool, self.options, a1_seed(self.robot, self.ws, tool))
        if not st.ik.ok():
            d = float(np.linalg.norm(tool[:3] - self.ws.base_pose[:3]))
            out.problems.append(f"IK fails at {where} ({st.ik.status.name}, best "
                                f"{st.ik.position_error * 1000:.0f} mm off; the tool is "
                                f"{d:.2f} m from the robot base, reach {self.robot.reach:.2f} m)")
            return None
        q = np.asarray(st.ik.q)
        if st.robot_contact is not None:
            c = st.robot_contact
            out.problems.append(f"at {where}, {c.body} is inside {c.obstacle}")
        c = self.structure[carry].check_configuration(q)
        if c is not None:
            out.problems.append(f"at {where}, {c.body} hits {c.obstacle}")
        return q


def _structure_scene(ws: Worksite, robot, carry_tile: bool):
    scene = _core.Scene()
    for name, size, at in ws.boxes():
        if is_structure(name):
            scene.add_obstacle(_core.OrientedBox(name, np.asarray(size, float),
                                                 np.asarray(at, float)))
    if carry_tile:
        scene.set_carried(_core.OrientedBox("tile", np.asarray(ws.tile_size, float),
                                            ws.tile_in_tool))
    scene.set_robot(robot)
    return scene


def check_scene(worksite: Worksite, min_manipulability: float = MIN_MANIPULABILITY,
                cells=None) -> list[CellCheck]:
    """One :class:`CellCheck` per cell of the scene's ``[cells]`` (demonstration cells
    first), or of `cells` (checked as targets)."""
    checker = SceneChecker(worksite, min_manipulability)
    if cells is not None:
        return [checker.check(c) for c in cells]
    return ([checker.check(c, "demonstration") for c in worksite.demonstration_cells]
            + [checker.check(c, "target") for c in worksite.target_cells])


def failing(checks: list[CellCheck]) -> dict[tuple[int, int], CellCheck]:
    """The checks that failed, by cell."""
    return {c.cell: c for c in checks if not c.ok}


def skipped_record(checks: list[CellCheck]) -> dict:
    """The ``skipped_cells`` entry of an experiment's JSON: how many cells failed the check,
    which and why."""
    bad = [c for c in checks if not c.ok]
    return {"count": len(bad), "cells": [c.as_dict() for c in bad]}


def usable_cells(worksite: Worksite, cells, role: str, stream=None,
                 checker: SceneChecker | None = None) -> tuple[list[tuple[int, int]], list[CellCheck]]:
    """The cells that pass the check, in order, and the checks of those that do not (each
    one a warning line on `stream`, default stderr): what an experiment runs and skips."""
    import sys

    checker = checker or SceneChecker(worksite)
    stream = stream if stream is not None else sys.stderr
    kept, skipped = [], []
    for cell in cells:
        c = checker.check(cell, role)
        if c.ok:
            kept.append(c.cell)
            continue
        skipped.append(c)
        print(f"warning: skipping {c}", file=stream, flush=True)
    return kept, skipped
