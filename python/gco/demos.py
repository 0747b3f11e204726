"""Demonstration files: one CSV per demonstration and an NPZ bundle of several.

CSV: a ``# frame: <link>`` line (the link whose poses these are; a file without one is read as
``tcp``, the tool's tip, which gco learns from: poses of another link fixed to it through fixed
joints of the robot's URDF, ``tool0`` or ``flange``, are converted to the tcp on load with the
C++ core's gco.fixed_transform; a link that moves against the tcp is refused, naming the joint),
then the header ``t,x,y,z,qx,qy,qz,qw``
(extra columns are ignored, missing or repeated ones are an error), one row per sample, every
row with as many fields as the header: time (s) and the tcp pose in the world frame (m, unit
quaternion x, y, z, w). UTF-8 (a leading byte-order mark is allowed), LF or CRLF line ends,
blank lines skipped. A number is a decimal literal: an optional sign, digits with an optional
fraction, an optional exponent (``-1.25``, ``.5``, ``3e-4``), spaces or tabs around it allowed;
nothing else (no empty field, no ``1_0``, no hex, no inf or nan).

NPZ bundle: ``names`` (k,), ``cells`` (k, 2) integers, ``lengths`` (k,) and the concatenated
``time`` (sum,), ``positions`` (sum, 3), ``orientations`` (sum, 4), plus ``scene`` (the worksite
file name) and ``seed``; written bundles also hold ``data_sha256`` (a checksum of the arrays,
checked on load) and, as a directory's cache, ``source_sha256`` (the content hash of the CSVs it
was built from).

Resources are bounded before anything is allocated: a CSV of at most MAX_CSV_BYTES, lines of at
most MAX_LINE_BYTES bytes (Python csv's field limit), at most MAX_SAMPLES samples in a file,
MAX_DEMOS demonstrations in a bundle, cells 0 <= row, col < MAX_CELL, names of at most MAX_NAME
printable characters; an NPZ whose members (their zip sizes or their .npy headers) declare more
than MAX_NPZ_BYTES is refused unread.

Writes are atomic (a temporary file in the same directory, then os.replace): a crash or
Ctrl-C never leaves a half-written file. Loading validates what it reads and raises ValueError,
one line naming the file (and the row): a missing column, a non-number, NaN or inf, a non-unit
quaternion, time that does not increase, a corrupt or oversized file. Loaded demonstrations are
``gco.Demonstration`` objects (validated again by the C++ core).
"""

from __future__ import annotations

import hashlib
import io
import operator
import os
import re
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from .atomic import write_bytes
from .files import Member, read_bounded, read_npz
from .files import one_line as _one_line
from .files import where as _where

COLUMNS = ("t", "x", "y", "z", "qx", "qy", "qz", "qw")
FRAME = "tcp"
QUATERNION_TOLERANCE = 1e-3

# Bounds (checked before allocating).
MAX_CSV_BYTES = 64 * 2**20        # one CSV file
MAX_LINE_BYTES = 131072           # one CSV line (Python csv's field_size_limit default)
MAX_SAMPLES = 4_000_000           # samples in one CSV or one bundle (64 bytes each)
MAX_DEMOS = 10_000                # demonstrations in one bundle or directory
MAX_NPZ_BYTES = 256 * 2**20       # an NPZ file, and the sum of the members it reads
MAX_CELL = 10**6                  # 0 <= row, col < MAX_CELL
MAX_NAME = 128                    # characters of a demonstration's name
MAX_SCENE = 256                   # characters of the scene's file name
MAX_COORDINATE = 1e12             # |position| in metres (the C++ core's bound)
MAX_TIME = 1e15                   # |time| in seconds (the C++ core's bound)
CACHE = "demos.npz"


def _short(s: str, n: int = 40) -> str:
    """repr of a field, cut to about n characters (a huge field makes a short message)."""
    return repr(s) if len(s) <= n else repr(s[:n]) + f"... ({len(s)} characters)"


def _demonstration(time, positions, orientations):
    from ._core import Demonstration

    try:
        return Demonstration(np.ascontiguousarray(time, float), np.ascontiguousarray(positions, float),
                             np.ascontiguousarray(orientations, float))
    except (ValueError, RuntimeError) as exc:
        raise ValueError(str(exc)) from None


def _check_rows(where: str, t: np.ndarray, p: np.ndarray, q: np.ndarray, first_row: int = 2,
                lines: Sequence[int] | None = None) -> None:
    """Row-level validation naming the file row: lines[i] when given (a CSV with blank lines
    skipped), else first_row + i (CSV: 2). The core's gco::check_demonstration_rows."""
    from ._core import check_demonstration_rows

    check_demonstration_rows(where, t, p, q, first_row, [] if lines is None else list(lines))


def _arrays(demo) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    if hasattr(demo, "time"):
        return np.asarray(demo.time, float), np.asarray(demo.positions, float), \
            np.asarray(demo.orientations, float)
    t, p, q = demo
    return np.asarray(t, float), np.asarray(p, float), np.asarray(q, float)


# --- CSV ---------------------------------------------------------------------------------------
# Parsed in the core (gco/demonstration_files.hpp: Python's csv module's reading, the decimal
# grammar, the frame line, the row checks); converted to the tcp here.


def csv_text(time, positions, orientations) -> str:
    """The CSV text of one demonstration (17 significant digits: a lossless round trip)."""
    t, p, q = np.asarray(time, float), np.asarray(positions, float), np.asarray(orientations, float)
    _check_rows("demonstration", t, p, q)
    out = io.StringIO()
    out.write(f"# frame: {FRAME}\n" + ",".join(COLUMNS) + "\n")
    for row in np.column_stack([t, p, q]):
        out.write(",".join(repr(float(v)) for v in row) + "\n")
    return out.getvalue()


def save_csv_frame(path: str | Path, demo, frame: str = FRAME) -> None:
    """Writes one demonstration whose poses are of link `frame` (its ``# frame:`` line)."""
    if not _LINK.fullmatch(frame):
        raise ValueError(f"frame {frame!r} is not a link name")
    t, p, q = _arrays(demo)
    text = csv_text(t, p, q).replace(f"# frame: {FRAME}\n", f"# frame: {frame}\n", 1)
    write_bytes(Path(path), text.encode())


def save_csv(path: str | Path, demo) -> None:
    """Writes one demonstration (gco.Demonstration or (time, positions, orientations))."""
    t, p, q = _arrays(demo)
    write_bytes(Path(path), csv_text(t, p, q).encode())


def load_csv(path: str | Path, urdf: str | Path | None = None):
    """Reads and validates one CSV demonstration; returns gco.Demonstration of the tcp (poses
    of another frame converted with `urdf`'s fixed joints, default :func:`default_urdf`)."""
    path = Path(path)
    return _parse_csv(path, read_bounded(path, MAX_CSV_BYTES, "demonstration CSV"), urdf)


def _parse_csv(path: Path, data: bytes, urdf=None):
    """The demonstration in the bytes of a CSV file (named `path` in errors), its poses
    converted to the tcp from the frame its ``# frame:`` line names (`urdf`'s fixed joints)."""
    from ._core import parse_demonstration_csv

    where = _where(path)
    record = parse_demonstration_csv(data, where)
    if record.frame == FRAME:
        return record.demonstration
    d = record.demonstration
    t, p, q = np.asarray(d.time), np.asarray(d.positions), np.asarray(d.orientations)
    try:
        p, q = to_tcp(p, q / np.linalg.norm(q, axis=1, keepdims=True),
                      frame_to_tcp(record.frame, urdf))
    except ValueError as exc:
        raise ValueError(f"{where}: line 1: {exc}") from None
    try:
        return _demonstration(t, p, q)
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None


_LINK = re.compile(r"[A-Za-z_][A-Za-z0-9_.\-]{0,127}")


def _frame_of(data: bytes) -> str:
    """The frame a CSV's bytes declare (its first line), without parsing the rest."""
    first = data.split(b"\n", 1)[0].lstrip(b"\xef\xbb\xbf").decode("utf-8", "replace")
    key, _, link = first[1:].partition(":")
    return link.strip() if first.startswith("#") and key.strip() == "frame" else FRAME


def default_urdf() -> Path:
    """The robot description demonstrations are converted with when no scene names one: the
    default worksite's."""
    from .worksite import load_worksite

    return load_worksite().urdf


def frame_to_tcp(frame: str, urdf: str | Path | None = None) -> np.ndarray:
    """The tcp's pose in `frame` (a link fixed to it through fixed joints of `urdf`, default
    :func:`default_urdf`): the C++ core's gco.fixed_transform. ValueError naming the chain when
    `frame` moves against the tcp."""
    from ._core import fixed_transform

    if frame == FRAME:
        return np.array([0, 0, 0, 0, 0, 0, 1.0])
    urdf = Path(urdf) if urdf is not None else default_urdf()
    try:
        return np.asarray(fixed_transform(str(urdf), frame, FRAME), float)
    except ValueError as exc:
        raise ValueError(f"poses in '{frame}': {exc}") from None


def to_tcp(positions: np.ndarray, orientations: np.ndarray, frame_to_tcp_pose: np.ndarray):
    """Poses of a frame (N x 3, N x 4) as poses of the tcp: world_T_tcp = world_T_frame * T."""
    from ._pose import compose_rows

    out = compose_rows(np.column_stack([positions, orientations]), frame_to_tcp_pose)
    return out[:, :3], out[:, 3:]


# --- NPZ bundle --------------------------------------------------------------------------------
@dataclass
class Bundle:
    """Several demonstrations with their target cells."""

    demonstrations: list          # gco.Demonstration
    cells: list[tuple[int, int]]
    names: list[str]
    scene: str = ""
    seed: int = -1
    source_sha256: str = ""       # a directory's cache: the hash of the CSVs it was built from
    data_sha256: str = ""         # the checksum of the arrays, when the file had one (verified)

    def for_cell(self, cell: tuple[int, int]) -> list:
        return [d for d, c in zip(self.demonstrations, self.cells) if tuple(c) == tuple(cell)]

    @property
    def target_cells(self) -> list[tuple[int, int]]:
        seen: list[tuple[int, int]] = []
        for c in self.cells:
            if tuple(c) not in seen:
                seen.append(tuple(c))
        return seen


def _name_problem(name) -> str | None:
    """Why `name` cannot name a demonstration (None when it can)."""
    if not isinstance(name, str) or not name:
        return "an empty name" if isinstance(name, str) else f"name {name!r} is not a string"
    if len(name) > MAX_NAME:
        return f"name {_short(name)} is longer than {MAX_NAME} characters"
    if not name.isprintable():
        return f"name {_short(name)} has unprintable characters"
    return None


def _cell(c) -> tuple[int, int]:
    """A cell as a pair of ints in [0, MAX_CELL); ValueError otherwise (3.5 is not a cell)."""
    try:
        r, col = c
        pair = (operator.index(r), operator.index(col))
    except (TypeError, ValueError):
        raise ValueError(f"cells: {c!r} is not a pair of integers") from None
    if not all(0 <= v < MAX_CELL for v in pair):
        raise ValueError(f"cells: {pair} is outside 0 <= row, col < {MAX_CELL}")
    return pair


def _data_sha256(names, cells, lengths, t, p, q) -> str:
    """A checksum of a bundle's arrays (written as data_sha256, checked on load)."""
    h = hashlib.sha256(b"gco demonstration bundle data v1\n")
    h.update("\n".join(names).encode("utf-8", "surrogatepass") + b"\n")
    for a, dt in ((cells, "<i8"), (lengths, "<i8"), (t, "<f8"), (p, "<f8"), (q, "<f8")):
        a = np.ascontiguousarray(a, dtype=dt)
        h.update(repr(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def bundle_bytes(demos: Sequence, cells: Sequence[tuple[int, int]], names: Sequence[str] | None = None,
                 scene: str = "", seed: int = -1, source_sha256: str = "") -> bytes:
    if len(demos) != len(cells):
        raise ValueError(f"cells: {len(cells)} cells for {len(demos)} demonstrations")
    if len(demos) == 0:
        raise ValueError("demos: an empty bundle")
    if len(demos) > MAX_DEMOS:
        raise ValueError(f"demos: {len(demos)} demonstrations, more than {MAX_DEMOS}")
    names = list(names) if names is not None else [f"demo_{i:02d}" for i in range(len(demos))]
    if len(names) != len(demos):
        raise ValueError(f"names: {len(names)} names for {len(demos)} demonstrations")
    for name in names:
        problem = _name_problem(name)
        if problem:
            raise ValueError(f"names: {problem}")
    cells = [_cell(c) for c in cells]
    if not isinstance(scene, str) or len(scene) > MAX_SCENE or not scene.isprintable():
        raise ValueError(f"scene: {_short(str(scene))} is not a printable file name of at most "
                         f"{MAX_SCENE} characters")
    try:
        seed = operator.index(seed)
    except TypeError:
        raise ValueError(f"seed: {seed!r} is not an integer") from None
    if not -2**63 <= seed < 2**63:
        raise ValueError(f"seed: {seed} does not fit in 64 bits")
    if source_sha256 and not re.fullmatch(r"[0-9a-f]{64}", source_sha256):
        raise ValueError(f"source_sha256: {_short(source_sha256)} is not a sha256 hex digest")
    arrays = [_arrays(d) for d in demos]
    for name, (t, p, q) in zip(names, arrays):
        _check_rows(name, t, p, q, first_row=0)
    total = sum(len(a[0]) for a in arrays)
    if total > MAX_SAMPLES:
        raise ValueError(f"demos: {total} samples, more than {MAX_SAMPLES}")
    cells_a = np.array(cells, dtype=np.int64).reshape(-1, 2)
    lengths = np.array([len(a[0]) for a in arrays], dtype=np.int64)
    t = np.concatenate([a[0] for a in arrays])
    p = np.concatenate([a[1] for a in arrays])
    q = np.concatenate([a[2] for a in arrays])
    members = dict(names=np.array(names, dtype=f"U{max(64, max(len(n) for n in names))}"),
                   cells=cells_a, lengths=lengths, time=t, positions=p, orientations=q,
                   scene=np.array(scene, dtype="U256"), seed=np.array(seed, dtype=np.int64),
                   data_sha256=np.array(_data_sha256(names, cells_a, lengths, t, p, q)))
    if source_sha256:
        members["source_sha256"] = np.array(source_sha256)
    buf = io.BytesIO()
    # np.savez without compression and with fixed member order is byte-for-byte deterministic
    np.savez(buf, **members)
    return _zip_fixed_dates(buf.getvalue())


def _zip_fixed_dates(data: bytes) -> bytes:
    """Rewrites the zip with a fixed timestamp so the file depends only on its content."""
    src = zipfile.ZipFile(io.BytesIO(data))
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", compression=zipfile.ZIP_STORED) as dst:
        for info in src.infolist():
            zi = zipfile.ZipInfo(info.filename, date_time=(1980, 1, 1, 0, 0, 0))
            zi.external_attr = 0o644 << 16
            dst.writestr(zi, src.read(info.filename))
    return out.getvalue()


def save_bundle(path: str | Path, demos: Sequence, cells: Sequence[tuple[int, int]],
                names: Sequence[str] | None = None, scene: str = "", seed: int = -1,
                source_sha256: str = "") -> None:
    """Writes an NPZ bundle atomically."""
    write_bytes(Path(path), bundle_bytes(demos, cells, names, scene, seed, source_sha256))


# What each member may be (gco.files.Member): dtype kinds, dimensions, trailing shape, rows.
_MEMBERS = {
    "names": Member("U", 1, (), MAX_DEMOS, MAX_NAME), "cells": Member("iu", 2, (2,), MAX_DEMOS),
    "lengths": Member("iu", 1, (), MAX_DEMOS), "time": Member("f", 1, (), MAX_SAMPLES),
    "positions": Member("f", 2, (3,), MAX_SAMPLES),
    "orientations": Member("f", 2, (4,), MAX_SAMPLES), "scene": Member("U", 0, (), 1, MAX_SCENE),
    "seed": Member("iu", 0, ()), "data_sha256": Member("U", 0, (), 1, 64),
    "source_sha256": Member("U", 0, (), 1, 64),
}
_REQUIRED = ("names", "cells", "lengths", "time", "positions", "orientations")


def _read_npz(path: Path) -> dict[str, np.ndarray]:
    """The members of an NPZ bundle gco knows, each checked against _MEMBERS and the bounds
    before it is read (gco.files); ValueError naming the file for anything else."""
    return read_npz(path, _MEMBERS, _REQUIRED, MAX_NPZ_BYTES, "NPZ bundle")


def load_bundle(path: str | Path) -> Bundle:
    """Reads and validates an NPZ bundle; ValueError names the member, demonstration and row."""
    path = Path(path)
    where = _where(path)
    z = _read_npz(path)
    try:
        names = [str(s) for s in z["names"]]
        scene = str(z["scene"][()]) if "scene" in z else ""
        digest = str(z["data_sha256"][()]) if "data_sha256" in z else ""
        source = str(z["source_sha256"][()]) if "source_sha256" in z else ""
    except (ValueError, UnicodeError) as exc:
        raise ValueError(f"{where}: unreadable strings ({_one_line(exc)})") from None
    k = len(names)
    if k == 0:
        raise ValueError(f"{where}: no demonstrations")
    for name in names:
        problem = _name_problem(name)
        if problem:
            raise ValueError(f"{where}: names: {problem}")
    if not scene.isprintable():
        raise ValueError(f"{where}: scene {_short(scene)} has unprintable characters")
    cells, lengths = z["cells"], z["lengths"]
    t, p, q = z["time"], z["positions"], z["orientations"]
    if cells.shape != (k, 2) or lengths.shape != (k,):
        raise ValueError(f"{where}: cells {cells.shape} / lengths {lengths.shape} do not match "
                         f"{k} names")
    if cells.size and ((cells < 0).any() or (cells >= MAX_CELL).any()):
        i = int(np.argmax(((cells < 0) | (cells >= MAX_CELL)).any(axis=1)))
        raise ValueError(f"{where}: demonstration '{names[i]}': cell {tuple(int(v) for v in cells[i])} "
                         f"is outside 0 <= row, col < {MAX_CELL}")
    sizes = [int(n) for n in lengths]
    for name, n in zip(names, sizes):
        if not 2 <= n <= MAX_SAMPLES:
            raise ValueError(f"{where}: demonstration '{name}': length {n} (at least 2 samples "
                             f"and at most {MAX_SAMPLES})")
    total = sum(sizes)
    if t.shape != (total,) or p.shape != (total, 3) or q.shape != (total, 4):
        raise ValueError(f"{where}: arrays do not match lengths (time {t.shape}, positions "
                         f"{p.shape}, orientations {q.shape}, total {total})")
    t, p, q = (np.asarray(a, dtype=float) for a in (t, p, q))
    cells = cells.astype(np.int64)
    lengths = np.array(sizes, dtype=np.int64)
    demos = []
    start = 0
    for name, n in zip(names, sizes):
        sl = slice(start, start + n)
        label = f"{where}: demonstration '{name}'"
        _check_rows(label, t[sl], p[sl], q[sl], first_row=0)
        try:
            demos.append(_demonstration(t[sl], p[sl], q[sl]))
        except ValueError as exc:
            raise ValueError(f"{label}: {exc}") from None
        start += n
    if digest and digest != _data_sha256(names, cells, lengths, t, p, q):
        raise ValueError(f"{where}: its arrays do not match their checksum data_sha256 (a "
                         "corrupt or edited file)")
    seed = int(z["seed"][()]) if "seed" in z else -1
    if not -2**63 <= seed < 2**63:
        raise ValueError(f"{where}: seed {seed} does not fit in 64 bits")
    return Bundle(demos, [(int(r), int(c)) for r, c in cells], names, scene, seed, source, digest)


def _source_sha256(files: Iterable[tuple[str, bytes]], urdf=None) -> str:
    """The content hash of a bundle directory's CSVs: their names and bytes, sorted by name,
    and for CSVs of another frame than the tcp the conversion they were read with (the fixed
    transform, so a cache is rebuilt when the robot description changes it)."""
    h = hashlib.sha256(b"gco demonstration CSVs v1\n")
    frames = set()
    for name, data in sorted(files):
        raw = os.fsencode(name)
        h.update(len(raw).to_bytes(8, "little") + raw + len(data).to_bytes(8, "little"))
        h.update(data)
        frames.add(_frame_of(data))
    for frame in sorted(frames - {FRAME}):
        try:
            h.update(frame.encode() + np.ascontiguousarray(frame_to_tcp(frame, urdf), "<f8").tobytes())
        except ValueError:
            h.update(frame.encode() + b"?")  # the load names the problem
    return h.hexdigest()


def save_set(directory: str | Path, demos: Sequence, cells: Sequence[tuple[int, int]],
             names: Sequence[str], scene: str = "", seed: int = -1,
             bundle_name: str = CACHE) -> list[Path]:
    """Writes every demonstration as CSV plus the NPZ bundle (keyed by the CSVs' content hash,
    the directory's cache when they are all its CSVs); returns the paths written."""
    directory = Path(directory)
    paths, files = [], []
    for d, name in zip(demos, names):
        problem = _name_problem(name)
        if problem:
            raise ValueError(f"names: {problem}")
        path = directory / f"{name}.csv"
        data = csv_text(*_arrays(d)).encode()
        write_bytes(path, data)
        paths.append(path)
        files.append((path.name, data))
    bpath = directory / bundle_name
    save_bundle(bpath, demos, cells, names, scene, seed, source_sha256=_source_sha256(files))
    paths.append(bpath)
    return paths


def load_csvs(paths: Iterable[str | Path]) -> list:
    return [load_csv(p) for p in paths]


def default_bundle() -> Path:
    """The bundled demonstrations: the installed package's data/demos, else the source tree's."""
    from .paths import data_path

    return data_path("demos")


CSV_NAME = re.compile(r"^cell_([0-9]+)_([0-9]+)_.*\.csv$")


def _csv_cell(path: Path) -> tuple[int, int]:
    """The cell in a bundle CSV's name (``cell_<row>_<col>_<name>.csv``, the core's
    gco::bundle_csv_cell); ValueError naming the file when there is none, it is out of range,
    or the name cannot name a demonstration."""
    from ._core import bundle_csv_cell

    r, c = bundle_csv_cell(os.fspath(path))
    return int(r), int(c)


def _bundle_csvs(directory: Path) -> list[tuple[Path, tuple[int, int]]]:
    """A directory's CSVs (sorted by name) with their cells (the core's gco::bundle_csv_files)."""
    from ._core import bundle_csv_files

    return [(Path(p), _csv_cell(Path(p))) for p in bundle_csv_files(os.fspath(directory))]


def _csv_bundle(directory: Path, entries, urdf=None) -> Bundle:
    """The bundle of `entries` (_bundle_csvs), each file read once, with source_sha256 the
    hash of exactly the bytes that were parsed (and the conversions, _source_sha256)."""
    demos, files, total = [], [], 0
    for path, _ in entries:
        data = read_bounded(path, MAX_CSV_BYTES, "demonstration CSV")
        demos.append(_parse_csv(path, data, urdf))
        files.append((path.name, data))
        total += len(demos[-1].time)
        if total > MAX_SAMPLES:
            raise ValueError(f"{_where(directory)}: more than {MAX_SAMPLES} samples in its CSVs")
    return Bundle(demos, [c for _, c in entries], [p.stem for p, _ in entries],
                  source_sha256=_source_sha256(files, urdf))


def csv_bundle(directory: str | Path, urdf=None) -> Bundle | None:
    """The ``cell_R_C_*.csv`` files of a directory as a bundle (sorted by name; the cell from
    the name), or None when there are none. ValueError names a CSV without a cell in its name."""
    directory = Path(directory)
    entries = _bundle_csvs(directory)
    return _csv_bundle(directory, entries, urdf) if entries else None


def _cached(cache: Path) -> Bundle | None:
    """The cache's bundle, or None when it is missing or cannot be read (it is rebuilt)."""
    if not cache.is_file():
        return None
    try:
        return load_bundle(cache)
    except Exception:  # noqa: BLE001 - a cache that cannot be read is rebuilt from the CSVs
        return None


def load_directory(directory: str | Path, urdf=None) -> Bundle:
    """A bundle directory: its CSVs are the demonstrations, demos.npz their cache, used when
    its source_sha256 is the content hash of the CSVs (names and bytes), rebuilt (atomically,
    keeping its scene, its seed and, for the same names, its order) when it is missing,
    corrupt or of other content; a read-only directory is read from its CSVs (sorted by name).
    A directory without CSVs is its demos.npz. CSVs of another frame than the tcp are
    converted with `urdf` (default :func:`default_urdf`), and the cache's key says so."""
    directory = Path(directory)
    cache = directory / CACHE
    entries = _bundle_csvs(directory)
    if not entries:
        if cache.is_file():
            return load_bundle(cache)
        raise ValueError(f"no demonstrations in {_where(directory)}: expected cell_R_C_*.csv "
                         f"files or {CACHE}")
    old = _cached(cache)
    expected = sorted((p.stem, c) for p, c in entries)
    same_names = old is not None and sorted(zip(old.names, old.cells)) == expected
    if same_names and old.source_sha256 and old.data_sha256:  # only a checksummed cache
        files = [(p.name, read_bounded(p, MAX_CSV_BYTES, "demonstration CSV")) for p, _ in entries]
        if old.source_sha256 == _source_sha256(files, urdf):
            return old
    b = _csv_bundle(directory, entries, urdf)
    if old is not None:
        b.scene, b.seed = old.scene, old.seed
    if same_names:  # the cache's order (the generator's: its cells in their order) is kept
        at = {name: i for i, name in enumerate(b.names)}
        order = [at[name] for name in old.names]
        b.demonstrations = [b.demonstrations[i] for i in order]
        b.cells = [b.cells[i] for i in order]
        b.names = [b.names[i] for i in order]
    try:
        save_bundle(cache, b.demonstrations, b.cells, b.names, scene=b.scene, seed=b.seed,
                    source_sha256=b.source_sha256)
    except (OSError, ValueError):  # a read-only bundle (an installed package), or something
        pass                          # other than a file at demos.npz: read from the CSVs
    return b


def load_demonstrations(bundle: str | Path, urdf=None) -> dict[tuple[int, int], list]:
    """The demonstrations of an NPZ bundle or a bundle directory (load_directory, CSVs of
    another frame converted with `urdf`), by cell."""
    if isinstance(bundle, (str, bytes)) and not bundle.strip():
        raise ValueError("load_demonstrations: an empty path (expected a bundle directory or "
                         "an .npz bundle)")
    path = Path(os.fsdecode(bundle)) if isinstance(bundle, bytes) else Path(bundle)
    b = load_directory(path, urdf) if path.is_dir() else load_bundle(path)
    return {cell: b.for_cell(cell) for cell in b.target_cells}


def replace_set(directory: str | Path, demos: Sequence, cells: Sequence[tuple[int, int]],
                names: Sequence[str], scene: str = "", seed: int = -1) -> list[Path]:
    """save_set into a new directory beside `directory`, then swapped in: a killed run leaves
    the old bundle or the new one whole, never old CSVs beside a new NPZ. Files of the old
    directory that are not part of a bundle (a README) are carried over."""
    import shutil

    directory = Path(directory)
    directory.parent.mkdir(parents=True, exist_ok=True)
    new = directory.with_name(f".{directory.name}.new")
    old = directory.with_name(f".{directory.name}.old")
    for stale in (new, old):
        if stale.exists():
            shutil.rmtree(stale)
    new.mkdir()
    save_set(new, demos, cells, names, scene, seed)
    if directory.is_dir():
        for f in directory.iterdir():
            if f.is_file() and f.suffix not in (".csv", ".npz"):
                shutil.copy2(f, new / f.name)
        os.rename(directory, old)
    os.rename(new, directory)
    if old.exists():
        shutil.rmtree(old)
    return sorted(directory.iterdir())
