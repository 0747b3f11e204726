"""Seeded start-pose samplers: where a plan starts, in the demo, the CLI and the experiments.

Their random stream is separate from the expert's (see :mod:`gco.expert`): spawn key
:data:`EXPERIMENT_STREAM`, entropy the seed and the sampler's own key.

Given a planner, a sampler draws only physically possible starts: a draw where the robot,
standing at the start as the plan would (:meth:`gco.Planner.check_start`), cannot reach it
(IK fails: with the base near the cell, a start on the robot's side can lie over the robot),
has the tile closer than ``PlannerOptions.start_clearance`` (2 mm) to one of its links or a
link inside another is rejected and redrawn, and counted (:attr:`Starts.rejected`).
"""

from __future__ import annotations

import math

import numpy as np

from . import _core

EXPERIMENT_STREAM = 0x6578_7074  # "expt": spawn key of the experiments' samplers


class Starts(list):
    """Start poses (7,), and the draws rejected as physically impossible, with why."""

    def __init__(self, poses=()):
        super().__init__(poses)
        self.rejections: list[str] = []

    @property
    def rejected(self) -> int:
        return len(self.rejections)


def case_seed(seed: int, k: int) -> int:
    """The seed of an experiment's k-th case (IK restarts, the first waypoint's sample)."""
    return int(seed) * 100_003 + int(k)


def robot_contact(planner, worksite, start, seed: int = 0):
    """The tile-in-robot or self contact of the robot standing at `start` as a plan seeded with
    `seed` would (a gco.Collision), or None."""
    from .skill import planner_options

    return planner.check_start(np.asarray(start, float), planner_options("GCO", worksite, seed)).robot_contact


def start_problem(planner, worksite, start, seed: int = 0) -> str | None:
    """Why the robot cannot stand at `start` as a plan seeded with `seed` would: IK fails
    there (the plan would fail at its first waypoint), or the tile is in the robot or the
    robot in itself. None when it can."""
    from .skill import planner_options

    options = planner_options("GCO", worksite, seed)
    st = planner.check_start(np.asarray(start, float), options)
    if not st.ik.ok():
        return f"IK fails at the start ({st.ik.status.name})"
    c = st.robot_contact
    if c is not None:
        if c.kind == "robot":
            return f"{c.body} within {options.start_clearance * 1e3:g} mm of {c.obstacle}"
        return f"{c.body} inside {c.obstacle}"
    return None


def _draw(count: int, seed: int, draw, planner, worksite) -> Starts:
    out = Starts()
    limit = 100 * count + 100
    while len(out) < count:
        pose = draw()
        if pose is None:
            continue
        problem = None if planner is None else start_problem(planner, worksite, pose,
                                                             case_seed(seed, len(out)))
        if problem is None:
            out.append(pose)
            continue
        out.rejections.append(problem)
        if out.rejected > limit:
            raise ValueError(f"fewer than {count} physically possible starts in {limit} draws "
                             f"(last: {out.rejections[-1]})")
    return out


def _rng(seed: int, *key: int) -> np.random.Generator:
    ss = np.random.SeedSequence(entropy=[int(seed), *map(int, key)], spawn_key=(EXPERIMENT_STREAM,))
    return np.random.Generator(np.random.PCG64(ss))


def phase1_starts(skill, count: int, seed: int, planner=None, worksite=None) -> Starts:
    """`count` start poses sampled uniformly on the first cross-section of the skill's
    cylinder, oriented as the demonstrations' average there (physically possible ones only,
    given a planner and its worksite)."""
    rng = _rng(seed, 1, *skill.cell)
    q0 = _core.average_quaternion(np.asarray(skill.aligned.orientations)[:, 0, :])

    def draw():
        return np.concatenate([skill.cylinder.sample(0, int(rng.integers(0, 2**63))), q0])

    return _draw(count, seed, draw, planner, worksite)


def phase2_starts(worksite, cell: tuple[int, int], count: int, seed: int,
                  cylinder=None, planner=None) -> Starts:
    """`count` start poses outside the cylinder: the tile level under the grid, 0.35-0.60 m
    from the target cell centre (horizontally, on the robot's side, within ±50°), its top
    0.35-0.60 m under the grid plane, yawed within ±20°. These lie beyond the expert's start
    region (0.10-0.30 m, 0.26-0.34 m) by construction. Physically possible ones only, given
    a planner."""
    rng = _rng(seed, 2, *cell)
    c = worksite.cell_center(*cell)
    toward = np.asarray(worksite.base_pose[:2], float) - c[:2]
    heading = math.atan2(toward[1], toward[0])

    def draw():
        a = heading + math.radians(rng.uniform(-50.0, 50.0))
        r = rng.uniform(0.35, 0.60)
        depth = rng.uniform(0.35, 0.60)
        p = np.array([c[0] + r * math.cos(a), c[1] + r * math.sin(a),
                      worksite.plane_height - depth - float(worksite.tile_size[2])])
        if cylinder is not None and cylinder.contains(p):
            return None
        yaw = math.radians(rng.uniform(-20.0, 20.0))
        return np.concatenate([p, [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]])

    return _draw(count, seed, draw, planner, worksite)


def clear_starts(worksite, cell, count: int, seed: int, planner=None) -> Starts:
    """Phase-2 starts for `cell` whose tile is clear of every obstacle (a start inside an
    obstacle is no case); drawn from the same seeded sampler, skipping the blocked ones (and,
    given a planner, the physically impossible ones)."""
    tile = worksite.fcl_scene()
    out = Starts()
    n = count
    while len(out) < count:
        n *= 2
        drawn = phase2_starts(worksite, cell, n, seed, planner=planner)
        out = Starts([s for s in drawn if tile.check_pose(s) is None][:count])
        out.rejections = drawn.rejections
        if n > 64 * count:
            raise ValueError(f"cell {cell}: fewer than {count} collision-free starts")
    return out
