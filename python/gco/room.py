"""A room: walls, the grid laid out from a datum, cut border tiles, fixtures and the mobile
platform (``assets/rooms/*.toml``), turned into the worksites gco plans in.

A room file names a base scene (``scene = "../scenes/ceiling_t24.toml"``) for what a room
shares with one cell: the tee profile, the slab, the tile, the robot, the feed and the tool.
Its own tables override or add:

- ``[room]``: ``outline``, the walls' inner faces as a simple polygon (m, room frame, either
  winding), and ``[[room.columns]]``, each an ``outline`` of its own inside the room;
- ``[wall_angle]``: the perimeter molding border tiles rest on, its horizontal ``leg`` (m);
- ``[grid]``: any key of the scene's ``[grid]`` (``plane_height``, the tee profile, ...) and
  the layout: ``datum`` (a point where two grid lines cross), ``module`` (square, or
  ``[x, y]``), ``direction`` (degrees of the main tees from the room's x), the installer's
  ``clearance`` (a border tile is cut to the wall line minus it) and ``min_cut`` (a cut cell
  narrower than it is left for a person); ``[slab]`` and ``[tile]`` as the scene's;
- ``[[fixtures]]``: ``kind`` ``troffer`` (600 x 1200, two cells ``along`` x or y) or
  ``diffuser`` (one cell), its first ``cell`` (row, col: the lowest), the ``height`` of its
  body above the grid; the cells are skipped and the body is an obstacle. Cell (0, 0) is the
  lowest-left cell the outline reaches, rows along the grid's y, columns along its x;
- ``[[obstacles]]``: as a scene's, in the room frame;
- ``[platform]``: the mobile base's ``footprint`` ([x, y] m in the base frame, centred on the
  robot), its ``lift`` (the robot base's height) and the ``margin`` it keeps from walls and
  columns; ``speed`` (m/s) of its moves between stations;
- ``[stations]``: the candidate lattice: ``resolution`` (m) and ``yaws`` (degrees).

Everything is planned in the grid frame (x along the main tees, the datum a grid crossing);
:meth:`Room.to_room` maps a point back. Walls and columns are boxes (``wall_*``,
``column_*``) from the floor to the slab, the wall angle a flange (``wall_angle_*_flange``,
part of the grid), fixtures ``fixture_*``; installed tiles are ``installed_*``. Walls,
columns and installed tiles are structure (never grown by the plans' clearance), fixtures and
obstacles are building services."""

from __future__ import annotations

import dataclasses
import difflib
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ._pose import pose, quat_axis_angle, quat_rpy
from .worksite import MAX_SCENE_BYTES, Box, Worksite, load_worksite, parse_worksite

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

ROOMS_DIR = Path(__file__).resolve().parent / "assets" / "rooms"
if not ROOMS_DIR.is_dir():
    ROOMS_DIR = Path(__file__).resolve().parents[2] / "assets" / "rooms"
DEFAULT_ROOM = ROOMS_DIR / "office.toml"

#: Fixtures by kind: footprint in cells (along the fixture's own axis, across) and the body's
#: default height above the grid (a recessed troffer's housing, a diffuser with its collar).
FIXTURES = {"troffer": ((2, 1), 0.15), "diffuser": ((1, 1), 0.25)}
WALL_THICKNESS = 0.20       # m: the wall boxes behind each face (outside the room)
MIN_BEARING = 0.005         # m a cut tile must rest on the wall angle's leg
MAX_OUTLINE = 200           # vertices of one polygon

_ROOM_GRID_KEYS = {"datum", "module", "direction", "clearance", "min_cut"}
_SCENE_GRID_KEYS = {"plane_height", "tee_width", "tee_depth", "flange_thickness",
                    "web_thickness"}
_TOP = {"scene", "room", "wall_angle", "grid", "slab", "tile", "fixtures", "obstacles",
        "platform", "stations"}
_TABLES = {
    "room": {"name", "outline", "columns"},
    "wall_angle": {"leg"},
    "grid": _ROOM_GRID_KEYS | _SCENE_GRID_KEYS,
    "platform": {"footprint", "lift", "margin", "speed"},
    "stations": {"resolution", "yaws"},
}
_FIXTURE_KEYS = {"kind", "cell", "along", "height"}


class RoomError(ValueError):
    """A room file that cannot be built: the message names the file and what is wrong."""


@dataclass(frozen=True)
class RoomCell:
    """One cell of the room's grid: where its tile goes and whether the robot installs it."""

    cell: tuple[int, int]
    size: np.ndarray            # (x, y, thickness) of its tile, cut or full
    centre: np.ndarray          # (x, y) of the tile's centre, grid frame
    cut: tuple[str, ...] = ()   # the sides cut to a wall or a column: "-x", "+x", "-y", "+y"
    skipped: str = ""           # why the robot does not install it ("" when it does)

    @property
    def installable(self) -> bool:
        return not self.skipped


@dataclass(frozen=True)
class Platform:
    footprint: np.ndarray   # (x, y) m, centred on the robot base, base frame
    lift: float             # m, the robot base's height above the floor
    margin: float           # m kept from walls and columns
    speed: float            # m/s between stations


@dataclass(frozen=True)
class Room:
    """A validated room, in the grid frame."""

    path: Path
    name: str
    scene: Worksite                 # the base worksite: the room's grid, walls, fixtures, obstacles
    outline: np.ndarray             # (N, 2) the walls' faces, counter-clockwise
    columns: list[np.ndarray]       # each (M, 2), clockwise (the room on the left of each edge)
    direction: float                # rad, the grid's x from the room's x
    datum: np.ndarray               # (2,) room frame
    cells: dict[tuple[int, int], RoomCell]
    fixtures: list[tuple[str, list[tuple[int, int]], Box]]
    platform: Platform
    resolution: float
    yaws: tuple[float, ...]         # rad
    leg: float
    clearance: float
    min_cut: float

    # --- frames ------------------------------------------------------------------------
    def to_room(self, xy) -> np.ndarray:
        """Grid-frame (x, y) (..., 2) to the room frame."""
        c, s = math.cos(self.direction), math.sin(self.direction)
        xy = np.asarray(xy, float)
        return np.stack([c * xy[..., 0] - s * xy[..., 1], s * xy[..., 0] + c * xy[..., 1]],
                        -1) + self.datum

    @property
    def installable(self) -> list[tuple[int, int]]:
        return [c for c, rc in self.cells.items() if rc.installable]

    # --- where the robot may stand ------------------------------------------------------
    def stands(self, x: float, y: float, yaw: float) -> bool:
        """Whether the platform at (x, y, yaw) lies inside the walls with its margin, clear of
        every column by the margin."""
        fx, fy = (np.asarray(self.platform.footprint, float) / 2 + self.platform.margin)
        c, s = math.cos(yaw), math.sin(yaw)
        rect = np.array([[x + c * a - s * b, y + s * a + c * b]
                         for a, b in ((-fx, -fy), (fx, -fy), (fx, fy), (-fx, fy))])
        if not all(_inside(p, self.outline) for p in rect):
            return False
        for ring in (self.outline, *self.columns):
            if _rings_cross(rect, ring):
                return False
        for col in self.columns:
            if any(_inside(p, rect) for p in col) or any(_inside(p, col) for p in rect):
                return False
        return True

    def base_pose(self, x: float, y: float, yaw: float) -> np.ndarray:
        return pose([x, y, self.platform.lift], quat_axis_angle((0.0, 0.0, 1.0), yaw))

    # --- worksites ----------------------------------------------------------------------
    def worksite(self, station=None, cell: tuple[int, int] | None = None,
                 installed=()) -> Worksite:
        """The worksite of the robot at `station` (x, y, yaw), planning `cell` (its tile at its
        own size and seat), with the tiles `installed` ((cell, size, pose) triples) as
        obstacles."""
        ws = self.scene
        kw: dict[str, Any] = {}
        if station is not None:
            kw["base_pose"] = self.base_pose(*station)
        if cell is not None:
            rc = self.cells[tuple(cell)]
            kw["tile_size"] = np.asarray(rc.size, float)
            kw["seats"] = {tuple(cell): np.asarray(rc.centre, float)}
        if installed:
            kw["obstacles"] = [*ws.obstacles, *(
                (f"installed_{r}_{c}", np.asarray(size, float), np.asarray(p, float))
                for (r, c), size, p in installed)]
        return dataclasses.replace(ws, **kw) if kw else ws

    def seated_pose(self, cell: tuple[int, int]) -> np.ndarray:
        rc = self.cells[tuple(cell)]
        return pose([rc.centre[0], rc.centre[1],
                     self.scene.seated_height + float(rc.size[2]) / 2.0])


# ------------------------------------------------------------------------------ geometry
def _area(ring: np.ndarray) -> float:
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _turn(a, b, c) -> float:
    """> 0 where the path a -> b -> c turns left (a convex corner of a counter-clockwise ring)."""
    return float((b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]))


def _segments_cross(a, b, c, d) -> bool:
    """Whether the closed segments ab and cd intersect (touching included)."""
    def orient(p, q, r):
        v = (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
        return 0 if abs(v) < 1e-12 else (1 if v > 0 else -1)

    def on(p, q, r):
        return (min(p[0], r[0]) - 1e-12 <= q[0] <= max(p[0], r[0]) + 1e-12
                and min(p[1], r[1]) - 1e-12 <= q[1] <= max(p[1], r[1]) + 1e-12)

    o1, o2, o3, o4 = orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b)
    if o1 != o2 and o3 != o4:
        return True
    return ((o1 == 0 and on(a, c, b)) or (o2 == 0 and on(a, d, b))
            or (o3 == 0 and on(c, a, d)) or (o4 == 0 and on(c, b, d)))


def self_intersection(ring: np.ndarray) -> tuple[int, int] | None:
    """The first pair of non-adjacent edges (i, j) of a closed polygon that meet, or None."""
    n = len(ring)
    for i in range(n):
        for j in range(i + 1, n):
            if j == i + 1 or (i == 0 and j == n - 1):
                continue
            if _segments_cross(ring[i], ring[(i + 1) % n], ring[j], ring[(j + 1) % n]):
                return i, j
    return None


def _rings_cross(a: np.ndarray, b: np.ndarray) -> bool:
    return any(_segments_cross(a[i], a[(i + 1) % len(a)], b[j], b[(j + 1) % len(b)])
               for i in range(len(a)) for j in range(len(b)))


def _inside(p, ring: np.ndarray) -> bool:
    """Point strictly inside a polygon (even-odd rule)."""
    x, y = float(p[0]), float(p[1])
    inside = False
    n = len(ring)
    for i in range(n):
        (x1, y1), (x2, y2) = ring[i], ring[(i + 1) % n]
        if (y1 > y) != (y2 > y):
            xc = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
            if xc > x:
                inside = not inside
    return inside


def _clip(ring: np.ndarray, lo, hi) -> np.ndarray:
    """Sutherland-Hodgman: the part of polygon `ring` inside the box [lo, hi] (convex clip
    window, so any subject polygon clips to the right area)."""
    pts = [tuple(p) for p in ring]
    for axis, bound, keep_below in ((0, lo[0], False), (0, hi[0], True), (1, lo[1], False),
                                    (1, hi[1], True)):
        if not pts:
            break
        inside = (lambda q: q[axis] <= bound) if keep_below else (lambda q: q[axis] >= bound)
        out = []
        for k, cur in enumerate(pts):
            prev = pts[k - 1]
            if inside(cur):
                if not inside(prev):
                    out.append(_cut(prev, cur, axis, bound))
                out.append(cur)
            elif inside(prev):
                out.append(_cut(prev, cur, axis, bound))
        pts = out
    return np.array(pts, float).reshape(-1, 2)


def _cut(p, q, axis, bound):
    t = (bound - p[axis]) / (q[axis] - p[axis])
    return tuple(p[i] + t * (q[i] - p[i]) for i in range(2))


# ------------------------------------------------------------------------------- loading
def load_room(path: str | Path | None = None) -> Room:
    """Reads and validates a room file (default: assets/rooms/office.toml). Every problem is
    one RoomError (a ValueError) naming the file and what is wrong."""
    path = Path(path) if path is not None else DEFAULT_ROOM
    where = str(path)
    if not path.is_file():
        raise RoomError(f"room file not found: {where}" if not path.exists()
                        else f"{where}: not a regular file")
    data = path.read_bytes()[:MAX_SCENE_BYTES + 1]
    if len(data) > MAX_SCENE_BYTES:
        raise RoomError(f"{where}: larger than {MAX_SCENE_BYTES} bytes: not a room file")
    from .files import decode_utf8

    try:
        raw = tomllib.loads(decode_utf8(data, path))
    except tomllib.TOMLDecodeError as exc:
        raise RoomError(f"{where}: not valid TOML: {' '.join(str(exc).split())}") from None
    try:
        return _build(raw, path)
    except RoomError as exc:
        raise RoomError(f"{where}: {exc}") from None
    except ValueError as exc:  # the scene's own validation names the file already
        raise RoomError(" ".join(str(exc).split())) from None


def _unknown(key, table: str, valid) -> RoomError:
    near = difflib.get_close_matches(str(key), sorted(valid), n=1)
    hint = f" (did you mean '{near[0]}'?)" if near else ""
    return RoomError(f"unknown key '{table + '.' if table else ''}{key}'{hint}")


def _keys(table, name: str, valid) -> dict:
    if not isinstance(table, dict):
        raise RoomError(f"'{name}' must be a table")
    for k in table:
        if k not in valid:
            raise _unknown(k, name, valid)
    return table


def _number(v, what: str, lo: float = -1e3, hi: float = 1e3, positive: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise RoomError(f"{what} must be a finite number, got {v!r}")
    if positive and not v > 0:
        raise RoomError(f"{what} must be > 0, got {v!r}")
    if not lo <= v <= hi:
        raise RoomError(f"{what} must be in [{lo:g}, {hi:g}], got {v!r}")
    return float(v)


def _polygon(v, what: str) -> np.ndarray:
    if not isinstance(v, list) or not 3 <= len(v) <= MAX_OUTLINE:
        raise RoomError(f"{what} must be a list of 3 to {MAX_OUTLINE} [x, y] points")
    pts = []
    for k, p in enumerate(v):
        if not isinstance(p, list) or len(p) != 2:
            raise RoomError(f"{what}[{k}] must be an [x, y] point, got {p!r}")
        pts.append([_number(c, f"{what}[{k}]") for c in p])
    ring = np.array(pts, float)
    if np.any(np.linalg.norm(ring - np.roll(ring, -1, 0), axis=1) < 1e-6):
        raise RoomError(f"{what} repeats a point")
    bad = self_intersection(ring)
    if bad is not None:
        raise RoomError(f"{what} is not a simple polygon: its edges {bad[0]} and {bad[1]} "
                        "cross (a wall outline must not intersect itself)")
    if abs(_area(ring)) < 1e-6:
        raise RoomError(f"{what} encloses no area")
    return ring


def _rotate(xy, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    xy = np.asarray(xy, float)
    return np.stack([c * xy[..., 0] - s * xy[..., 1], s * xy[..., 0] + c * xy[..., 1]], -1)


def _build(raw: dict, path: Path) -> Room:
    for k in raw:
        if k not in _TOP:
            raise _unknown(k, "", _TOP)
    for name, valid in _TABLES.items():
        _keys(raw.get(name, {}), name, valid)
    if "scene" not in raw or not isinstance(raw["scene"], str):
        raise RoomError("missing 'scene': the base scene file (tee profile, slab, tile, robot, "
                        "feed, tool), relative to the room file")
    scene_path = (path.parent / raw["scene"]).resolve()
    if not scene_path.is_file():
        raise RoomError(f"scene: {raw['scene']!r} not found (relative to the room file)")
    base = load_worksite(scene_path)  # read by the core, like every scene
    room_t = raw.get("room", {})
    if "outline" not in room_t:
        raise RoomError("missing 'room.outline': the walls' faces as [[x, y], ...]")
    outline_room = _polygon(room_t["outline"], "room.outline")
    columns_room = []
    cols_t = room_t.get("columns", [])
    if not isinstance(cols_t, list):
        raise RoomError("'room.columns' must be an array of tables")
    for k, c in enumerate(cols_t):
        _keys(c, f"room.columns[{k}]", {"outline"})
        ring = _polygon(c.get("outline"), f"room.columns[{k}].outline")
        if not all(_inside(p, outline_room) for p in ring) or _rings_cross(ring, outline_room):
            raise RoomError(f"room.columns[{k}] is not inside the room's outline")
        columns_room.append(ring)

    g = dict(raw.get("grid", {}))
    for key in ("datum", "module"):
        if key not in g:
            raise RoomError(f"missing 'grid.{key}'")
    datum = np.array([_number(c, "grid.datum") for c in g["datum"]], float) \
        if isinstance(g["datum"], list) and len(g["datum"]) == 2 else None
    if datum is None:
        raise RoomError(f"grid.datum must be [x, y], got {g['datum']!r}")
    m = g["module"]
    module = np.array([m, m] if not isinstance(m, list) else m, dtype=object)
    if len(module) != 2:
        raise RoomError(f"grid.module must be a number or [x, y], got {m!r}")
    module = np.array([_number(v, "grid.module", 0.1, 5.0, positive=True) for v in module])
    direction = math.radians(_number(g.get("direction", 0.0), "grid.direction", -360, 360))
    clearance = _number(g.get("clearance", 0.006), "grid.clearance", 0.0, 0.1)
    min_cut = _number(g.get("min_cut", 0.15), "grid.min_cut", 0.0, 5.0)
    leg = _number(raw.get("wall_angle", {}).get("leg", 0.022), "wall_angle.leg", 0.0, 0.2,
                  positive=True)
    if leg - clearance < MIN_BEARING:
        raise RoomError(f"wall_angle.leg {leg * 1000:g} mm minus grid.clearance "
                        f"{clearance * 1000:g} mm leaves a cut tile under {MIN_BEARING * 1000:g}"
                        " mm to rest on")

    # the grid frame: datum at the origin, x along the main tees
    outline = _rotate(outline_room - datum, -direction)
    if _area(outline) < 0:
        outline = outline[::-1].copy()
    columns = []
    for ring in columns_room:
        ring = _rotate(ring - datum, -direction)
        columns.append(ring if _area(ring) < 0 else ring[::-1].copy())
    lo, hi = outline.min(0), outline.max(0)
    c0, r0 = (int(math.floor(lo[i] / module[i] + 1e-9)) for i in (0, 1))
    c1, r1 = (int(math.ceil(hi[i] / module[i] - 1e-9)) for i in (0, 1))
    cols, rows = c1 - c0, r1 - r0
    # cell (0, 0) is the lowest-left the outline reaches; a scene has at least 5 x 5 cells, so
    # a smaller room's grid runs on past its walls (tees in no one's way)
    pad = [max(0, 5 - cols), max(0, 5 - rows)]
    origin = np.array([c0 * module[0], r0 * module[1]])
    c_off, r_off = 0, 0

    # the room's scene: the base scene extended (gco.worksite: tables merge key by key, paths
    # stay relative to the file that states them), its cells and obstacles the room's own
    scene: dict[str, Any] = {
        "extends": str(scene_path),
        "grid": {**{k: g[k] for k in _SCENE_GRID_KEYS if k in g},
                 "module": [float(module[0]), float(module[1])], "rows": rows + pad[1],
                 "cols": cols + pad[0], "origin": [float(origin[0]), float(origin[1])]},
        "cells": {"demonstration": [], "targets": []}, "obstacles": []}
    for t in ("slab", "tile"):
        if t in raw:
            scene[t] = dict(raw[t])
    plat = raw.get("platform", {})
    lift = _number(plat.get("lift", float(base.base_pose[2])), "platform.lift", 0.0, 10.0)
    footprint = plat.get("footprint", [0.9, 0.9])
    if not isinstance(footprint, list) or len(footprint) != 2:
        raise RoomError(f"platform.footprint must be [x, y], got {footprint!r}")
    footprint = np.array([_number(v, "platform.footprint", 0.0, 20.0, positive=True)
                          for v in footprint])
    scene["robot"] = {"base_position": [0.0, 0.0, lift], "base_yaw": 0.0,
                      "platform_size": [float(footprint[0]), float(footprint[1]), lift]}
    obstacles = raw.get("obstacles", [])
    if not isinstance(obstacles, list):
        raise RoomError("'obstacles' must be an array of tables")
    moved = []
    for k, ob in enumerate(obstacles):  # into the grid frame, then the scene validates them
        ob = dict(_keys(ob, f"obstacles[{k}]", {"name", "size", "position", "rpy"}))
        p = ob.get("position")
        if isinstance(p, list) and len(p) == 3:
            xy = _rotate(np.array([_number(p[0], f"obstacles[{k}].position"),
                                   _number(p[1], f"obstacles[{k}].position")]) - datum,
                         -direction)
            ob["position"] = [float(xy[0]), float(xy[1]), p[2]]
        rpy = ob.get("rpy", [0.0, 0.0, 0.0])
        if isinstance(rpy, list) and len(rpy) == 3 and not isinstance(rpy[2], bool):
            ob["rpy"] = [rpy[0], rpy[1], _number(rpy[2], f"obstacles[{k}].rpy")
                         - math.degrees(direction)]
        moved.append(ob)
    scene["obstacles"] = moved
    ws = parse_worksite(scene, path)

    cells = _layout(ws, outline, columns, (r_off, c_off), (rows, cols), clearance, min_cut)
    fixtures, taken = _fixtures(raw.get("fixtures", []), ws, cells)
    for cell, why in taken.items():
        cells[cell] = dataclasses.replace(cells[cell], skipped=why)
    boxes = [*_walls(ws, outline, columns, leg), *(b for _, _, b in fixtures)]
    ws = dataclasses.replace(ws, obstacles=[*ws.obstacles, *boxes])

    st = raw.get("stations", {})
    resolution = _number(st.get("resolution", 0.3), "stations.resolution", 0.05, 10.0)
    yaws = st.get("yaws", [0.0, 90.0, 180.0, 270.0])
    if not isinstance(yaws, list) or not 1 <= len(yaws) <= 36:
        raise RoomError("stations.yaws must be a list of 1 to 36 angles (degrees)")
    yaws = tuple(math.radians(_number(y, "stations.yaws", -360, 360)) for y in yaws)
    platform = Platform(footprint, lift,
                        _number(plat.get("margin", 0.10), "platform.margin", 0.0, 5.0),
                        _number(plat.get("speed", 0.5), "platform.speed", 0.01, 10.0,
                                positive=True))
    name = room_t.get("name", path.stem)
    if not isinstance(name, str) or not name.isprintable() or len(name) > 64:
        raise RoomError("room.name must be one printable line of at most 64 characters")
    room = Room(path, name, ws, outline, columns, direction, datum, cells, fixtures, platform,
                resolution, yaws, leg, clearance, min_cut)
    if not room.installable:
        raise RoomError("no cell the robot can install: every cell is a fixture, or cut under "
                        f"grid.min_cut ({min_cut:g} m), or not a rectangle")
    return room


def _layout(ws: Worksite, outline, columns, offset, shape, clearance: float,
            min_cut: float) -> dict[tuple[int, int], RoomCell]:
    """Every cell the walls leave some of: full, cut (its tile sized to the wall line minus the
    clearance, on each side a wall or a column crosses) or skipped with why."""
    m = np.asarray(ws.module, float)
    full = np.asarray(ws.tile_size, float)
    out = {}
    r_off, c_off = offset
    for r in range(shape[0]):
        for c in range(shape[1]):
            row, col = r + r_off, c + c_off
            lo = ws.origin + np.array([col * m[0], row * m[1]])
            hi = lo + m
            part = _clip(outline, lo, hi)
            if len(part) < 3 or abs(_area(part)) < 1e-9:
                continue
            area = abs(_area(part)) - sum(abs(_area(_clip(k, lo, hi))) for k in columns
                                          if len(_clip(k, lo, hi)) >= 3)
            if area < 1e-6:
                continue
            blo, bhi = part.min(0), part.max(0)
            for k in columns:  # a column filling a whole side strip of the cell cuts it
                kp = _clip(k, blo, bhi)
                if len(kp) < 3:
                    continue
                klo, khi = kp.min(0), kp.max(0)
                for a in (0, 1):
                    b = 1 - a
                    if klo[b] <= blo[b] + 1e-9 and khi[b] >= bhi[b] - 1e-9:
                        if klo[a] <= blo[a] + 1e-9:
                            blo[a] = max(blo[a], khi[a])
                        elif khi[a] >= bhi[a] - 1e-9:
                            bhi[a] = min(bhi[a], klo[a])
            size, centre, cut = full.copy(), (lo + hi) / 2, []
            rect = float(np.prod(np.maximum(bhi - blo, 0.0)))
            if abs(rect - area) > 1e-6 * max(1.0, rect):
                out[(row, col)] = RoomCell((row, col), size, centre, (),
                                           "the walls leave a cell that is not a rectangle "
                                           "(a corner or a column inside it): cut by hand")
                continue
            for a, axis in ((0, "x"), (1, "y")):
                low = lo[a] + (m[a] - full[a]) / 2
                high = hi[a] - (m[a] - full[a]) / 2
                cuts = [blo[a] > lo[a] + 1e-9, bhi[a] < hi[a] - 1e-9]
                if cuts[0]:
                    low = blo[a] + clearance
                    cut.append(f"-{axis}")
                if cuts[1]:
                    high = bhi[a] - clearance
                    cut.append(f"+{axis}")
                if any(cuts):  # an uncut side keeps the tile's size exactly
                    size[a], centre[a] = high - low, (high + low) / 2
            skipped = ""
            narrow = min(size[0], size[1])
            if cut and narrow < min_cut:
                skipped = (f"cut to {narrow:.3f} m, narrower than grid.min_cut "
                           f"{min_cut:g} m: cut and laid by hand")
            out[(row, col)] = RoomCell((row, col), size, centre, tuple(cut), skipped)
    return out


def _fixtures(table, ws: Worksite, cells) -> tuple[list, dict]:
    if not isinstance(table, list):
        raise RoomError("'fixtures' must be an array of tables")
    out, taken = [], {}
    m = np.asarray(ws.module, float)
    for k, f in enumerate(table):
        _keys(f, f"fixtures[{k}]", _FIXTURE_KEYS)
        kind = f.get("kind")
        if kind not in FIXTURES:
            raise RoomError(f"fixtures[{k}].kind must be one of {sorted(FIXTURES)}, got {kind!r}")
        (n_along, n_across), height = FIXTURES[kind]
        along = f.get("along", "y")
        if along not in ("x", "y"):
            raise RoomError(f"fixtures[{k}].along must be 'x' or 'y', got {along!r}")
        height = _number(f.get("height", height), f"fixtures[{k}].height", 0.0, 5.0,
                         positive=True)
        cell = f.get("cell")
        if (not isinstance(cell, list) or len(cell) != 2
                or not all(isinstance(v, int) and not isinstance(v, bool) for v in cell)):
            raise RoomError(f"fixtures[{k}].cell must be [row, col] integers, got {cell!r}")
        nx, ny = (n_along, n_across) if along == "x" else (n_across, n_along)
        covered = [(cell[0] + i, cell[1] + j) for i in range(ny) for j in range(nx)]
        for c in covered:
            rc = cells.get(c)
            if rc is None:
                raise RoomError(f"fixtures[{k}] ({kind} at cell {tuple(cell)}) covers cell {c}, "
                                "outside the room's grid")
            if rc.cut:
                raise RoomError(f"fixtures[{k}] ({kind}) covers cell {c}, a cut border cell: a "
                                "fixture needs whole cells")
            if c in taken:
                raise RoomError(f"fixtures[{k}] ({kind}) overlaps another fixture at cell {c}")
            taken[c] = f"a {kind} (fixtures[{k}])"
        lo = ws.origin + np.array([cell[1] * m[0], cell[0] * m[1]])
        size = np.array([nx * m[0] - ws.tee_width, ny * m[1] - ws.tee_width, height])
        centre = lo + np.array([nx * m[0], ny * m[1]]) / 2
        box = (f"fixture_{k}_{kind}", size,
               pose([centre[0], centre[1], ws.seated_height + height / 2]))
        out.append((kind, covered, box))
    return out, taken


def _walls(ws: Worksite, outline, columns, leg: float) -> list[Box]:
    """Wall and column boxes (floor to slab, behind each face) and the wall angle's flange
    (on the room's side of each face, at the grid plane)."""
    out: list[Box] = []
    top = ws.slab_height
    for name, ring in (("wall", outline), *((f"column_{k}", r) for k, r in enumerate(columns))):
        n = len(ring)
        t = WALL_THICKNESS
        for e in range(n):
            a, b = ring[e], ring[(e + 1) % n]
            d = b - a
            length = float(np.hypot(*d))
            u = d / length
            right = np.array([u[1], -u[0]])  # outside the room: the room is on the left
            yaw = math.atan2(u[1], u[0])
            q = quat_rpy(0.0, 0.0, yaw)
            # past a convex corner the box runs on to close it; at a reflex corner it stops
            # (running on would enter the room)
            ext = [t if _turn(ring[e - 1], a, b) > 0 else 0.0,
                   t if _turn(a, b, ring[(e + 2) % n]) > 0 else 0.0]
            mid = (a + b) / 2 + u * (ext[1] - ext[0]) / 2
            w = mid + right * t / 2
            out.append((f"{name}_{e}", np.array([length + sum(ext), t, top]),
                        pose([w[0], w[1], top / 2], q)))
            mid = (a + b) / 2
            f = mid - right * leg / 2
            out.append((f"wall_angle_{name}_{e}_flange",
                        np.array([length, leg, ws.flange_thickness]),
                        pose([f[0], f[1], ws.plane_height + ws.flange_thickness / 2], q)))
    return out


__all__ = ["DEFAULT_ROOM", "FIXTURES", "Platform", "Room", "RoomCell", "RoomError", "load_room",
           "self_intersection"]
