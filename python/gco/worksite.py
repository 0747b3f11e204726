"""The ceiling-tile worksite: one TOML description that both engines consume.

A worksite file (``assets/scenes/*.toml``) describes the suspended-ceiling grid, the slab, the
tile, the robot on its platform and the obstacles. :func:`load_worksite` has the C++ core read and
validate it (gco::load_worksite, toml++: unknown keys with the nearest valid one, non-positive
sizes, a tile that cannot rest on the flanges, too few cells: a ``ValueError`` naming the file,
the line and the key; ``extends`` and ``gco:`` names, see cpp/include/gco/worksite.hpp) and
returns a :class:`Worksite`. :meth:`Worksite.boxes` is the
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

import json
import math
import numbers
import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import _core
from ._pose import compose, inverse, pose, quat_rpy
from .asbuilt import AsBuilt, Tolerance

# Installed wheels carry assets/ inside the package; a source checkout has it at the top.
_PACKAGE_DIR = Path(__file__).resolve().parent
ASSETS_DIR = (_PACKAGE_DIR / "assets" if (_PACKAGE_DIR / "assets").is_dir()
              else _PACKAGE_DIR.parents[1] / "assets")
SCENES_DIR = ASSETS_DIR / "scenes"
DEFAULT_SCENE = SCENES_DIR / "ceiling_t24.toml"

Box = tuple[str, np.ndarray, np.ndarray]  # (name, size (3,), pose (7,))

#: The core's bounds of a scene file (gco::WorksiteLimits): MAX_SCENE_BYTES read at most, the
#: grid at most MAX_GRID_SIDE cells a side and MAX_GRID_CELLS in all, every length within
#: MAX_LENGTH m of the origin.
_LIMITS = _core.WorksiteLimits
MAX_SCENE_BYTES = _LIMITS.max_bytes
MAX_GRID_SIDE = _LIMITS.max_grid_side
MAX_GRID_CELLS = _LIMITS.max_grid_cells
MAX_LENGTH = _LIMITS.max_length


#: Name prefixes of the grid's boxes (boxes() names every tee flange and web so; a room's
#: perimeter wall angle, gco.room, is part of the grid).
GRID_PREFIXES = ("main_tee_", "cross_tee_", "wall_angle_")
#: A room's walls, columns and installed tiles (gco.room): structure, as exact as the grid.
ROOM_STRUCTURE_PREFIXES = ("wall_", "column_", "installed_")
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
    """True for the grid, the slab and a room's walls, columns and installed tiles; False for
    building-services obstacles (ducts, pipes, fixtures), which plans keep a clearance from."""
    return is_grid(name) or name == SLAB or name.startswith(ROOM_STRUCTURE_PREFIXES)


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
    #: Cells whose tile is not centred in the cell (a room's cut border tiles, gco.room):
    #: (row, col) -> (x, y) of the tile's centre; the tile then has `tile_size`.
    seats: dict = field(default_factory=dict)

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
        c = self.seats.get((row, col), c)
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

    The C++ core reads it (gco::load_worksite): every problem is one ValueError whose one-line
    message names the file, the line where it can be found and the key: a file that is
    missing, not a regular file, unreadable, larger than MAX_SCENE_BYTES, not UTF-8 or not TOML
    (nested too deeply, an integer beyond 64 bits included); unknown keys (with the nearest
    valid one), missing keys, wrong types (a boolean or a string for a number, a float for an
    integer), non-finite numbers, non-positive sizes, values beyond the core's bounds; a tile
    that does not rest on the flanges between the webs, fewer than 5 x 5 cells or more than
    MAX_GRID_SIDE / MAX_GRID_CELLS, cells outside the grid or listed twice, a slab too low for
    a tile to tilt under it, a URDF that is not a readable regular file, an ``extends`` cycle;
    and any warning raised while the worksite is built. ``gco:<name>`` (robot.urdf, extends)
    names a file of the package's assets (ASSETS_DIR)."""
    path = Path(path) if path is not None else DEFAULT_SCENE
    return _worksite(_core.load_worksite(os.fspath(path), str(ASSETS_DIR)), path)


def parse_worksite(raw: dict, path: str | Path) -> Worksite:
    """A scene a program made as a table (gco.room: a room's scene from its base scene)
    validated by the core as the file at `path` would be (its relative paths resolve from
    `path`'s directory); the messages name `path`, without a line (the table has none)."""
    path = Path(path)
    try:
        text = "".join(f"{_toml_key(k)} = {_toml_value(v)}\n" for k, v in raw.items())
    except (TypeError, ValueError, RecursionError) as exc:
        raise ValueError(f"{_shown_path(path)}: not a scene table ({_one_line(str(exc))})") from None
    return _worksite(_core.parse_worksite(text, os.fspath(path), str(ASSETS_DIR), False), path)


def _toml_key(key: Any) -> str:
    return _toml_string(str(key))


def _toml_string(s: str) -> str:
    # JSON's escapes are TOML's basic-string escapes; TOML also wants DEL escaped
    return json.dumps(s, ensure_ascii=False).replace("\x7f", "\\u007f")


def _toml_value(v: Any) -> str:
    """`v` (what tomllib returns, or numpy values) as an inline TOML value."""
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, numbers.Integral):
        return str(int(v))
    if isinstance(v, numbers.Real):
        v = float(v)
        return repr(v) if math.isfinite(v) else "nan" if v != v else "inf" if v > 0 else "-inf"
    if isinstance(v, str):
        return _toml_string(v)
    if isinstance(v, np.ndarray):
        return _toml_value(v.tolist())
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {_toml_value(x)}" for k, x in v.items()) + "}"
    if hasattr(v, "isoformat"):  # tomllib's dates and times
        return v.isoformat()
    raise TypeError(f"a {type(v).__name__} is no TOML value")


def _shown_path(path: Path) -> str:
    s = str(path)
    return s if s.isprintable() else repr(s)


def _one_line(text: str) -> str:
    return " ".join(text.split()) if not text.isprintable() else text


def _worksite(d, path: Path) -> Worksite:
    """The Worksite of the core's description `d` of the scene file `path`: one ValueError
    naming the file for anything that goes wrong while it is built (a warning included)."""
    where = _shown_path(path)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            return _build(d, path)
    except Warning as exc:  # numpy or anything else warned: a scene that is not what it seems
        raise ValueError(f"{where}: {type(exc).__name__} while validating the scene: "
                         f"{_one_line(str(exc))}") from None
    except ValueError as exc:
        raise ValueError(f"{where}: {_one_line(str(exc))}") from None


def _build(d, path: Path) -> Worksite:
    from .cycle import Feed, Tool

    base_pose = pose(d.base_position, quat_rpy(0.0, 0.0, math.radians(
        d.base_yaw if d.base_yaw is not None else 0.0)))
    obstacles: list[Box] = []
    for ob in d.obstacles:
        rpy = np.radians(ob.rpy)
        obstacles.append((ob.name, ob.size, pose(ob.position, quat_rpy(*rpy))))
    t = d.tolerance
    tolerance = Tolerance.from_table({k: getattr(t, k) for k in (
        "tee_offset", "tee_twist", "grid_offset", "grid_rotation", "plane_height", "tile_size",
        "seed")})
    feed = None
    if d.feed is not None:
        f = d.feed
        feed = Feed(position=f.position, yaw=math.radians(f.yaw if f.yaw is not None else 0.0),
                    **{k: getattr(f, k) for k in ("lift", "approach", "slide", "rail")
                       if getattr(f, k) is not None})
    tool = Tool(**{k: getattr(d.tool, k) for k in (
        "mass", "com", "inertia", "vacuum_output", "vacuum_switch", "switch_timeout", "grip",
        "settle", "retract", "stop") if d.tool is not None and getattr(d.tool, k) is not None})
    return Worksite(
        path=path.resolve(), module=d.module, rows=d.rows, cols=d.cols, origin=d.origin,
        plane_height=d.plane_height, tee_width=d.tee_width, tee_depth=d.tee_depth,
        flange_thickness=d.flange_thickness, web_thickness=d.web_thickness,
        slab_height=d.slab_height, slab_thickness=d.slab_thickness, tile_size=d.tile_size,
        tile_mass=d.tile_mass if d.tile_mass is not None else 1.6, urdf=Path(d.urdf),
        base_link=d.base_link or "base_link", tip_link=d.tip_link or "tcp",
        base_pose=base_pose, platform_size=d.platform_size,
        demonstration_cells=[tuple(c) for c in d.demonstration_cells],
        target_cells=[tuple(c) for c in d.target_cells],
        obstacles=obstacles, tolerance=tolerance, feed=feed, tool=tool,
    )
