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
:meth:`gco.Robot.manipulability`.

Building-services obstacles (ducts, pipes: every box that is not the grid or the slab) fail a
cell only where no plan can avoid them: (5) the tile's box, level, grown by the margin plans
are validated with (:data:`gco.worksite.DEFAULT_CLEARANCE`), at the seat and on the vertical
line through it, from the demonstration start height (the lowest start the expert draws)
up to where the tile is levelled before it is lowered onto the flanges
(:meth:`gco.Scene.sweep_poses`, continuous). Where the expert's typical demonstration meets
one on the way in, the cell passes with a note: going round it is what the plans' validation
and refinement are for (the obstacle scenes of ``gco experiment hitl`` are made so). A
warning raised while a cell is checked (numpy, ...) is a problem of that cell, never a second
line on stderr."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from . import _core
from .worksite import DEFAULT_CLEARANCE, Worksite, is_structure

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
    #: What the check saw that does not fail the cell (an obstacle on the expert's typical
    #: way in, which a plan must go round).
    notes: list[str] = field(default_factory=list)
    #: The joints the check found: the seat's, and the expert's typical demonstration's
    #: (what a caller checks against more obstacles, gco.stations); None where IK failed.
    seat_joints: np.ndarray | None = field(default=None, repr=False)
    path_joints: np.ndarray | None = field(default=None, repr=False)

    @property
    def ok(self) -> bool:
        return not self.problems

    def as_dict(self) -> dict:
        return {"cell": list(self.cell), "role": self.role, "problems": list(self.problems),
                "manipulability": None if math.isnan(self.manipulability)
                else round(self.manipulability, 5), "notes": list(self.notes)}

    def __str__(self) -> str:
        head = f"{self.role} cell {self.cell}"
        notes = "".join(f"; note: {n}" for n in self.notes)
        if self.ok:
            return f"{head}: ok (manipulability {self.manipulability:.4f}){notes}"
        return f"{head}: " + "; ".join(self.problems) + notes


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
        # The building services only, grown by the validation's margin, and the tile.
        self.clearance = DEFAULT_CLEARANCE
        self.services = _services_scene(worksite, self.clearance)

    def check(self, cell: tuple[int, int], role: str = "target") -> CellCheck:
        cell = (int(cell[0]), int(cell[1]))
        out = CellCheck(cell, role)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                self._check(cell, out)
        except Warning as exc:  # numerical trouble: the cell fails, with what warned
            out.problems.append(f"{type(exc).__name__} while checking the cell: "
                                f"{' '.join(str(exc).split())}")
        return out

    def _check(self, cell: tuple[int, int], out: CellCheck) -> None:
        _, seat = self.ws.cell_target(*cell)
        q = self._stand(seat, "the seat", out, carry=False)
        out.seat_joints = q
        if q is not None:
            out.manipulability = float(self.robot.manipulability(q, self.robot.reach))
            if out.manipulability < self.min_manipulability:
                out.problems.append(f"manipulability {out.manipulability:.4f} at the seat is "
                                    f"under {self.min_manipulability} (near a singularity)")
        column_clear = self._seat_column(cell, seat, out)
        self._approach(cell, out, column_clear)

    def seat_column(self, cell: tuple[int, int]) -> np.ndarray:
        """The tool poses (3, 7) of the vertical line through the seat of `cell` that every
        insertion passes, the tile level: at the demonstration start height (the lowest start
        the expert draws), at the seat, and at the highest the expert levels the tile at over
        the cell before lowering it onto the flanges."""
        from .expert import START_REGION

        _, seat = self.ws.cell_target(*cell)
        low, high = seat.copy(), seat.copy()
        low[2] = (self.ws.plane_height - START_REGION["depth"][1]
                  - float(self.ws.tile_size[2]))
        high[2] = self.ws.web_top + HIGHEST_HOVER
        return np.array([low, seat, high])

    def _seat_column(self, cell, seat: np.ndarray, out: CellCheck) -> bool:
        """The tile against the building services on the seat's column (seat_column): a
        problem naming the obstacle, which no plan can avoid. True when clear."""
        if self.services is None:
            return True
        margin = f"(or comes within {self.clearance * 1000:g} mm of it, the margin plans keep)"
        c = self.services.check_pose(seat)
        if c is not None:
            out.problems.append(f"at the seat, the tile hits {c.obstacle} {margin}")
            return False
        rep = self.services.sweep_poses(self.seat_column(cell), True, False)
        if rep.collision_free:
            return True
        where = ("below the seat (between the demonstration start height and the seat)"
                 if rep.first.waypoint == 0 else
                 "above the seat (where the tile is levelled and lowered onto the flanges)")
        out.problems.append(f"{where}, the tile hits {rep.first.obstacle} {margin}")
        return False

    def _approach(self, cell, out: CellCheck, column_clear: bool = True) -> None:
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
        if column_clear and self.services is not None:
            rep = self.services.sweep_poses(P, True, False)
            if not rep.collision_free:
                out.notes.append(f"the expert's typical demonstration meets "
                                 f"{rep.first.obstacle} (waypoint {rep.first.waypoint} of "
                                 f"{len(P)}): a plan must go round it")
        before = len(out.problems)
        q0 = self._stand(P[0], "the demonstration start", out, carry=True)
        if len(out.problems) > before:  # said already; the path would repeat it
            return
        ik = self.robot.inverse_kinematics_path(P, q0, options=_core.IkOptions())
        q = np.asarray(ik.q)
        if ik.ok():
            out.path_joints = q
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


#: The highest gap (m) between the tile's underside and the webs' top at which the expert
#: levels the tile over the cell (gco.expert.Expert.draw: hover 12-25 mm).
HIGHEST_HOVER = 0.025


def _services_scene(ws: Worksite, clearance: float):
    """The building-services obstacles (not the grid, not the slab), each grown by `clearance`
    on every side as Worksite.fcl_scene grows them, and the carried tile; None without any."""
    boxes = [(n, s, at) for n, s, at in ws.boxes() if not is_structure(n)]
    if not boxes:
        return None
    scene = _core.Scene()
    for name, size, at in boxes:
        scene.add_obstacle(_core.OrientedBox(name, np.asarray(size, float) + 2.0 * clearance,
                                             np.asarray(at, float)))
    scene.set_carried(_core.OrientedBox("tile", np.asarray(ws.tile_size, float),
                                        ws.tile_in_tool))
    return scene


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
