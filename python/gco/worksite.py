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

import difflib
import math
import os
import re
import reprlib
import stat
import sys
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._pose import compose, inverse, pose, quat_rpy
from .asbuilt import TOLERANCE_KEYS, AsBuilt, Tolerance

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
#: Bounds of what a scene file may say, checked before anything is built from it. A scene is a
#: few kB of TOML (the bundled ones 2-5 kB): MAX_SCENE_BYTES is read at most, a larger file is
#: refused unparsed. Every length and coordinate lies within MAX_LENGTH of the origin (m: a
#: worksite is a room, a floor at most), every size is at least MIN_LENGTH (m: a micrometre;
#: zero and negative sizes are refused as such), every angle within MAX_ANGLE degrees, the
#: tile's mass at most MAX_MASS (kg). The URDF is a regular file of at most MAX_URDF_BYTES.
MAX_SCENE_BYTES = 1 << 20
MAX_LENGTH = 1000.0
MIN_LENGTH = 1e-6
MAX_ANGLE = 360.0
MAX_MASS = 1000.0
MAX_URDF_BYTES = 16 << 20
#: [tolerance] sigmas: lengths (m) and angles (degrees) at most these; the seed an unsigned
#: 64-bit integer.
MAX_TOLERANCE_LENGTH = 0.1
MAX_TOLERANCE_ANGLE = 10.0
#: Names (obstacles, URDF links): printable ASCII without spaces or quotes, so that a name is
#: safe in a message line, a plan file and the review page.
_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.:/+\-]{0,127}")

_SCHEMA: dict[str, dict[str, str]] = {
    "grid": {"module": "len_or_vec2len", "rows": "int", "cols": "int", "origin": "vec2coord",
             "plane_height": "height", "tee_width": "len", "tee_depth": "len",
             "flange_thickness": "len", "web_thickness": "len"},
    "slab": {"height": "height", "thickness": "len"},
    "tile": {"size": "vec3len", "mass": "mass"},
    "robot": {"urdf": "path", "base_link": "name", "tip_link": "name",
              "base_position": "vec3coord", "base_yaw": "angle", "platform_size": "vec3len"},
    "cells": {"demonstration": "cells", "targets": "cells"},
    # the cycle around the skill (gco.cycle): where the tile is taken, and the tool
    "feed": {"position": "vec3coord", "yaw": "angle", "lift": "len", "approach": "len",
             "slide": "len", "rail": "len"},
    "tool": {"mass": "mass", "com": "vec3coord", "inertia": "vec3len", "vacuum_output": "io",
             "vacuum_switch": "io", "switch_timeout": "seconds", "grip": "seconds",
             "settle": "seconds", "retract": "len", "stop": "seconds"},
}
#: sections a scene may leave out ([feed]: no cycle; [tool]: gco.cycle.Tool's defaults)
_OPTIONAL_SECTIONS = ("cells", "feed", "tool")
_OBSTACLE_SCHEMA = {"name": "name", "size": "vec3len", "position": "vec3coord",
                    "rpy": "vec3angle"}
_OPTIONAL = {("robot", "platform_size"), ("cells", "demonstration"), ("cells", "targets"),
             ("tile", "mass"), ("robot", "base_link"), ("robot", "tip_link"),
             ("robot", "base_yaw"), *(("feed", k) for k in ("yaw", "lift", "approach", "slide", "rail")),
             *(("tool", k) for k in _SCHEMA["tool"])}
_TOLERANCE_ANGLES = ("tee_twist", "grid_rotation")
_SECTIONS = (*_SCHEMA, "obstacles", "tolerance")

_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxlist, _REPR.maxdict = 3, 4, 4
_REPR.maxstring = _REPR.maxlong = _REPR.maxother = 40


def _show(value: Any) -> str:
    """A value for a message: short, one line, never a failure of its own."""
    try:
        return _REPR.repr(value)
    except Exception:  # noqa: BLE001 - a message must not fail
        return f"<{type(value).__name__}>"


class _Problem(ValueError):
    """A bad scene, and where: (table, key, index of an [[obstacles]] table)."""

    def __init__(self, message: str, table: str | None = None, key: str | None = None,
                 index: int | None = None):
        super().__init__(message)
        self.table, self.key, self.index = table, key, index


def _dotted(table: str | None, key: str, index: int | None) -> str:
    head = table if index is None else f"{table}[{index}]"
    return key if head is None else f"{head}.{key}"


def _num(key: str, v: Any, lo: float, hi: float, unit: str, where) -> float:
    if v.__class__ is not float and (isinstance(v, bool) or not isinstance(v, (int, float))):
        raise _Problem(f"{key}: expected a number, got {_show(v)} ({type(v).__name__})", *where)
    if not lo <= v <= hi:  # before float(): a huge TOML integer does not fit a float
        if isinstance(v, float) and not math.isfinite(v):
            raise _Problem(f"{key}: expected a finite number, got {v}", *where)
        raise _Problem(f"{key}: {_show(v)} is outside [{lo:g}, {hi:g}]{unit}", *where)
    return float(v)


def _length(key: str, v: Any, where) -> float:
    x = _num(key, v, -math.inf, MAX_LENGTH, " m", where)
    if x < MIN_LENGTH:
        raise _Problem(f"{key}: must be > 0, got {_show(v)}" if x <= 0 else
                       f"{key}: {_show(v)} m is smaller than {MIN_LENGTH:g} m", *where)
    return x


def _vector(key: str, v: Any, n: int, item, where) -> np.ndarray:
    if not isinstance(v, list) or len(v) != n:
        raise _Problem(f"{key}: expected a list of {n} numbers, got {_show(v)}", *where)
    return np.array([item(key, x, where) for x in v])


def _coord(key: str, v: Any, where) -> float:
    return _num(key, v, -MAX_LENGTH, MAX_LENGTH, " m", where)


def _angle(key: str, v: Any, where) -> float:
    return _num(key, v, -MAX_ANGLE, MAX_ANGLE, " degrees", where)


def _check_value(key: str, kind: str, value: Any, where=(None, None, None)) -> Any:
    """`value` of scene key `key` (its dotted name) checked against `kind`; a _Problem naming
    the key, located by `where` = (table, key, index)."""
    def fail(what: str):
        raise _Problem(f"{key}: {what}", *where)

    if kind == "coord":
        return _coord(key, value, where)
    if kind == "height":  # above the floor (z = 0)
        v = _coord(key, value, where)
        if v <= 0:
            fail(f"must be above the floor (> 0), got {_show(value)}")
        return v
    if kind == "len":
        return _length(key, value, where)
    if kind == "angle":
        return _angle(key, value, where)
    if kind == "mass":
        v = _num(key, value, -math.inf, MAX_MASS, " kg", where)
        if v <= 0:
            fail(f"must be > 0, got {_show(value)}")
        return v
    if kind == "seconds":
        return _num(key, value, 0.0, 60.0, " s", where)
    if kind == "io":  # a controller's digital input or output number
        if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= 4096:
            fail(f"expected an I/O number in [1, 4096], got {_show(value)}")
        return value
    if kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            fail(f"expected an integer, got {_show(value)} ({type(value).__name__})")
        return value
    if kind == "name":
        if not isinstance(value, str) or not _NAME.fullmatch(value):
            fail(f"expected a name of 1-128 letters, digits and _.:/+- (starting with a letter, "
                 f"a digit or _), got {_show(value)}")
        return value
    if kind == "path":
        if (not isinstance(value, str) or not value or len(value) > 4096
                or not value.isprintable()):
            fail(f"expected a file path (a non-empty printable string), got {_show(value)}")
        return value
    if kind == "len_or_vec2len":  # one number (square cells) or [x, y]
        if isinstance(value, list):
            return _vector(key, value, 2, _length, where)
        v = _length(key, value, where)
        return np.array([v, v])
    if kind == "vec2coord":
        return _vector(key, value, 2, _coord, where)
    if kind == "vec3coord":
        return _vector(key, value, 3, _coord, where)
    if kind == "vec3len":
        return _vector(key, value, 3, _length, where)
    if kind == "vec3angle":
        return _vector(key, value, 3, _angle, where)
    if kind == "cells":
        if not isinstance(value, list):
            fail(f"expected a list of [row, col], got {_show(value)}")
        out: list[tuple[int, int]] = []
        for item in value:
            if (not isinstance(item, list) or len(item) != 2
                    or any(v.__class__ is not int for v in item)):  # bool is no int here
                fail(f"expected [row, col] integers, got {_show(item)}")
            out.append((item[0], item[1]))
        if len(set(out)) < len(out):
            twice = next(c for k, c in enumerate(out) if c in out[:k])
            fail(f"cell {_show(twice)} is listed twice")
        return out
    raise AssertionError(kind)


def _unknown(key: Any, table: str | None, valid, index: int | None = None) -> _Problem:
    """An unknown key, with the nearest valid one."""
    name = _dotted(table, str(key), index)
    where = "at the top level" if table is None else f"in [{table}]"
    msg = f"unknown key {_show(name)} {where}"
    near = (difflib.get_close_matches(str(key), list(valid), n=1, cutoff=0.6)
            if len(str(key)) <= 128 else [])
    if near:
        msg += f"; did you mean {near[0]!r}?"
    elif table is None:
        owner = [s for s, f in _SCHEMA.items() if key in f]
        if owner:
            msg += f"; it is a key of [{owner[0]}]"
    if not near:
        msg += f" (expected one of {', '.join(sorted(valid))})"
    return _Problem(msg, table if table is not None else str(key),
                    None if table is None else str(key), index)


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
    #: [feed] and [tool]: the cycle around the skill (gco.cycle); no feed, no cycle
    feed: Any = None
    tool: Any = None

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
        if self.feed is not None:  # on the robot's platform, not part of the as-built grid
            out.extend(self.feed.frame(self.base_pose, self.tile_size))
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
        """gco.Robot from the URDF with the base pose of this worksite. ValueError for a URDF
        the core cannot read, in one line with what its URDF parser (urdfdom) said about it:
        the core takes urdfdom's messages into the exception, so nothing reaches stderr."""
        from . import _core

        try:
            robot = _core.Robot.from_urdf_file(str(self.urdf), self.base_link, self.tip_link)
        except ValueError as exc:
            raise ValueError(" ".join(str(exc).split())) from None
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

    Every problem is one ValueError whose one-line message names the file, the line where it
    can be found and the key: a file that is missing, not a regular file, unreadable, larger
    than MAX_SCENE_BYTES, not UTF-8 or not TOML (nested too deeply included); unknown keys
    (with the nearest valid one), missing keys, wrong types (a boolean or a string for a
    number, a float for an integer), non-finite numbers, non-positive sizes, values beyond
    the bounds above; a tile that does not rest on the flanges between the webs, fewer than
    5 x 5 cells or more than MAX_GRID_SIDE / MAX_GRID_CELLS, cells outside the grid or listed
    twice, a slab too low for a tile to tilt under it, a URDF that is not a readable regular
    file; and any warning raised while the scene is validated."""
    path = Path(path) if path is not None else DEFAULT_SCENE
    where = _shown_path(path)
    try:
        if not path.is_file():
            if path.exists():
                raise ValueError(f"{where}: not a regular file (a directory, a device or a "
                                 "pipe): not a scene file")
            raise ValueError(f"worksite file not found: {where}")
        with open(path, "rb") as f:
            data = f.read(MAX_SCENE_BYTES + 1)
    except OSError as exc:  # e.g. EIO from /proc/self/mem, ENAMETOOLONG
        raise ValueError(f"{where}: cannot read ({exc.strerror or exc})") from None
    if len(data) > MAX_SCENE_BYTES:
        raise ValueError(f"{where}: larger than {MAX_SCENE_BYTES} bytes: not a scene file")
    from .files import decode_utf8

    text = decode_utf8(data, path)
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        m = re.search(r"\(at line (\d+), column \d+\)", str(exc))
        line = f":{m.group(1)}" if m else ""
        raise ValueError(f"{where}{line}: not valid TOML: {_one_line(str(exc))}") from None
    except RecursionError:
        raise ValueError(f"{where}: not valid TOML: nested too deeply") from None
    except (ValueError, MemoryError) as exc:  # e.g. an integer of more than 4,300 digits
        said = str(exc)
        if "integer string conversion" in said:
            said = f"an integer of more than {sys.get_int_max_str_digits()} digits"
        raise ValueError(f"{where}: not valid TOML: {_one_line(said)}") from None
    return parse_worksite(raw, path, text)


def _shown_path(path: Path) -> str:
    s = str(path)
    return s if s.isprintable() else repr(s)


def _one_line(text: str) -> str:
    return " ".join(text.split()) if not text.isprintable() else text


def _line_of(text: str | None, table: str | None, key: str | None,
             index: int | None = None) -> int | None:
    """The line (1-based) of `key` in [table] (the index-th [[table]]), of the table's header
    when `key` is None, else of the first line that assigns `key` anywhere; None if not found.
    A search of the text, not a TOML parser: good enough to point at a line."""
    if not text or table is None or len(table) > 128:
        return None
    if key is not None and len(key) > 128:  # no key is that long: its table's line will do
        key = None
    header = re.compile(r"\s*\[(\[)?\s*([A-Za-z0-9_\-.\"' ]+?)\s*\]\]?\s*(#.*)?")
    assign = None if key is None else re.compile(
        rf"""\s*(["']?){re.escape(key)}\1\s*=""")
    anywhere = None if key is None else re.compile(
        rf"""(^|[\s.{{,])(["']?){re.escape(key)}\2\s*=""")
    seen: dict[str, int] = {}
    inside, found_header, fallback = False, None, None
    lines = text.split("\n")  # as TOML (and tomllib's line numbers) count lines
    for n, line in enumerate(lines, 1):
        line = line.removesuffix("\r")
        m = header.fullmatch(line)
        if m:
            name = re.sub(r"""\s*\.\s*""", ".", m.group(2)).replace('"', "").replace("'", "")
            k = seen[name] = seen.get(name, -1) + 1
            inside = name == table and k == (index or 0)
            if inside and found_header is None:
                found_header = n
                if key is None:
                    return n
            continue
        if anywhere is not None and fallback is None and anywhere.search(line):
            fallback = n
        if inside and assign is not None and assign.match(line):
            return n
    if key is None:  # a top-level key, not a table: `table = ...`
        top = re.compile(rf"""\s*(["']?){re.escape(table)}\1\s*[=.]""")
        for n, line in enumerate(lines, 1):
            if top.match(line):
                return n
        return None
    return fallback if fallback is not None else found_header


def parse_worksite(raw: dict, path: Path, text: str | None = None) -> Worksite:
    """Validates an already-parsed TOML table (see load_worksite); `text`, the file's text,
    lets a message name the line. Every problem is a one-line ValueError naming the file."""
    path = Path(path)
    where = _shown_path(path)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            return _parse(raw, path)
    except _Problem as exc:
        line = _line_of(text, exc.table, exc.key, exc.index)
        raise ValueError(f"{where}{'' if line is None else f':{line}'}: "
                         f"{_one_line(str(exc))}") from None
    except Warning as exc:  # numpy or anything else warned: a scene that is not what it seems
        raise ValueError(f"{where}: {type(exc).__name__} while validating the scene: "
                         f"{_one_line(str(exc))}") from None
    except ValueError as exc:
        raise ValueError(f"{where}: {_one_line(str(exc))}") from None
    except (TypeError, ArithmeticError, RecursionError, MemoryError, KeyError, IndexError,
            AttributeError) as exc:  # a case the checks above missed: still one clean line
        raise ValueError(f"{where}: cannot validate the scene ({type(exc).__name__}: "
                         f"{_one_line(str(exc))})") from None


def _check_keys(table: dict, name: str, valid, index: int | None = None) -> None:
    for key in table:
        if key not in valid:
            raise _unknown(key, name, valid, index)


def _parse(raw: dict, path: Path) -> Worksite:
    if not isinstance(raw, dict):
        raise _Problem("expected a TOML document")
    for key in raw:
        if key not in _SECTIONS:
            raise _unknown(key, None, _SECTIONS)
    v: dict[str, dict[str, Any]] = {}
    for section, fields in _SCHEMA.items():
        table = raw.get(section)
        if table is None:
            if section in _OPTIONAL_SECTIONS:
                v[section] = None
                continue
            else:
                raise _Problem(f"missing section '[{section}]'")
        if not isinstance(table, dict):
            raise _Problem(f"'{section}' must be a table, got {_show(table)}", section)
        _check_keys(table, section, fields)
        v[section] = {}
        for key, kind in fields.items():
            if key not in table:
                if (section, key) in _OPTIONAL:
                    continue
                raise _Problem(f"missing key '{section}.{key}'", section)
            v[section][key] = _check_value(f"{section}.{key}", kind, table[key],
                                           (section, key, None))

    def fail(table: str, key: str, what: str):
        raise _Problem(f"{table}.{key}: {what}", table, key)

    g, t = v["grid"], v["tile"]
    for key in ("rows", "cols"):
        if not 5 <= g[key] <= MAX_GRID_SIDE:
            fail("grid", key, f"must be in [5, {MAX_GRID_SIDE}] cells, got {_show(g[key])}")
    if g["rows"] * g["cols"] > MAX_GRID_CELLS:
        fail("grid", "cols", f"rows x cols must be at most {MAX_GRID_CELLS} cells, got "
             f"{g['rows']} x {g['cols']}")
    module = g["module"]
    far = np.abs(g["origin"]) + np.array([g["cols"], g["rows"]]) * module
    if far.max() > MAX_LENGTH:
        fail("grid", "module", f"the grid reaches {far.max():g} m from the origin, beyond "
             f"{MAX_LENGTH:g} m")
    if g["tee_width"] >= module.min():
        fail("grid", "tee_width", "must be smaller than grid.module")
    if g["flange_thickness"] >= g["tee_depth"]:
        fail("grid", "flange_thickness", "must be smaller than grid.tee_depth")
    if g["web_thickness"] >= g["tee_width"]:
        fail("grid", "web_thickness", "must be smaller than grid.tee_width")
    size = t["size"]
    for axis, name in ((0, "x"), (1, "y")):  # the tile's x side lies along the cell's x side
        side, m = float(size[axis]), float(module[axis])
        if side > m:
            fail("tile", "size", f"{side} ({name}) is larger than the module {m} ({name})")
        between_webs = m - g["web_thickness"]
        if side >= between_webs:
            fail("tile", "size", f"{side} ({name}) does not fit between the webs "
                 f"({between_webs:.4f} apart)")
        opening = m - g["tee_width"]
        if side <= opening:
            fail("tile", "size", f"{side} ({name}) is not larger than the opening "
                 f"{opening:.4f}: it would fall through instead of resting on the flanges")
    if size[2] >= g["tee_depth"] * 4:
        fail("tile", "size", f"thickness {size[2]} implausible for the tee depth")
    slab = v["slab"]
    if slab["height"] <= g["plane_height"] + g["tee_depth"] + min(size[0], size[1]) / 2:
        fail("slab", "height", "the plenum is too shallow to tilt a tile above the grid")

    r = v["robot"]
    urdf = _urdf_file(path, r["urdf"])
    base_pose = pose(r["base_position"], quat_rpy(0.0, 0.0, math.radians(r.get("base_yaw", 0.0))))
    if r["base_position"][2] >= g["plane_height"]:
        fail("robot", "base_position", "the base must be under the grid plane")

    cells = v["cells"] or {}
    for key in ("demonstration", "targets"):
        for row, col in cells.get(key, []):
            if not (0 <= row < g["rows"] and 0 <= col < g["cols"]):
                fail("cells", key, f"cell ({_show(row)}, {_show(col)}) outside the "
                     f"{g['rows']} x {g['cols']} grid")
    overlap = set(cells.get("demonstration", [])) & set(cells.get("targets", []))
    if overlap:
        fail("cells", "targets", f"{sorted(overlap)} are also demonstration cells")

    obstacles: list[Box] = []
    raw_obs = raw.get("obstacles", [])
    if not isinstance(raw_obs, list):
        raise _Problem(f"obstacles: expected an array of tables ([[obstacles]]), got "
                       f"{_show(raw_obs)}", "obstacles")
    names: set[str] = set()
    for i, ob in enumerate(raw_obs):
        if not isinstance(ob, dict):
            raise _Problem(f"obstacles[{i}]: expected a table, got {_show(ob)}", "obstacles",
                           None, i)
        _check_keys(ob, "obstacles", _OBSTACLE_SCHEMA, i)
        vals: dict[str, Any] = {}
        for key, kind in _OBSTACLE_SCHEMA.items():
            if key not in ob:
                if key == "rpy":
                    vals[key] = np.zeros(3)
                    continue
                raise _Problem(f"missing key 'obstacles[{i}].{key}'", "obstacles", None, i)
            vals[key] = _check_value(f"obstacles[{i}].{key}", kind, ob[key], ("obstacles", key, i))
        if vals["name"] in names or is_structure(vals["name"]) or vals["name"] == "tile" \
                or vals["name"].startswith("feed_"):
            by = "" if vals["name"] in names else " (by the grid, the slab, the tile or the feed)"
            raise _Problem(f"obstacles[{i}].name: '{vals['name']}' is already used{by}",
                           "obstacles", "name", i)
        names.add(vals["name"])
        rpy = np.radians(vals["rpy"])
        obstacles.append((vals["name"], vals["size"], pose(vals["position"], quat_rpy(*rpy))))

    raw_tol = raw.get("tolerance", {})
    if not isinstance(raw_tol, dict):
        raise _Problem(f"'tolerance' must be a table, got {_show(raw_tol)}", "tolerance")
    tolerance = Tolerance.from_table(_check_tolerance(raw_tol))

    from .cycle import Feed, Tool

    feed = None
    if v["feed"] is not None:
        f = v["feed"]
        if f["position"][2] < 0.05:
            fail("feed", "position", "the grip must be at least 0.05 m above the robot's base "
                 f"(its post stands on the platform), got z = {f['position'][2]:g}")
        feed = Feed(position=f["position"], yaw=math.radians(f.get("yaw", 0.0)),
                    **{k: f[k] for k in ("lift", "approach", "slide", "rail") if k in f})
    tool = Tool(**{k: w for k, w in (v["tool"] or {}).items()})

    return Worksite(
        path=path.resolve(), module=module, rows=g["rows"], cols=g["cols"],
        origin=g["origin"], plane_height=g["plane_height"], tee_width=g["tee_width"],
        tee_depth=g["tee_depth"], flange_thickness=g["flange_thickness"],
        web_thickness=g["web_thickness"], slab_height=slab["height"],
        slab_thickness=slab["thickness"], tile_size=size, tile_mass=t.get("mass", 1.6),
        urdf=urdf, base_link=r.get("base_link", "base_link"), tip_link=r.get("tip_link", "tcp"),
        base_pose=base_pose, platform_size=r.get("platform_size"),
        demonstration_cells=cells.get("demonstration", []), target_cells=cells.get("targets", []),
        obstacles=obstacles, tolerance=tolerance, feed=feed, tool=tool,
    )


def _check_tolerance(table: dict) -> dict:
    """The [tolerance] table checked key by key (gco.asbuilt.Tolerance.from_table converts)."""
    valid = (*TOLERANCE_KEYS, "seed")
    _check_keys(table, "tolerance", valid)
    for key in TOLERANCE_KEYS:
        if key in table:
            angle = key in _TOLERANCE_ANGLES  # a sigma: >= 0
            _num(f"tolerance.{key}", table[key], 0.0,
                 MAX_TOLERANCE_ANGLE if angle else MAX_TOLERANCE_LENGTH,
                 " degrees" if angle else " m", ("tolerance", key, None))
    seed = table.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**64:
        raise _Problem(f"tolerance.seed: expected an integer in [0, 2^64), got {_show(seed)}",
                       "tolerance", "seed")
    return table


def _urdf_file(scene: Path, text: str) -> Path:
    """robot.urdf (relative to the scene file) as a readable regular file that holds a
    <robot>; a _Problem otherwise."""
    def fail(what: str):
        raise _Problem(f"robot.urdf: {what}", "robot", "urdf")

    try:
        urdf = (scene.parent / text).resolve()
        shown = _shown_path(urdf)
        try:
            st = os.stat(urdf)
        except FileNotFoundError:
            fail(f"file not found: {shown}")
        if stat.S_ISDIR(st.st_mode):
            fail(f"{shown} is a directory, not a URDF file")
        if not stat.S_ISREG(st.st_mode):
            fail(f"{shown} is not a regular file (a device, a pipe or a socket)")
        if st.st_size > MAX_URDF_BYTES:
            fail(f"{shown} is larger than {MAX_URDF_BYTES} bytes: not a URDF")
        seen = (st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns)
        if _URDF_SEEN.get(urdf) == seen:  # read and found a URDF before, unchanged since
            return urdf
        with open(urdf, "rb") as f:
            head = f.read(1 << 16)  # the root element is near the top
    except (OSError, RuntimeError, ValueError) as exc:  # ENAMETOOLONG, a symlink loop, ...
        if isinstance(exc, _Problem):
            raise
        fail(f"cannot read {_show(text)} ({getattr(exc, 'strerror', None) or exc})")
    if b"<robot" not in head:
        fail(f"{shown} is not a URDF (no <robot> element)")
    if len(_URDF_SEEN) > 64:
        _URDF_SEEN.clear()
    _URDF_SEEN[urdf] = seen
    return urdf


#: URDF files found readable and holding a <robot>, by (device, inode, size, mtime): a file
#: seen unchanged is not read again.
_URDF_SEEN: dict[Path, tuple] = {}
