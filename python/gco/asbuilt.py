"""The as-built worksite: a seeded draw of how a real grid departs from its drawing.

A worksite file describes the design. Its ``[tolerance]`` table (:class:`Tolerance`) gives the
standard deviation of each departure a real site has; :meth:`AsBuilt.draw` draws one site from
it, seeded, and :meth:`gco.worksite.Worksite.boxes` builds the boxes of that site
(``as_built=``). Only the PyBullet world that judges an outcome (:class:`gco.sim.World`) is
built as-built: the planner, the demonstrations and the pre-approval validation know the design,
or the sensor's estimate of a cell once it has been measured (:mod:`gco.sensing`).

The departures, each drawn from a normal distribution with the table's sigma:

- each tee's own lateral offset (``tee_offset``, m): a main tee (along x) moves in y, a cross
  tee (along y) in x, the whole tee at once. It moves the two openings beside it in opposite
  ways: one grows, the other shrinks, and a tile in the shrunk one has less play to its webs;
- each tee's twist (``tee_twist``, degrees): a roll about its own long axis, about the middle
  of its flange's underside: the flange tilts, the web leans;
- the whole grid's offset (``grid_offset``, m, in x and in y) and rotation about z
  (``grid_rotation``, degrees, about the grid's centre): the setting-out of the grid against
  the drawing (and against the robot's own map of the site);
- the grid plane's height (``plane_height``, m): hangers set high or low;
- the tile's size (``tile_size``, m, each side on its own; the thickness stays).

The first three are the parts' own tolerances (factory-made: slot spacing and clip play,
section squareness, tile size; ASTM C635 and EN 13964 set them for products), the last three
the installation's (setting-out and levelling; ASTM C636 practice). A worse site is set out and
levelled worse; its parts are the same: :meth:`Tolerance.at_level` scales the installation's
errors only. A draw is a set of standard normal variates scaled by the sigmas, so one key gives
the same site at every level, only further off.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ._pose import pose, quat_axis_angle, quat_mul, quat_rotate

#: A gco.worksite.Worksite (not imported: the worksite module imports this one) and its Box.
Worksite = Any
Box = tuple

#: The [tolerance] keys, their units in the TOML file and what they are.
TOLERANCE_KEYS = {
    "tee_offset": "m: sigma of each tee's own lateral offset",
    "tee_twist": "degrees: sigma of each tee's roll about its long axis",
    "grid_offset": "m: sigma of the whole grid's offset, in x and in y",
    "grid_rotation": "degrees: sigma of the whole grid's rotation about z",
    "plane_height": "m: sigma of the grid plane's height error",
    "tile_size": "m: sigma of each side of the tile",
}
STREAM = 0x6173_6275  # "asbu": the as-built draws' own seed stream


@dataclass(frozen=True)
class Tolerance:
    """Sigmas of the as-built departures (see the module docstring). Lengths in m, angles in
    radians (the TOML file gives degrees). All zero: the site is built to the drawing."""

    tee_offset: float = 0.0
    tee_twist: float = 0.0
    grid_offset: float = 0.0
    grid_rotation: float = 0.0
    plane_height: float = 0.0
    tile_size: float = 0.0
    seed: int = 0

    def __post_init__(self):
        for key in TOLERANCE_KEYS:
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"tolerance.{key}: must be a finite number >= 0, got {v!r}")

    @classmethod
    def from_table(cls, table: dict) -> "Tolerance":
        """From a parsed [tolerance] table (degrees for the angles); ValueError names a bad
        key."""
        for key in table:
            if key not in TOLERANCE_KEYS and key != "seed":
                raise ValueError(f"unknown key 'tolerance.{key}' (expected one of "
                                 f"{sorted([*TOLERANCE_KEYS, 'seed'])})")
        vals = {}
        for key in TOLERANCE_KEYS:
            v = table.get(key, 0.0)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                raise ValueError(f"tolerance.{key}: expected a finite number >= 0, got {v!r}")
            vals[key] = math.radians(v) if key in ("tee_twist", "grid_rotation") else float(v)
        seed = table.get("seed", 0)
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ValueError(f"tolerance.seed: expected an integer >= 0, got {seed!r}")
        return cls(**vals, seed=seed)

    @property
    def is_zero(self) -> bool:
        return all(getattr(self, k) == 0.0 for k in TOLERANCE_KEYS)

    @property
    def tee_position(self) -> float:
        """Sigma (m) of a tee's lateral departure from its drawn line, all causes together
        (the grid's offset and its own): the figure a tolerance level names."""
        return math.hypot(self.grid_offset, self.tee_offset)

    def scaled(self, factor: float) -> "Tolerance":
        if not (factor >= 0 and math.isfinite(factor)):
            raise ValueError(f"factor must be a finite number >= 0, got {factor}")
        return replace(self, **{k: getattr(self, k) * factor for k in TOLERANCE_KEYS})

    def at_level(self, tee_position: float) -> "Tolerance":
        """The site whose tees depart from their drawn lines with sigma `tee_position` (m, all
        causes): the installation's errors (grid offset, and its rotation and plane height in
        proportion) scaled to make up what the parts' own tee offset leaves; the parts' own
        tolerances as in the table. 0 is the drawing itself (every sigma 0)."""
        if not (tee_position >= 0 and math.isfinite(tee_position)):
            raise ValueError(f"tee_position must be a finite number >= 0, got {tee_position}")
        if tee_position == 0:
            return self.scaled(0.0)
        if self.grid_offset == 0:
            raise ValueError("tolerance: a level needs grid_offset > 0 to scale from")
        if tee_position < self.tee_offset:
            raise ValueError(f"tolerance: a level of {tee_position * 1000:g} mm is below the "
                             f"tees' own offset ({self.tee_offset * 1000:g} mm)")
        grid = math.sqrt(tee_position ** 2 - self.tee_offset ** 2)
        f = grid / self.grid_offset
        return replace(self, grid_offset=grid, grid_rotation=self.grid_rotation * f,
                       plane_height=self.plane_height * f)


def _rng(seed: int, key) -> np.random.Generator:
    entropy = [int(seed), *(zlib.crc32(str(k).encode()) for k in key)]
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(entropy, spawn_key=(STREAM,))))


def _rotate_about(p7: np.ndarray, q: np.ndarray, pivot: np.ndarray) -> np.ndarray:
    return pose(pivot + quat_rotate(q, p7[:3] - pivot), quat_mul(q, p7[3:]))


@dataclass(frozen=True)
class AsBuilt:
    """One as-built site of a worksite: every departure, drawn. Lengths m, angles rad.

    ``main_offset[k]`` moves main tee k in y, ``cross_offset[k]`` cross tee k in x; the twists
    roll them about their own axes; the grid then turns by ``grid_rotation`` about ``pivot``
    (x, y) and moves by ``grid_offset`` (x, y) and ``plane_offset`` (z)."""

    main_offset: np.ndarray
    cross_offset: np.ndarray
    main_twist: np.ndarray
    cross_twist: np.ndarray
    grid_offset: np.ndarray
    grid_rotation: float
    plane_offset: float
    tile_size: np.ndarray
    pivot: np.ndarray

    @classmethod
    def design(cls, ws: Worksite) -> "AsBuilt":
        """The site built exactly to the drawing."""
        return cls.draw(ws, Tolerance())

    @classmethod
    def draw(cls, ws: Worksite, tolerance: Tolerance, key=()) -> "AsBuilt":
        """The site drawn from `tolerance`, seeded by its seed and `key` (any values with a
        stable str, e.g. a case's seed and target cell): the same key gives the same
        standard normal variates at every tolerance."""
        rng = _rng(tolerance.seed, tuple(key))
        z = rng.standard_normal(2 * (ws.rows + 1) + 2 * (ws.cols + 1) + 6)
        i = 0

        def take(n: int) -> np.ndarray:
            nonlocal i
            out = z[i:i + n]
            i += n
            return out

        t = tolerance
        main, cross = take(ws.rows + 1) * t.tee_offset, take(ws.cols + 1) * t.tee_offset
        main_tw, cross_tw = take(ws.rows + 1) * t.tee_twist, take(ws.cols + 1) * t.tee_twist
        offset = take(2) * t.grid_offset
        rot = float(take(1)[0]) * t.grid_rotation
        dz = float(take(1)[0]) * t.plane_height
        size = np.asarray(ws.tile_size, float).copy()
        size[:2] += take(2) * t.tile_size
        lo, hi = ws.extent
        return cls(main, cross, main_tw, cross_tw, offset, rot, dz, size, (lo + hi) / 2.0)

    @classmethod
    def rigid(cls, ws: Worksite, offset, rotation: float, plane_offset: float,
              pivot=None) -> "AsBuilt":
        """A grid moved as a whole: by `offset` (x, y), turned by `rotation` about `pivot`
        (default the grid's centre), raised by `plane_offset`: how a measured cell is given to
        the planner's scene (:meth:`gco.sensing.CellEstimate.as_built`)."""
        zeros = cls.design(ws)
        return replace(zeros, grid_offset=np.asarray(offset, float).copy(),
                       grid_rotation=float(rotation), plane_offset=float(plane_offset),
                       pivot=zeros.pivot if pivot is None else np.asarray(pivot, float).copy())

    # --- geometry ---------------------------------------------------------------------------
    def _grid(self, p7: np.ndarray) -> np.ndarray:
        """The whole grid's rotation and offset applied to a pose."""
        pivot = np.array([self.pivot[0], self.pivot[1], 0.0])
        out = _rotate_about(p7, quat_axis_angle((0, 0, 1), self.grid_rotation), pivot)
        out[:3] += [self.grid_offset[0], self.grid_offset[1], self.plane_offset]
        return out

    def _tee(self, kind: str, k: int, p7: np.ndarray, plane_height: float) -> np.ndarray:
        """Tee k's own offset and twist applied to a pose of one of its boxes."""
        p7 = np.asarray(p7, float).copy()
        if kind == "main":  # along x: offset in y, roll about x
            p7[1] += self.main_offset[k]
            axis, twist = (1.0, 0.0, 0.0), self.main_twist[k]
        else:  # along y: offset in x, roll about y
            p7[0] += self.cross_offset[k]
            axis, twist = (0.0, 1.0, 0.0), self.cross_twist[k]
        pivot = np.array([p7[0], p7[1], plane_height])  # on the flange underside's centre line
        return _rotate_about(p7, quat_axis_angle(axis, twist), pivot)

    def place(self, box: Box, plane_height: float) -> Box:
        """A design box of :meth:`Worksite.boxes` where this site has it: the grid's boxes
        moved, the slab and the obstacles as drawn (they are not part of the grid)."""
        name, size, p7 = box
        for kind in ("main", "cross"):
            prefix = f"{kind}_tee_"
            if name.startswith(prefix):
                k = int(name[len(prefix):].split("_")[0])
                return name, size, self._grid(self._tee(kind, k, p7, plane_height))
        return box

    def cell_center(self, ws: Worksite, row: int, col: int) -> np.ndarray:
        """(x, y, z) of the real cell's centre on the real grid plane: midway between its
        four tees, moved with the grid."""
        c = np.asarray(ws.cell_center(row, col), float).copy()
        c[0] += (self.cross_offset[col] + self.cross_offset[col + 1]) / 2.0
        c[1] += (self.main_offset[row] + self.main_offset[row + 1]) / 2.0
        return self._grid(pose(c))[:3]

    def cell_target(self, ws: Worksite, row: int, col: int) -> np.ndarray:
        """The seated tile pose in the real cell (row, col): on the real flanges, turned with
        the grid."""
        c = self.cell_center(ws, row, col)
        z = c[2] + ws.flange_thickness + float(self.tile_size[2]) / 2.0
        return pose([c[0], c[1], z], quat_axis_angle((0, 0, 1), self.grid_rotation))

    def opening(self, ws: Worksite, row: int, col: int) -> np.ndarray:
        """(x, y) widths (m) of the real cell's clear opening between its flanges."""
        module = np.broadcast_to(np.asarray(ws.module, float), (2,))  # square or [x, y]
        return np.array([
            module[0] + self.cross_offset[col + 1] - self.cross_offset[col] - ws.tee_width,
            module[1] + self.main_offset[row + 1] - self.main_offset[row] - ws.tee_width])
