"""The ceiling-tile worksite: one TOML description that both engines consume.

A worksite file (``assets/scenes/*.toml``) describes the suspended-ceiling grid, the slab, the
tile, the robot on its platform and the obstacles. :func:`load_worksite` validates it strictly
(unknown keys, non-positive sizes, a tile that cannot rest on the flanges, too few cells: a
``ValueError`` naming the key) and returns a :class:`Worksite`. :meth:`Worksite.boxes` is the
single list of static bodies that the PyBullet world (:mod:`gco.sim`) and the FCL scene
(:meth:`Worksite.fcl_scene`) are both built from. Its optional ``[tolerance]`` table says how
far a real site departs from the drawing (:mod:`gco.asbuilt`); ``boxes(as_built=...)`` builds
one drawn site, which only the judging PyBullet world uses.

Geometry of a tee (exposed T, inverted): a flange ``tee_width`` wide and ``flange_thickness``
thick whose underside is the grid plane, and a web ``web_thickness`` wide rising to
``tee_depth`` above the grid plane. Main tees run along x, cross tees along y, one on every
module line. The module is (x, y): one number for square cells, ``[x, y]`` for rectangular
ones (a 600 x 1200 or 24 x 48 in grid), and the tile's ``size = [x, y, thickness]`` lies with its
x side along the cell's x side. Cell (row, col) has its centre at
``origin + ((col + 0.5) * module_x, (row + 0.5) * module_y)``.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._pose import compose, inverse, pose, quat_rpy
from .asbuilt import AsBuilt, Tolerance

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

# Installed wheels carry assets/ inside the package; a source checkout has it at the top.
_PACKAGE_DIR = Path(__file__).resolve().parent
ASSETS_DIR = (_PACKAGE_DIR / "assets" if (_PACKAGE_DIR / "assets").is_dir()
              else _PACKAGE_DIR.parents[1] / "assets")
SCENES_DIR = ASSETS_DIR / "scenes"
DEFAULT_SCENE = SCENES_DIR / "ceiling_t24.toml"

Box = tuple[str, np.ndarray, np.ndarray]  # (name, size (3,), pose (7,))

#: Bounds of the grid in cells (each tee is a collision box: the scene grows with rows + cols,
#: the per-cell work with rows x cols). 2,500 cells of 0.6 m cover 900 m^2.
MAX_GRID_SIDE = 200
MAX_GRID_CELLS = 2500

_SCHEMA: dict[str, dict[str, str]] = {
    "grid": {"module": "pos_or_vec2pos", "rows": "int", "cols": "int", "origin": "vec2",
             "plane_height": "num", "tee_width": "pos", "tee_depth": "pos",
             "flange_thickness": "pos", "web_thickness": "pos"},
    "slab": {"height": "num", "thickness": "pos"},
    "tile": {"size": "vec3pos", "mass": "pos"},
    "robot": {"urdf": "str", "base_link": "str", "tip_link": "str", "base_position": "vec3",
              "base_yaw": "num", "platform_size": "vec3pos"},
    "cells": {"demonstration": "cells", "targets": "cells"},
}
_OBSTACLE_SCHEMA = {"name": "str", "size": "vec3pos", "position": "vec3", "rpy": "vec3"}
_OPTIONAL = {("robot", "platform_size"), ("cells", "demonstration"), ("cells", "targets"),
             ("tile", "mass"), ("robot", "base_link"), ("robot", "tip_link"),
             ("robot", "base_yaw")}


def _check_value(key: str, kind: str, value: Any) -> Any:
    def num(v: Any) -> float:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"{key}: expected a finite number, got {v!r}")
        return float(v)

    if kind == "num":
        return num(value)
    if kind == "pos":
        v = num(value)
        if v <= 0:
            raise ValueError(f"{key}: must be > 0, got {v}")
        return v
    if kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"{key}: expected an integer, got {value!r}")
        return value
    if kind == "str":
        if not isinstance(value, str) or not value:
            raise ValueError(f"{key}: expected a non-empty string, got {value!r}")
        return value
    if kind == "pos_or_vec2pos":  # one number (square cells) or [x, y]
        if isinstance(value, list):
            if len(value) != 2:
                raise ValueError(f"{key}: expected a number or a list of 2 numbers [x, y], "
                                 f"got {value!r}")
            arr = np.array([num(v) for v in value])
            if np.any(arr <= 0):
                raise ValueError(f"{key}: every size must be > 0, got {value!r}")
            return arr
        v = num(value)
        if v <= 0:
            raise ValueError(f"{key}: must be > 0, got {v}")
        return np.array([v, v])
    if kind in ("vec2", "vec3", "vec3pos"):
        n = 2 if kind == "vec2" else 3
        if not isinstance(value, list) or len(value) != n:
            raise ValueError(f"{key}: expected a list of {n} numbers, got {value!r}")
        arr = np.array([num(v) for v in value])
        if kind == "vec3pos" and np.any(arr <= 0):
            raise ValueError(f"{key}: every size must be > 0, got {value!r}")
        return arr
    if kind == "cells":
        if not isinstance(value, list):
            raise ValueError(f"{key}: expected a list of [row, col], got {value!r}")
        out = []
        for item in value:
            if (not isinstance(item, list) or len(item) != 2
                    or any(isinstance(v, bool) or not isinstance(v, int) for v in item)):
                raise ValueError(f"{key}: expected [row, col] integers, got {item!r}")
            out.append((item[0], item[1]))
        return out
    raise AssertionError(kind)


#: Name prefixes of the grid's boxes (boxes() names every tee flange and web so).
GRID_PREFIXES = ("main_tee_", "cross_tee_")
SLAB = "slab"
#: Margin (m) around building-services obstacles when a plan is validated for approval, and
#: for the obstacle-aware expert alike: FCL's exact boxes against PyBullet's contacts (which
#: see ~1 mm further) need a few mm. At 0 (FCL's own 0.5 mm contact tolerance only) an
#: accepted refined plan can graze the duct drop in PyBullet: seen in one of 30 cases while the
#: drop was being placed and in the test suite's seed 11; with the final scenes ``gco
#: experiment hitl`` (seed 0) refines 30/30 at both 0 and 5 mm.
DEFAULT_CLEARANCE = 0.005


def is_grid(name: str) -> bool:
    """True for a box of the suspended grid (a tee's flange or web)."""
    return name.startswith(GRID_PREFIXES)


def is_structure(name: str) -> bool:
    """True for the grid and the slab, False for building-services obstacles."""
    return is_grid(name) or name == SLAB


def nearest_in_bearing_and_reach(base_xy, target_xy, candidates_xy) -> tuple[int, float, float, float]:
    """The candidate nearest the target as the robot at `base_xy` sees them: by the
    difference in bearing (how far a1 turns between them, dtheta) and in reach (how much the
    arm stretches, dr), combined as the distance the wrist travels between them in the base's
    polar frame, ``hypot(dr, r_mean * dtheta)`` (r_mean: the mean of the two reaches), so no
    weight is chosen. A demonstration moved by translation keeps its orientations in the
    world; seen from the robot it turns by dtheta (the tile, tilted toward the robot where it
    was demonstrated, is tilted dtheta off that at the target) and stretches by dr. Depends on
    relative bearings and distances only: the same choice when base and cells are rotated
    together about the base, or moved together, or whatever the base's own yaw.

    Returns (index, signed dtheta rad (target minus candidate, in (-pi, pi]), signed dr m,
    cost m); the first candidate wins a tie. ValueError without candidates."""
    base = np.asarray(base_xy, float)[:2]
    t = np.asarray(target_xy, float)[:2] - base
    best = None
    for k, c in enumerate(candidates_xy):
        d = np.asarray(c, float)[:2] - base
        dtheta = math.atan2(t[1], t[0]) - math.atan2(d[1], d[0])
        dtheta = math.pi - (math.pi - dtheta) % (2 * math.pi)  # into (-pi, pi]
        rt, rd = math.hypot(t[0], t[1]), math.hypot(d[0], d[1])
        cost = math.hypot(rt - rd, 0.5 * (rt + rd) * dtheta)
        if best is None or cost < best[3]:
            best = (k, dtheta, rt - rd, cost)
    if best is None:
        raise ValueError("no candidate cell to choose from")
    return best


@dataclass(frozen=True)
class SkillChoice:
    """Which demonstration cell's skill a target cell adapts, and how far off it is from the
    robot's view: bearing (degrees, target minus skill cell) and reach (m) differences and
    their combined distance (m, :func:`nearest_in_bearing_and_reach`)."""

    target: tuple[int, int]
    cell: tuple[int, int]
    bearing_difference: float
    reach_difference: float
    distance: float

    def as_dict(self) -> dict:
        return {"target": list(self.target), "skill_cell": list(self.cell),
                "bearing_difference_deg": round(self.bearing_difference, 3),
                "reach_difference_m": round(self.reach_difference, 4),
                "distance_m": round(self.distance, 4)}

    def __str__(self) -> str:
        return (f"skill of cell {self.cell} ({self.bearing_difference:+.1f} deg in bearing, "
                f"{self.reach_difference:+.3f} m in reach from the base)")


@dataclass(frozen=True)
class Worksite:
    """A validated worksite. Lengths in metres, the world frame z up."""

    path: Path
    module: np.ndarray        # (x, y) tee centre line to tee centre line
    rows: int
    cols: int
    origin: np.ndarray
    plane_height: float
    tee_width: float
    tee_depth: float
    flange_thickness: float
    web_thickness: float
    slab_height: float
    slab_thickness: float
    tile_size: np.ndarray
    tile_mass: float
    urdf: Path
    base_link: str
    tip_link: str
    base_pose: np.ndarray
    platform_size: np.ndarray | None
    demonstration_cells: list[tuple[int, int]]
    target_cells: list[tuple[int, int]]
    obstacles: list[Box] = field(default_factory=list)
    #: The [tolerance] table: how far a real site departs from this design (gco.asbuilt).
    tolerance: Tolerance = field(default_factory=Tolerance)

    # --- derived geometry -------------------------------------------------------------------
    @property
    def opening(self) -> np.ndarray:
        """Clear opening between flanges, (x, y)."""
        return self.module - self.tee_width

    @property
    def bearing(self) -> np.ndarray:
        """How far the tile rests on each flange, (x, y)."""
        return (np.asarray(self.tile_size[:2], float) - self.opening) / 2.0

    @property
    def square(self) -> bool:
        """Square cells and a square tile (the tile looks the same turned by 90 degrees)."""
        return bool(self.module[0] == self.module[1] and self.tile_size[0] == self.tile_size[1])

    @property
    def seated_height(self) -> float:
        """z of the underside of a seated tile (the top of the flanges)."""
        return self.plane_height + self.flange_thickness

    @property
    def web_top(self) -> float:
        return self.plane_height + self.tee_depth

    @property
    def tile_in_tool(self) -> np.ndarray:
        """Tile centre pose in the tcp frame: the suction face holds the tile's underside at
        its centre, tool z along the tile normal."""
        return pose([0.0, 0.0, float(self.tile_size[2]) / 2.0])

    @property
    def extent(self) -> tuple[np.ndarray, np.ndarray]:
        """(x, y) of the grid's lower and upper corners."""
        lo = self.origin.copy()
        hi = self.origin + np.array([self.cols * self.module[0], self.rows * self.module[1]])
        return lo, hi

    def cell_center(self, row: int, col: int) -> np.ndarray:
        """(x, y, z) of the cell centre on the grid plane."""
        self._check_cell(row, col)
        x = self.origin[0] + (col + 0.5) * self.module[0]
        y = self.origin[1] + (row + 0.5) * self.module[1]
        return np.array([x, y, self.plane_height])

    def cell_target(self, row: int, col: int) -> tuple[np.ndarray, np.ndarray]:
        """The seated tile pose in cell (row, col) and the tcp pose that holds it there."""
        c = self.cell_center(row, col)
        tile = pose([c[0], c[1], self.seated_height + float(self.tile_size[2]) / 2.0])
        return tile, self.tool_pose_for_tile(tile)

    def tool_pose_for_tile(self, tile_pose: np.ndarray) -> np.ndarray:
        return compose(np.asarray(tile_pose, float), inverse(self.tile_in_tool))

    def tile_pose_for_tool(self, tool_pose: np.ndarray) -> np.ndarray:
        return compose(np.asarray(tool_pose, float), self.tile_in_tool)

    def cell_of(self, x: float, y: float) -> tuple[int, int] | None:
        """The cell whose footprint contains (x, y), or None outside the grid."""
        col = math.floor((x - self.origin[0]) / self.module[0])
        row = math.floor((y - self.origin[1]) / self.module[1])
        if 0 <= row < self.rows and 0 <= col < self.cols:
            return row, col
        return None

    def bearing_and_reach(self, row: int, col: int) -> tuple[float, float]:
        """(bearing, reach) of the cell centre from the robot base: the angle (rad) of the
        horizontal direction from the base to the centre, in the world frame, and its
        horizontal distance (m), i.e. where a1 must turn and how far the arm must stretch."""
        d = self.cell_center(row, col)[:2] - self.base_pose[:2]
        return math.atan2(d[1], d[0]), float(math.hypot(d[0], d[1]))

    def skill_choice(self, row: int, col: int,
                     cells: "list[tuple[int, int]] | None" = None) -> "SkillChoice":
        """The demonstration cell (among `cells`, default: the scene's demonstration cells) to
        adapt demonstrations from for target (row, col): the one nearest in bearing and reach
        from the robot base (:func:`nearest_in_bearing_and_reach`). ValueError when there is
        none."""
        self._check_cell(row, col)
        cells = [tuple(c) for c in (self.demonstration_cells if cells is None else cells)]
        if not cells:
            raise ValueError(f"cell ({row}, {col}): no demonstration cell to choose a skill from")
        base = self.base_pose[:2]
        k, dtheta, dr, cost = nearest_in_bearing_and_reach(
            base, self.cell_center(row, col)[:2], [self.cell_center(*c)[:2] for c in cells])
        return SkillChoice((int(row), int(col)), (int(cells[k][0]), int(cells[k][1])),
                           math.degrees(dtheta), dr, cost)

    def demonstration_cell_for(self, row: int, col: int) -> tuple[int, int]:
        """The demonstration cell of :meth:`skill_choice` (row, col)."""
        return self.skill_choice(row, col).cell

    def _check_cell(self, row: int, col: int) -> None:
        if not (0 <= row < self.rows and 0 <= col < self.cols):
            raise ValueError(f"cell ({row}, {col}) outside the {self.rows} x {self.cols} grid")

    # --- the one description of the static world --------------------------------------------
    def boxes(self, as_built: AsBuilt | None = None) -> list[Box]:
        """Every static body: flanges and webs of every tee, the slab, the obstacles.

        Each entry is (name, size (3,), pose (7,)) with the box centred at the pose. With
        `as_built` (a gco.asbuilt.AsBuilt of this worksite) the grid's boxes are where that
        site has them; without, as designed."""
        lo, hi = self.extent
        span = hi - lo
        mid = (lo + hi) / 2.0
        tf, tw, ww = self.flange_thickness, self.tee_width, self.web_thickness
        web_h = self.tee_depth - tf
        z_flange = self.plane_height + tf / 2.0
        z_web = self.plane_height + tf + web_h / 2.0
        out: list[Box] = []
        for k in range(self.rows + 1):  # main tees along x, at y = origin_y + k * module
            y = lo[1] + k * self.module[1]
            out.append((f"main_tee_{k}_flange", np.array([span[0] + tw, tw, tf]),
                        pose([mid[0], y, z_flange])))
            out.append((f"main_tee_{k}_web", np.array([span[0] + tw, ww, web_h]),
                        pose([mid[0], y, z_web])))
        for k in range(self.cols + 1):  # cross tees along y
            x = lo[0] + k * self.module[0]
            out.append((f"cross_tee_{k}_flange", np.array([tw, span[1] + tw, tf]),
                        pose([x, mid[1], z_flange])))
            out.append((f"cross_tee_{k}_web", np.array([ww, span[1] + tw, web_h]),
                        pose([x, mid[1], z_web])))
        out.append((SLAB, np.array([span[0] + 1.0, span[1] + 1.0, self.slab_thickness]),
                    pose([mid[0], mid[1], self.slab_height + self.slab_thickness / 2.0])))
        out.extend((n, s.copy(), p.copy()) for n, s, p in self.obstacles)
        if as_built is not None:
            out = [as_built.place(b, self.plane_height) for b in out]
        return out

    def as_built(self, key=(), tolerance: Tolerance | None = None) -> AsBuilt:
        """One as-built site of this worksite drawn from `tolerance` (default: its own
        [tolerance] table), seeded by the table's seed and `key` (gco.asbuilt.AsBuilt.draw)."""
        return AsBuilt.draw(self, self.tolerance if tolerance is None else tolerance, key)

    def oriented_boxes(self):
        """boxes() as gco.OrientedBox values (needs the compiled core)."""
        from . import _core

        return [_core.OrientedBox(name, size, p) for name, size, p in self.boxes()]

    def tile_box(self, tile_pose: np.ndarray, name: str = "tile"):
        """The tile at a pose as a gco.OrientedBox."""
        from . import _core

        return _core.OrientedBox(name, np.asarray(self.tile_size, float), np.asarray(tile_pose, float))

    # --- C++ objects built from the description ---------------------------------------------
    def robot(self):
        """gco.Robot from the URDF with the base pose of this worksite."""
        from . import _core

        robot = _core.Robot.from_urdf_file(str(self.urdf), self.base_link, self.tip_link)
        robot.base_pose = self.base_pose
        return robot

    def fcl_scene(self, robot=None, carry_tile: bool = True, clearance: float = 0.0,
                  as_built: AsBuilt | None = None):
        """gco.Scene (FCL) with every box of boxes(as_built), the tile carried at the tcp and,
        if given, the robot's link shapes. The planner's scene is the design, or a measured
        cell's estimate (gco.sensing.CellEstimate.as_built); never a drawn site, which only
        the judging PyBullet world sees. `clearance` (m) grows every building-services obstacle (not
        the grid, not the slab: :func:`is_structure`) on each side, so a plan validated in the
        scene passes them with at least that margin (:data:`DEFAULT_CLEARANCE` for plans that
        are approved and executed); the grid is never grown, the tile passes the opening with
        only ~1 cm to spare by design."""
        from . import _core

        if not (clearance >= 0.0 and math.isfinite(clearance)):
            raise ValueError(f"clearance must be a finite number >= 0, got {clearance}")
        scene = _core.Scene()
        for name, size, p in self.boxes(as_built):
            if not is_structure(name):
                size = np.asarray(size, float) + 2.0 * clearance
            scene.add_obstacle(_core.OrientedBox(name, np.asarray(size, float),
                                                 np.asarray(p, float)))
        if carry_tile:
            scene.set_carried(_core.OrientedBox("tile", np.asarray(self.tile_size, float),
                                                self.tile_in_tool))
        if robot is not None:
            scene.set_robot(robot)
        return scene

    def volumetric_threshold(self) -> float:
        """The paper's rule: tile side x thickness x 0.5 cm (m^3)."""
        from . import _core

        return float(_core.volumetric_threshold(np.asarray(self.tile_size, float)))


def load_worksite(path: str | Path | None = None) -> Worksite:
    """Reads and validates a worksite TOML file (default: assets/scenes/ceiling_t24.toml).

    Raises ValueError naming the offending key for unknown keys, missing keys, wrong types,
    non-positive sizes, a tile that does not rest on the flanges between the webs, fewer than
    5 x 5 cells or more than MAX_GRID_SIDE / MAX_GRID_CELLS, cells outside the grid, or a
    slab too low for a tile to tilt under it."""
    path = Path(path) if path is not None else DEFAULT_SCENE
    if not path.is_file():
        raise ValueError(f"worksite file not found: {path}")
    try:
        with open(path, "rb") as f:
            raw = tomllib.load(f)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: not valid TOML: {exc}") from None
    except OSError as exc:  # e.g. EIO from /proc/self/mem
        raise ValueError(f"{path}: cannot read ({exc.strerror or exc})") from None
    return parse_worksite(raw, path)


def parse_worksite(raw: dict, path: Path) -> Worksite:
    """Validates an already-parsed TOML table (see load_worksite)."""
    known = set(_SCHEMA) | {"obstacles", "tolerance"}
    for key in raw:
        if key not in known:
            raise ValueError(f"unknown key '{key}' (expected one of {sorted(known)})")
    v: dict[str, dict[str, Any]] = {}
    for section, fields in _SCHEMA.items():
        table = raw.get(section)
        if table is None:
            if section == "cells":
                table = {}
            else:
                raise ValueError(f"missing section '[{section}]'")
        if not isinstance(table, dict):
            raise ValueError(f"'{section}' must be a table")
        for key in table:
            if key not in fields:
                raise ValueError(f"unknown key '{section}.{key}' (expected one of {sorted(fields)})")
        v[section] = {}
        for key, kind in fields.items():
            if key not in table:
                if (section, key) in _OPTIONAL:
                    continue
                raise ValueError(f"missing key '{section}.{key}'")
            v[section][key] = _check_value(f"{section}.{key}", kind, table[key])

    g, t = v["grid"], v["tile"]
    for key in ("rows", "cols"):
        if not 5 <= g[key] <= MAX_GRID_SIDE:
            raise ValueError(f"grid.{key}: must be in [5, {MAX_GRID_SIDE}] cells, got {g[key]}")
    if g["rows"] * g["cols"] > MAX_GRID_CELLS:
        raise ValueError(f"grid: rows x cols must be at most {MAX_GRID_CELLS} cells, got "
                         f"{g['rows']} x {g['cols']}")
    module = g["module"]
    if g["tee_width"] >= module.min():
        raise ValueError("grid.tee_width: must be smaller than grid.module")
    if g["flange_thickness"] >= g["tee_depth"]:
        raise ValueError("grid.flange_thickness: must be smaller than grid.tee_depth")
    if g["web_thickness"] >= g["tee_width"]:
        raise ValueError("grid.web_thickness: must be smaller than grid.tee_width")
    size = t["size"]
    for axis, name in ((0, "x"), (1, "y")):  # the tile's x side lies along the cell's x side
        side, m = float(size[axis]), float(module[axis])
        if side > m:
            raise ValueError(f"tile.size: {side} ({name}) is larger than the module {m} ({name})")
        between_webs = m - g["web_thickness"]
        if side >= between_webs:
            raise ValueError(f"tile.size: {side} ({name}) does not fit between the webs "
                             f"({between_webs:.4f} apart)")
        opening = m - g["tee_width"]
        if side <= opening:
            raise ValueError(f"tile.size: {side} ({name}) is not larger than the opening "
                             f"{opening:.4f}: it would fall through instead of resting on the "
                             "flanges")
    if size[2] >= g["tee_depth"] * 4:
        raise ValueError(f"tile.size: thickness {size[2]} implausible for the tee depth")
    slab = v["slab"]
    if slab["height"] <= g["plane_height"] + g["tee_depth"] + min(size[0], size[1]) / 2:
        raise ValueError("slab.height: the plenum is too shallow to tilt a tile above the grid")

    r = v["robot"]
    urdf = (path.parent / r["urdf"]).resolve()
    if not urdf.is_file():
        raise ValueError(f"robot.urdf: file not found: {urdf}")
    base_pose = pose(r["base_position"], quat_rpy(0.0, 0.0, math.radians(r.get("base_yaw", 0.0))))
    if r["base_position"][2] >= g["plane_height"]:
        raise ValueError("robot.base_position: the base must be under the grid plane")

    cells = v["cells"]
    for key in ("demonstration", "targets"):
        for row, col in cells.get(key, []):
            if not (0 <= row < g["rows"] and 0 <= col < g["cols"]):
                raise ValueError(f"cells.{key}: cell ({row}, {col}) outside the "
                                 f"{g['rows']} x {g['cols']} grid")
    overlap = set(cells.get("demonstration", [])) & set(cells.get("targets", []))
    if overlap:
        raise ValueError(f"cells.targets: {sorted(overlap)} are also demonstration cells")

    obstacles: list[Box] = []
    raw_obs = raw.get("obstacles", [])
    if not isinstance(raw_obs, list):
        raise ValueError("obstacles: expected an array of tables ([[obstacles]])")
    names: set[str] = set()
    for i, ob in enumerate(raw_obs):
        if not isinstance(ob, dict):
            raise ValueError(f"obstacles[{i}]: expected a table")
        for key in ob:
            if key not in _OBSTACLE_SCHEMA:
                raise ValueError(f"unknown key 'obstacles[{i}].{key}' "
                                 f"(expected one of {sorted(_OBSTACLE_SCHEMA)})")
        vals = {}
        for key, kind in _OBSTACLE_SCHEMA.items():
            if key not in ob:
                if key == "rpy":
                    vals[key] = np.zeros(3)
                    continue
                raise ValueError(f"missing key 'obstacles[{i}].{key}'")
            vals[key] = _check_value(f"obstacles[{i}].{key}", kind, ob[key])
        if vals["name"] in names or is_structure(vals["name"]):
            raise ValueError(f"obstacles[{i}].name: '{vals['name']}' is already used")
        names.add(vals["name"])
        rpy = np.radians(vals["rpy"])
        obstacles.append((vals["name"], vals["size"], pose(vals["position"], quat_rpy(*rpy))))

    raw_tol = raw.get("tolerance", {})
    if not isinstance(raw_tol, dict):
        raise ValueError("'tolerance' must be a table")
    tolerance = Tolerance.from_table(raw_tol)

    return Worksite(
        path=path.resolve(), module=module, rows=g["rows"], cols=g["cols"],
        origin=g["origin"], plane_height=g["plane_height"], tee_width=g["tee_width"],
        tee_depth=g["tee_depth"], flange_thickness=g["flange_thickness"],
        web_thickness=g["web_thickness"], slab_height=slab["height"],
        slab_thickness=slab["thickness"], tile_size=size, tile_mass=t.get("mass", 1.6),
        urdf=urdf, base_link=r.get("base_link", "base_link"), tip_link=r.get("tip_link", "tcp"),
        base_pose=base_pose, platform_size=r.get("platform_size"),
        demonstration_cells=cells.get("demonstration", []), target_cells=cells.get("targets", []),
        obstacles=obstacles, tolerance=tolerance,
    )
