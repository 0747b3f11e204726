"""Seeded start-pose samplers: where a plan starts, in the demo, the CLI and the experiments.

Their random stream is separate from the expert's (see :mod:`gco.expert`): spawn key
:data:`EXPERIMENT_STREAM`, entropy the seed and the sampler's own key.
"""

from __future__ import annotations

import math

import numpy as np

from . import _core

EXPERIMENT_STREAM = 0x6578_7074  # "expt": spawn key of the experiments' samplers


def _rng(seed: int, *key: int) -> np.random.Generator:
    ss = np.random.SeedSequence(entropy=[int(seed), *map(int, key)], spawn_key=(EXPERIMENT_STREAM,))
    return np.random.Generator(np.random.PCG64(ss))


def phase1_starts(skill, count: int, seed: int) -> list[np.ndarray]:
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


def clear_starts(worksite, cell, count: int, seed: int) -> list[np.ndarray]:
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
