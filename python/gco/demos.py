"""Demonstration files: one CSV per demonstration and an NPZ bundle of several.

CSV: a ``# frame: <link>`` line (the link whose poses these are; a file without one is read as
``tcp``, the tool's tip, the only frame gco learns from), then the header ``t,x,y,z,qx,qy,qz,qw``
(extra columns are ignored, missing ones are an error), one row per sample: time (s) and the
tcp pose in the world frame (m, unit quaternion x, y, z, w). NPZ bundle: ``names`` (k,), ``cells`` (k, 2), ``lengths`` (k,) and the concatenated
``time`` (sum,), ``positions`` (sum, 3), ``orientations`` (sum, 4), plus ``scene`` (the worksite
file name) and ``seed``.

Writes are atomic (a temporary file in the same directory, then os.replace): a crash or
Ctrl-C never leaves a half-written file. Loading validates what it reads and raises ValueError
naming the file and the row: a missing column, a non-number, NaN or inf, a non-unit
quaternion, time that does not increase. Loaded demonstrations are ``gco.Demonstration``
objects (validated again by the C++ core).
"""

from __future__ import annotations

import csv
import io
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from .atomic import write_bytes

COLUMNS = ("t", "x", "y", "z", "qx", "qy", "qz", "qw")
FRAME = "tcp"
QUATERNION_TOLERANCE = 1e-3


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
    skipped), else first_row + i (CSV: 2)."""
    n = len(t)

    def row(i: int) -> int:
        return int(lines[i]) if lines is not None else first_row + int(i)

    if n < 2:
        raise ValueError(f"{where}: at least 2 samples needed, got {n}")
    data = np.column_stack([t, p, q])
    bad = ~np.isfinite(data)
    if bad.any():
        i, j = np.argwhere(bad)[0]
        raise ValueError(f"{where}: row {row(i)}: column '{COLUMNS[j]}' is not finite "
                         f"({data[i, j]})")
    norms = np.linalg.norm(q, axis=1)
    off = np.abs(norms - 1.0) > QUATERNION_TOLERANCE
    if off.any():
        i = int(np.argmax(off))
        raise ValueError(f"{where}: row {row(i)}: quaternion norm {norms[i]:.6f} is not 1")
    dt = np.diff(t)
    if (dt <= 0).any():
        i = int(np.argmax(dt <= 0)) + 1
        raise ValueError(f"{where}: row {row(i)}: time {t[i]} does not increase "
                         f"(previous {t[i - 1]})")


def _arrays(demo) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    if hasattr(demo, "time"):
        return np.asarray(demo.time, float), np.asarray(demo.positions, float), \
            np.asarray(demo.orientations, float)
    t, p, q = demo
    return np.asarray(t, float), np.asarray(p, float), np.asarray(q, float)


# --- CSV ---------------------------------------------------------------------------------------
def csv_text(time, positions, orientations) -> str:
    """The CSV text of one demonstration (17 significant digits: a lossless round trip)."""
    t, p, q = np.asarray(time, float), np.asarray(positions, float), np.asarray(orientations, float)
    _check_rows("demonstration", t, p, q)
    out = io.StringIO()
    out.write(f"# frame: {FRAME}\n" + ",".join(COLUMNS) + "\n")
    for row in np.column_stack([t, p, q]):
        out.write(",".join(repr(float(v)) for v in row) + "\n")
    return out.getvalue()


def save_csv(path: str | Path, demo) -> None:
    """Writes one demonstration (gco.Demonstration or (time, positions, orientations))."""
    t, p, q = _arrays(demo)
    write_bytes(Path(path), csv_text(t, p, q).encode())


def load_csv(path: str | Path):
    """Reads and validates one CSV demonstration; returns gco.Demonstration."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such file")
    with open(path, newline="") as f:
        skipped = _frame_line(path, f)
        reader = csv.reader(f)
        try:
            header = [h.strip() for h in next(reader)]
        except StopIteration:
            raise ValueError(f"{path}: empty file (expected header {','.join(COLUMNS)})") from None
        missing = [c for c in COLUMNS if c not in header]
        if missing:
            raise ValueError(f"{path}: missing column(s) {', '.join(missing)} "
                             f"(header: {','.join(header)})")
        idx = [header.index(c) for c in COLUMNS]
        rows, lines = [], []
        for lineno, row in enumerate(reader, start=2 + skipped):
            if not row or all(not c.strip() for c in row):
                continue
            if len(row) < len(header):
                raise ValueError(f"{path}: row {lineno}: {len(row)} fields, expected {len(header)}")
            try:
                rows.append([float(row[i]) for i in idx])
                lines.append(lineno)
            except ValueError:
                bad = next(COLUMNS[k] for k, i in enumerate(idx) if not _is_float(row[i]))
                raise ValueError(f"{path}: row {lineno}: column '{bad}' is not a number "
                                 f"({row[idx[COLUMNS.index(bad)]]!r})") from None
    if not rows:
        raise ValueError(f"{path}: no samples")
    data = np.array(rows)
    t, p, q = data[:, 0], data[:, 1:4], data[:, 4:8]
    _check_rows(str(path), t, p, q, lines=lines)
    return _demonstration(t, p, q)


def _frame_line(path: Path, f) -> int:
    """Consumes a leading ``# frame: <link>`` line, if any (returns 1, else 0, and leaves `f`
    at the header); ValueError for a frame other than the tcp."""
    start = f.tell()
    line = f.readline()
    if not line.startswith("#"):
        f.seek(start)
        return 0
    key, _, link = line[1:].partition(":")
    if key.strip() != "frame" or link.strip() != FRAME:
        raise ValueError(f"{path}: poses in {line[1:].strip()!r}; gco reads demonstrations of "
                         f"the {FRAME} ('# frame: {FRAME}')")
    return 1


def _is_float(s: str) -> bool:
    try:
        float(s)
        return True
    except ValueError:
        return False


# --- NPZ bundle --------------------------------------------------------------------------------
@dataclass
class Bundle:
    """Several demonstrations with their target cells."""

    demonstrations: list          # gco.Demonstration
    cells: list[tuple[int, int]]
    names: list[str]
    scene: str = ""
    seed: int = -1

    def for_cell(self, cell: tuple[int, int]) -> list:
        return [d for d, c in zip(self.demonstrations, self.cells) if tuple(c) == tuple(cell)]

    @property
    def target_cells(self) -> list[tuple[int, int]]:
        seen: list[tuple[int, int]] = []
        for c in self.cells:
            if tuple(c) not in seen:
                seen.append(tuple(c))
        return seen


def bundle_bytes(demos: Sequence, cells: Sequence[tuple[int, int]], names: Sequence[str] | None = None,
                 scene: str = "", seed: int = -1) -> bytes:
    if len(demos) != len(cells):
        raise ValueError(f"cells: {len(cells)} cells for {len(demos)} demonstrations")
    if len(demos) == 0:
        raise ValueError("demos: an empty bundle")
    names = list(names) if names is not None else [f"demo_{i:02d}" for i in range(len(demos))]
    arrays = [_arrays(d) for d in demos]
    for name, (t, p, q) in zip(names, arrays):
        _check_rows(name, t, p, q, first_row=0)
    buf = io.BytesIO()
    # np.savez without compression and with fixed member order is byte-for-byte deterministic
    np.savez(buf,
             names=np.array(names, dtype="U64"),
             cells=np.array(cells, dtype=np.int64).reshape(-1, 2),
             lengths=np.array([len(a[0]) for a in arrays], dtype=np.int64),
             time=np.concatenate([a[0] for a in arrays]),
             positions=np.concatenate([a[1] for a in arrays]),
             orientations=np.concatenate([a[2] for a in arrays]),
             scene=np.array(scene, dtype="U256"), seed=np.array(seed, dtype=np.int64))
    return _zip_fixed_dates(buf.getvalue())


def _zip_fixed_dates(data: bytes) -> bytes:
    """Rewrites the zip with a fixed timestamp so the file depends only on its content."""
    import zipfile

    src = zipfile.ZipFile(io.BytesIO(data))
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", compression=zipfile.ZIP_STORED) as dst:
        for info in src.infolist():
            zi = zipfile.ZipInfo(info.filename, date_time=(1980, 1, 1, 0, 0, 0))
            zi.external_attr = 0o644 << 16
            dst.writestr(zi, src.read(info.filename))
    return out.getvalue()


def save_bundle(path: str | Path, demos: Sequence, cells: Sequence[tuple[int, int]],
                names: Sequence[str] | None = None, scene: str = "", seed: int = -1) -> None:
    """Writes an NPZ bundle atomically."""
    write_bytes(Path(path), bundle_bytes(demos, cells, names, scene, seed))


def load_bundle(path: str | Path) -> Bundle:
    """Reads and validates an NPZ bundle; ValueError names the member, demonstration and row."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such file")
    try:
        z = np.load(path, allow_pickle=False)
    except Exception as exc:  # zipfile / format errors
        raise ValueError(f"{path}: not an NPZ bundle ({exc})") from None
    with z:
        need = ("names", "cells", "lengths", "time", "positions", "orientations")
        missing = [k for k in need if k not in z.files]
        if missing:
            raise ValueError(f"{path}: missing member(s) {', '.join(missing)}")
        names = [str(s) for s in z["names"]]
        cells = z["cells"]
        lengths = z["lengths"]
        t, p, q = z["time"], z["positions"], z["orientations"]
        scene = str(z["scene"]) if "scene" in z.files else ""
        seed = int(z["seed"]) if "seed" in z.files else -1
    k = len(names)
    if cells.shape != (k, 2) or lengths.shape != (k,):
        raise ValueError(f"{path}: cells {cells.shape} / lengths {lengths.shape} do not match "
                         f"{k} names")
    total = int(lengths.sum())
    if (lengths < 2).any() or t.shape != (total,) or p.shape != (total, 3) or q.shape != (total, 4):
        raise ValueError(f"{path}: arrays do not match lengths (time {t.shape}, positions "
                         f"{p.shape}, orientations {q.shape}, total {total})")
    demos = []
    start = 0
    for name, n in zip(names, lengths):
        sl = slice(start, start + int(n))
        _check_rows(f"{path}: demonstration '{name}'", t[sl], p[sl], q[sl], first_row=0)
        demos.append(_demonstration(t[sl], p[sl], q[sl]))
        start += int(n)
    return Bundle(demos, [tuple(int(v) for v in c) for c in cells], names, scene, seed)


def save_set(directory: str | Path, demos: Sequence, cells: Sequence[tuple[int, int]],
             names: Sequence[str], scene: str = "", seed: int = -1,
             bundle_name: str = "demos.npz") -> list[Path]:
    """Writes every demonstration as CSV plus the NPZ bundle; returns the paths written."""
    directory = Path(directory)
    paths = []
    for d, name in zip(demos, names):
        path = directory / f"{name}.csv"
        save_csv(path, d)
        paths.append(path)
    bpath = directory / bundle_name
    save_bundle(bpath, demos, cells, names, scene, seed)
    paths.append(bpath)
    return paths


def load_csvs(paths: Iterable[str | Path]) -> list:
    return [load_csv(p) for p in paths]


def default_bundle() -> Path:
    """The bundled demonstrations: the installed package's data/demos, else the source tree's."""
    here = Path(__file__).resolve().parent
    installed = here / "data" / "demos"
    return installed if installed.is_dir() else here.parents[1] / "data" / "demos"


CSV_NAME = re.compile(r"^cell_(\d+)_(\d+)_.*\.csv$")


def csv_bundle(directory: str | Path) -> Bundle | None:
    """The ``cell_R_C_*.csv`` files of a directory as a bundle (sorted by name; the cell from
    the name), or None when there are none. ValueError names a CSV without a cell in its name."""
    directory = Path(directory)
    paths = sorted(directory.glob("*.csv"))
    if not paths:
        return None
    demos, cells, names = [], [], []
    for path in paths:
        m = CSV_NAME.match(path.name)
        if m is None:
            raise ValueError(f"{path}: a bundle's CSV is named cell_<row>_<col>_<name>.csv "
                             "(the cell it demonstrates)")
        demos.append(load_csv(path))
        cells.append((int(m.group(1)), int(m.group(2))))
        names.append(path.stem)
    return Bundle(demos, cells, names)


def load_directory(directory: str | Path) -> Bundle:
    """A bundle directory: its CSVs are the demonstrations, demos.npz their cache, rebuilt
    (atomically) when missing or older than a CSV. A directory without CSVs is its demos.npz."""
    directory = Path(directory)
    cache = directory / "demos.npz"
    csvs = sorted(directory.glob("*.csv"))
    if not csvs:
        return load_bundle(cache)
    newest = max(p.stat().st_mtime_ns for p in csvs)
    if cache.is_file() and cache.stat().st_mtime_ns >= newest:
        b = load_bundle(cache)
        if sorted(b.names) == sorted(p.stem for p in csvs):
            return b
    b = csv_bundle(directory)
    try:
        old = load_bundle(cache) if cache.is_file() else None
    except ValueError:  # a broken cache is rebuilt like a stale one
        old = None
    if old is not None:
        b.scene, b.seed = old.scene, old.seed
    try:
        save_bundle(cache, b.demonstrations, b.cells, b.names, scene=b.scene, seed=b.seed)
    except OSError:  # a read-only bundle (an installed package) is read from its CSVs each time
        pass
    return b


def load_demonstrations(bundle: str | Path) -> dict[tuple[int, int], list]:
    """The demonstrations of an NPZ bundle or a bundle directory (load_directory), by cell."""
    path = Path(bundle)
    b = load_directory(path) if path.is_dir() else load_bundle(path)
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
