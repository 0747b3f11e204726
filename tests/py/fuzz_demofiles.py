"""Adversarial demonstration files (gco.demos): CSVs, bundle directories with their demos.npz
cache, and NPZ bundles, mutated, written to a temporary directory and loaded. The same protocol
as fuzzkit.py: a case draws from a `fuzzkit.Source`, returns "ok" (the loader's numbers are
those of an independent reference reading) or "clean" (a ValueError: one line naming the file),
or raises `fuzzkit.Wrong` (a number read silently wrong, a bad file accepted, a valid file
refused, or an error message that is not one line naming the file).

The oracle for a CSV is `reference_csv`, the documented format written out again without the
loader's code (its own line splitting, grammar and Decimal conversion); for a valid file before
mutation it must give back exactly the numbers written. For an NPZ built from members it is
`reference_bundle` over the arrays written; a byte-level mutation of a valid bundle may only
give the original arrays or an error. A directory's result must be its CSVs' reference
readings, whatever its cache holds (stale, corrupt, of another directory).
"""

from __future__ import annotations

import io
import math
import os
import re
import tempfile
import warnings
import zipfile
from decimal import Decimal, InvalidOperation
from pathlib import Path

import numpy as np

from fuzzkit import Source, Wrong  # noqa: F401 - Source: the protocol's type

COLUMNS = ("t", "x", "y", "z", "qx", "qy", "qz", "qw")
MAX_CSV_BYTES = 64 * 2**20
MAX_LINE_BYTES = 131072
MAX_CELL = 10**6
MAX_NAME = 128
BOM = b"\xef\xbb\xbf"


class Refused(Exception):
    """The format refuses the file (the reason)."""


class Unknown(Exception):
    """The reference cannot say whether the file is valid (CSV quoting, a quaternion norm at
    the tolerance's edge); `arrays`: what an accepting loader must have read, when known."""

    def __init__(self, reason: str, arrays=None):
        super().__init__(reason)
        self.arrays = arrays


# ------------------------------------------------------------------------------ the reference
_REF_NUMBER = re.compile(r"\A[ \t]*[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?[ \t]*\Z")
_LINE_END = re.compile(r"\r\n|\r|\n")


def _ref_float(s: str) -> float:
    try:
        return float(Decimal(s.strip()))
    except (InvalidOperation, OverflowError, ValueError):  # an exponent too long for Decimal
        return float(s.strip())


def reference_csv(data: bytes):
    """(t, p, q) of a demonstration CSV as the documented format reads it; Refused or Unknown."""
    if len(data) > MAX_CSV_BYTES:
        raise Refused("too big")
    if any(len(seg) > MAX_LINE_BYTES for seg in data.split(b"\n")):
        raise Refused("a long line")
    if data.startswith(BOM):
        data = data[len(BOM):]
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise Refused("not UTF-8") from None
    if '"' in text:  # csv's quoting: read, the numbers are those of the file without quotes
        try:
            arrays = reference_csv(data.replace(b'"', b""))
        except (Refused, Unknown):
            arrays = None
        raise Unknown("quoting", arrays)
    lines = _LINE_END.split(text)
    if lines and lines[-1] == "":
        lines.pop()
    i = 0
    if lines and lines[0].startswith("#"):
        # the tcp is read as it is; the frames the mutations write besides are links that move
        # against it (link_5), names of no link, or no frame line at all: refused. (Links fixed
        # to the tcp are converted: tests/py/test_demos.py checks that against its own math.)
        key, _, link = lines[0][1:].partition(":")
        if key.strip() != "frame" or link.strip() != "tcp":
            raise Refused("frame")
        i = 1
    if i >= len(lines):
        raise Refused("no header")
    header = [h.strip() for h in lines[i].split(",")]
    if any(header.count(c) != 1 for c in COLUMNS):
        raise Refused("header")
    where = [header.index(c) for c in COLUMNS]
    rows = []
    for line in lines[i + 1:]:
        if "," not in line and not line.strip():
            continue
        fields = line.split(",")
        if len(fields) != len(header):
            raise Refused("width")
        row = []
        for j in where:
            if not _REF_NUMBER.match(fields[j]):
                raise Refused(f"not a number {fields[j][:20]!r}")
            row.append(_ref_float(fields[j]))
        rows.append(row)
    if len(rows) < 2:
        raise Refused("fewer than 2 samples")
    a = np.array(rows, dtype=float)
    return _ref_rows(a[:, 0], a[:, 1:4], a[:, 4:8])


def _ref_rows(t, p, q):
    arrays = np.array(t, float), np.array(p, float), np.array(q, float)
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(p)) and np.all(np.isfinite(q))):
        raise Refused("not finite")
    if np.any(np.abs(t) > 1e15) or np.any(np.abs(p) > 1e12):
        raise Refused("out of range")
    for row in q:
        off = abs(math.hypot(*(float(v) for v in row)) - 1.0)
        if abs(off - 1e-3) < 1e-9:
            if any(not b > a for a, b in zip(t[:-1], t[1:])):
                raise Refused("time")
            raise Unknown("quaternion norm at the tolerance", arrays)
        if off > 1e-3:
            raise Refused("quaternion")
    if any(not b > a for a, b in zip(t[:-1], t[1:])):
        raise Refused("time")
    return arrays


def reference_bundle(m: dict) -> list:
    """[(cell, (t, p, q))] of NPZ members as the documented format reads them; Refused."""
    for k in ("names", "cells", "lengths", "time", "positions", "orientations"):
        if k not in m:
            raise Refused(f"no {k}")
    names, cells, lengths = m["names"], m["cells"], m["lengths"]
    t, p, q = m["time"], m["positions"], m["orientations"]
    if names.dtype.kind != "U" or names.ndim != 1 or names.dtype.itemsize > 4 * MAX_NAME:
        raise Refused("names")
    k = len(names)
    if k == 0 or any(not (0 < len(str(n)) <= MAX_NAME and str(n).isprintable()) for n in names):
        raise Refused("a name")
    for a, shape in ((cells, (k, 2)), (lengths, (k,))):
        if a.dtype.kind not in "iu" or a.shape != shape:
            raise Refused("cells or lengths")
    if any(not 0 <= int(v) < MAX_CELL for v in cells.ravel()):
        raise Refused("cell range")
    sizes = [int(v) for v in lengths]
    if any(n < 2 for n in sizes):
        raise Refused("length")
    n = sum(sizes)
    for a, shape in ((t, (n,)), (p, (n, 3)), (q, (n, 4))):
        if a.dtype.kind != "f" or a.dtype.itemsize > 8 or a.shape != shape:
            raise Refused("arrays")
    if "scene" in m:
        s = m["scene"]
        if s.dtype.kind != "U" or s.ndim != 0 or s.dtype.itemsize > 4 * 256 or \
                not str(s[()]).isprintable():
            raise Refused("scene")
    if "seed" in m and (m["seed"].dtype.kind not in "iu" or m["seed"].ndim != 0
                        or not -2**63 <= int(m["seed"][()]) < 2**63):
        raise Refused("seed")
    out, start = [], 0
    t, p, q = (np.asarray(a, dtype=float) for a in (t, p, q))
    for cell, size in zip(cells, sizes):
        sl = slice(start, start + size)
        out.append(((int(cell[0]), int(cell[1])), _ref_rows(t[sl], p[sl], q[sl])))
        start += size
    return out


# ------------------------------------------------------------------------------ writing
def _demo(src: Source, n: int | None = None):
    """A valid demonstration: its length and offset drawn from `src`, its values from a
    generator seeded from `src` (one draw, not one per number: hypothesis stays fast)."""
    n = n if n is not None else src.integer(2, 12)
    rng = np.random.default_rng(src.integer(0, 2**32 - 1))
    t = np.cumsum(rng.uniform(1e-3, 0.2, n)) + src.choice([0.0, 5.0, 1e4])
    p = rng.uniform(-3.0, 3.0, (n, 3)) * src.choice([1.0, 1e-6, 1e6])
    q = rng.uniform(-1.0, 1.0, (n, 4)) + np.array([0, 0, 0, 2.0])  # away from 0
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return t, p, q


_FORMATS = [repr, lambda v: f"{v:.17g}", lambda v: f"{v:.17e}", lambda v: f"{v:.9f}",
            lambda v: f"{v:+.17g}", lambda v: f" {v!r}\t", lambda v: f"{v:.12E}"]


def _csv(src: Source, demo) -> tuple[bytes, tuple]:
    """A valid CSV of `demo` in one of the writers' styles, and the numbers it holds (each the
    decimal literal written, read by Decimal)."""
    t, p, q = demo
    data = np.column_stack([t, p, q])
    fmt = src.choice(_FORMATS)
    cells = [[fmt(float(v)) for v in row] for row in data]
    cols = list(COLUMNS)
    order = list(range(8))
    if src.chance(0.3):  # another column order
        for i in range(7, 0, -1):
            j = src.integer(0, i)
            order[i], order[j] = order[j], order[i]
    extra = src.integer(0, 2) if src.chance(0.3) else 0
    header = [cols[i] for i in order] + [f"extra{k}" for k in range(extra)]
    lines = [",".join(header)]
    for row in cells:
        lines.append(",".join([row[i] for i in order] + [src.choice(["", "note", "1_0", "nan"])
                                                          for _ in range(extra)]))
    if src.chance(0.7):
        lines.insert(0, src.choice(["# frame: tcp", "#frame:tcp", "# frame :  tcp "]))
    if src.chance(0.2):  # a blank line among the rows
        first = 2 if lines[0].startswith("#") else 1
        lines.insert(src.integer(first, len(lines)), src.choice(["", "  ", "\t"]))
    end = src.choice(["\n", "\n", "\r\n"])
    text = end.join(lines) + (end if src.chance(0.9) else "")
    raw = text.encode()
    if src.chance(0.1):
        raw = BOM + raw
    want = tuple(np.array([[float(Decimal(c.strip())) for c in row] for row in cells])[:, sl]
                 for sl in (slice(0, 1), slice(1, 4), slice(4, 8)))
    return raw, (want[0][:, 0], want[1], want[2])


def _lines(raw: bytes) -> list[bytes]:
    return raw.split(b"\n")


def _field_spans(raw: bytes) -> list[tuple[int, int]]:
    """(start, end) of every comma-separated field of the data lines."""
    spans, pos = [], 0
    for k, line in enumerate(raw.split(b"\n")):
        if k >= 1 and b"," in line and not line.startswith(b"#"):
            start = pos
            for field in line.split(b","):
                spans.append((start, start + len(field)))
                start += len(field) + 1
        pos += len(line) + 1
    return spans


_NOT_NUMBERS = [b"1_0", b"0x1p3", b"0X10", b"inf", b"-inf", b"nan", b"NaN", b"Infinity", b"",
                b" ", b"1e", b"1.2.3", b"--1", b"+-1", b"1e+", b".", b"e5", b"1 2", b"\xd9\xa1",
                b"1\xc2\xa0", b"1e999", b"-1e400", b"1e13", b"1" * 400, b"0." + b"0" * 300 + b"1",
                b"1" + b"0" * 20, b"\x00", b"1;2", b"1\t", b"\t-0"]
_BYTES = b"0123456789.,+-eE_x \t\r\n\"#\x00\xff\xfe\xc3:;\\"


def _mutate_csv(src: Source, raw: bytes) -> tuple[bytes, str]:
    """One mutation of a CSV's bytes (some keep it valid): its name for the report."""
    try:
        return _mutation(src, raw)
    except IndexError:  # a structure an earlier mutation broke: left as it is
        return raw, "none"


def _mutation(src: Source, raw: bytes) -> tuple[bytes, str]:
    if len(raw) < 2:
        return raw, "too short to mutate"
    kind = src.integer(0, 17)
    spans = _field_spans(raw)
    if kind == 0:  # flip bytes
        b = bytearray(raw)
        for _ in range(src.integer(1, 3)):
            i = src.integer(0, len(b) - 1)
            b[i] = src.choice(list(_BYTES)) if src.chance(0.6) else src.integer(0, 255)
        return bytes(b), "byte flip"
    if kind == 1:
        return raw[: src.integer(0, len(raw) - 1)], "truncation"
    if kind in (2, 3) and spans:  # a field replaced by something that is not a number
        a, b = src.choice(spans)
        return raw[:a] + src.choice(_NOT_NUMBERS) + raw[b:], "not a number"
    if kind == 4 and spans:  # an underscore inside a number
        a, b = src.choice(spans)
        i = src.integer(a, max(a, b - 1))
        return raw[:i] + b"_" + raw[i:], "underscore"
    if kind == 5:  # a huge field
        a, b = src.choice(spans) if spans else (0, 0)
        return raw[:a] + b"1" * src.choice([131073, 200_000]) + raw[b:], "huge field"
    if kind == 6:  # a row with a field more or less
        lines = _lines(raw)
        k = src.integer(min(1, len(lines) - 1), len(lines) - 1)
        lines[k] = lines[k] + b",0" if src.chance(0.5) else lines[k].rsplit(b",", 1)[0]
        return b"\n".join(lines), "extra/missing field"
    if kind == 7:  # header: a column dropped, renamed or repeated
        lines = _lines(raw)
        k = min(1 if lines[0].startswith((b"#", BOM + b"#")) else 0, len(lines) - 1)
        cols = lines[k].split(b",")
        j = src.integer(0, len(cols) - 1)
        op = src.integer(0, 2)
        if op == 0:
            cols[j] = b"X" + cols[j]
        elif op == 1:
            cols.append(cols[j])  # a repeated column (and rows one short)
        else:
            cols[j] = cols[(j + 1) % len(cols)]
        lines[k] = b",".join(cols)
        return b"\n".join(lines), "header"
    if kind == 8:  # non-UTF-8 bytes
        i = src.integer(0, len(raw))
        return raw[:i] + src.choice([b"\xff", b"\xc3", b"\xe2\x82", b"\xed\xa0\x80"]) + raw[i:], \
            "not UTF-8"
    if kind == 9:  # a BOM: at the start (fine), twice, or inside
        i = src.choice([0, 0, len(BOM), src.integer(0, len(raw))])
        return raw[:i] + BOM + raw[i:], "BOM"
    if kind == 10:  # line ends: CRLF, lone CR, mixed
        return raw.replace(b"\n", src.choice([b"\r\n", b"\r", b"\n\n", b"\r\r\n"])), "line ends"
    if kind == 11:  # time that does not increase
        text = raw.decode("utf-8", "surrogateescape")
        lines = text.split("\n")
        data = [k for k, s in enumerate(lines) if "," in s and not s.startswith("#")][1:]
        if len(data) >= 3:
            a, b = data[1], data[2]
            lines[a], lines[b] = lines[b], lines[a] if src.chance(0.5) else lines[b]
        return "\n".join(lines).encode("utf-8", "surrogateescape"), "time"
    if kind == 12:  # a quaternion off unit norm (or just within it)
        text = raw.decode("utf-8", "surrogateescape")
        lines = text.split("\n")
        hk = 1 if lines[0].lstrip("\ufeff").startswith("#") else 0
        header = [h.strip() for h in lines[hk].split(",")] if hk < len(lines) else []
        data = [k for k, s in enumerate(lines) if k > hk and "," in s]
        if data and all(c in header for c in COLUMNS):
            k = src.choice(data)
            fields = lines[k].split(",")
            scale = src.choice([1.01, 0.9, 2.0, 1 + 5e-4, 1 - 5e-4, 0.0])
            for c in ("qx", "qy", "qz", "qw"):
                j = header.index(c)
                try:
                    fields[j] = repr(float(fields[j]) * scale)
                except ValueError:
                    pass
            lines[k] = ",".join(fields)
        return "\n".join(lines).encode("utf-8", "surrogateescape"), "quaternion"
    if kind == 13:  # frame lines
        bad = src.choice([b"# frame: link_5", b"# frame: nowhere", b"# frame tcp", b"# Frame: tcp", b"#", b"# frame:",
                          b"# frame: tcp\n# frame: tcp", b"# comment", b"## frame: tcp",
                          b"# frame: tcp tcp", b" # frame: tcp"])
        lines = _lines(raw)
        if lines[0].startswith(b"#"):
            lines[0] = bad
        else:
            lines.insert(src.choice([0, 1, len(lines) - 1]), bad)
        return b"\n".join(lines), "frame line"
    if kind == 14 and spans:  # a quoted field: csv reads the quotes away
        a, b = src.choice(spans)
        return raw[:a] + b'"' + raw[a:b] + src.choice([b'"', b'"x', b"", b'""']) + raw[b:], \
            "quotes"
    if kind == 15:  # whitespace and signs around numbers (valid)
        a, b = src.choice(spans) if spans else (0, 0)
        return raw[:a] + src.choice([b" ", b"\t", b"+", b" +"]) + raw[a:b] + \
            src.choice([b" ", b"\t", b""]) + raw[b:], "spaces"
    if kind == 16:  # NUL and control bytes
        i = src.integer(0, len(raw))
        return raw[:i] + src.choice([b"\x00", b"\x0c", b"\x1c", b"\x0b", b"\x85"]) + raw[i:], \
            "control"
    return raw, "none"


# ------------------------------------------------------------------------------ judging
def _load(call, *names: str):
    """(result, None) or (None, message) of a loader call; a message must be one non-empty line
    naming one of `names`; any other exception propagates (fuzzkit counts a traceback)."""
    try:
        return call(), None
    except ValueError as exc:
        msg = str(exc)
        if not msg or "\n" in msg or "\r" in msg:
            raise Wrong(f"error message is not one line: {msg!r}"[:300]) from None
        if not any(n in msg for n in names):
            raise Wrong(f"error message does not name the file ({names[0]}): {msg!r}"[:300]) \
                from None
        return None, msg


def _same(d, want) -> bool:
    got = (np.asarray(d.time), np.asarray(d.positions), np.asarray(d.orientations))
    return all(g.shape == w.shape and g.astype(float).tobytes() == np.asarray(w, float).tobytes()
               for g, w in zip(got, want))


def _judge(label: str, result, msg, want) -> str:
    """`want`: reference arrays, Refused or Unknown (an exception instance)."""
    if isinstance(want, Unknown):
        if msg is not None:
            return "clean"
        if want.arrays is not None and not _same(result, want.arrays):
            raise Wrong(f"{label}: numbers differ from the reference reading ({want})")
        return "ok"
    if isinstance(want, Refused):
        if msg is None:
            raise Wrong(f"{label}: accepted a file the format refuses ({want})")
        return "clean"
    if msg is not None:
        raise Wrong(f"{label}: refused a valid file: {msg}"[:300])
    if not _same(result, want):
        raise Wrong(f"{label}: numbers differ from the reference reading")
    return "ok"


def _reference(fn, *args):
    try:
        return fn(*args)
    except (Refused, Unknown) as exc:
        return exc


# ------------------------------------------------------------------------------ the cases
def case_demo_csv(ctx, src: Source) -> str:
    """One CSV, valid or mutated; the result is the reference reading or a clean error."""
    from gco import demos

    raw, written = _csv(src, _demo(src))
    ref = _reference(reference_csv, raw)
    if isinstance(ref, Exception) or not all(np.array_equal(a, b) for a, b in zip(ref, written)):
        raise Wrong(f"the reference does not read a valid file back ({ref!r})")
    label = "valid"
    for _ in range(src.choice([0, 1, 1, 1, 2])):
        raw, what = _mutate_csv(src, raw)
        label = what if label == "valid" else f"{label} + {what}"
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "cell_1_2_demo.csv"
        path.write_bytes(raw)
        result, msg = _load(lambda: demos.load_csv(path), path.name)
        return _judge(label, result, msg, _reference(reference_csv, raw))


_NAMES = ["cell_{r}_{c}_demo_{k}.csv", "cell_{r}_{c}_{k}.csv", "cell_0{r}_{c}_x{k}.csv"]
_BAD_NAMES = ["cell_{big}_{c}_d{k}.csv", "cell_{r}_{big}_d{k}.csv", "demo_{k}.csv",
              "cell_{r}_{c}.csv", "cell_-1_{c}_d{k}.csv", "cell_{r}_{c}_\x01{k}.csv",
              "cell_{r}_{c}_" + "n" * 130 + "{k}.csv", "cell_\u0661_{c}_d{k}.csv",
              "cell_{r}_{c}_d{k}\u2028.csv"]


def _name_ok(name: str) -> bool:
    m = re.fullmatch(r"cell_([0-9]+)_([0-9]+)_.*\.csv", name, flags=re.DOTALL)
    stem = name[:-4]
    return (m is not None and all(int(g) < MAX_CELL for g in m.groups())
            and 0 < len(stem) <= MAX_NAME and stem.isprintable())


def _directory_reference(files: dict[str, bytes]):
    """{cell: [arrays...]} of a directory's CSVs (names sorted), Refused or Unknown."""
    out: dict = {}
    for name in sorted(files):
        if not _name_ok(name):
            return Refused(f"name {name!r}")
        ref = _reference(reference_csv, files[name])
        if isinstance(ref, Exception):
            return ref
        m = re.fullmatch(r"cell_([0-9]+)_([0-9]+)_.*\.csv", name, flags=re.DOTALL)
        out.setdefault((int(m.group(1)), int(m.group(2))), []).append(ref)
    return out if out else Refused("no CSVs")


def _judge_directory(label: str, result, msg, want) -> str:
    if isinstance(want, (Refused, Unknown)):
        if isinstance(want, Refused) and msg is None:
            raise Wrong(f"{label}: accepted a directory the format refuses ({want})")
        return "clean" if msg is not None else "ok"
    if msg is not None:
        raise Wrong(f"{label}: refused a valid directory: {msg}"[:300])
    if sorted(result) != sorted(want):
        raise Wrong(f"{label}: cells {sorted(result)} != {sorted(want)}")
    for cell, refs in want.items():
        got = list(result[cell])
        if len(got) != len(refs):
            raise Wrong(f"{label}: cell {cell}: {len(got)} demonstrations, {len(refs)} CSVs")
        for ref in refs:  # the cache may keep another order: each CSV once
            k = next((i for i, d in enumerate(got) if _same(d, ref)), None)
            if k is None:
                raise Wrong(f"{label}: cell {cell}: a CSV's numbers are not among the result's")
            got.pop(k)
    return "ok"


def _write_dir(directory: Path, files: dict[str, bytes]) -> None:
    for name, data in files.items():
        (directory / name).write_bytes(data)


def _dir_files(src: Source, bad_names: bool) -> dict[str, bytes]:
    files = {}
    for k in range(src.integer(1, 4)):
        r, c = src.choice([(1, 3), (3, 5), (5, 3), (0, 0), (999999, 7)])
        pattern = src.choice(_BAD_NAMES if bad_names and k == 0 else _NAMES)
        name = pattern.format(r=r, c=c, k=k, big=src.choice(["9" * 20, "1000000", "0" * 30 + "1"]))
        files[name] = _csv(src, _demo(src))[0]
    return files


def case_demo_directory(ctx, src: Source) -> str:
    """A bundle directory: its CSVs (mutated, or badly named), loaded with no cache, then again
    from the cache it built."""
    from gco import demos

    files = _dir_files(src, bad_names=src.chance(0.3))
    label = "valid"
    if src.chance(0.5):
        name = src.choice(sorted(files))
        files[name], label = _mutate_csv(src, files[name])
    want = _directory_reference(files)
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp) / "bundle"
        d.mkdir()
        try:
            _write_dir(d, files)
        except (OSError, ValueError):
            return "clean"  # a name this file system refuses
        outcome = "ok"
        for attempt in ("first", "cached"):
            result, msg = _load(lambda: demos.load_demonstrations(d), str(d))
            outcome = _judge_directory(f"{label} ({attempt})", result, msg, want)
        return outcome


def _cache_mutation(src: Source, cache: Path, other: bytes) -> str:
    good = cache.read_bytes()
    kind = src.integer(0, 8)
    if kind == 0:
        b = bytearray(good)
        for _ in range(src.integer(1, 4)):
            b[src.integer(0, len(b) - 1)] = src.integer(0, 255)
        cache.write_bytes(bytes(b))
        return "cache byte flip"
    if kind == 1:
        cache.write_bytes(good[: src.integer(0, len(good) - 1)])
        return "cache truncated"
    if kind == 2:
        cache.write_bytes(src.choice([b"", b"PK\x03\x04", b"not a zip", b"PK\x05\x06" + bytes(18)]))
        return "cache garbage"
    if kind == 3:
        cache.write_bytes(other)
        return "cache of another directory"
    if kind == 4:  # members rewritten as a user would (np.savez), one array edited
        z = dict(np.load(io.BytesIO(good)))
        key = src.choice(["positions", "time", "orientations", "cells"])
        z[key] = z[key] + src.choice([1, 0])
        with open(cache, "wb") as f:
            np.savez(f, **z)
        return f"cache {key} edited"
    if kind == 5:  # members missing or of another dtype
        z = dict(np.load(io.BytesIO(good)))
        key = src.choice(sorted(z))
        try:
            if src.chance(0.5):
                raise ValueError("deleted")
            z[key] = np.asarray(z[key]).astype(src.choice([float, np.float32, str, bool]))
        except ValueError:  # (a string as a float: the member is dropped instead)
            del z[key]
        with open(cache, "wb") as f:
            np.savez(f, **z)
        return f"cache member {key}"
    if kind == 6:  # deflated, with a broken stream
        out = io.BytesIO()
        with zipfile.ZipFile(io.BytesIO(good)) as a, \
                zipfile.ZipFile(out, "w", compression=zipfile.ZIP_DEFLATED) as b:
            for info in a.infolist():
                b.writestr(info.filename, a.read(info))
        raw = bytearray(out.getvalue())
        i = src.integer(0, len(raw) - 1)
        raw[i:i + 8] = bytes(src.integer(0, 255) for _ in range(8))
        cache.write_bytes(bytes(raw))
        return "cache zlib"
    if kind == 7:
        cache.unlink()
        cache.mkdir()
        return "cache is a directory"
    return "cache untouched"


def case_demo_cache(ctx, src: Source) -> str:
    """A directory loaded (its cache built), then: a CSV changed under its old mtime, added or
    removed, and/or the cache corrupted, replaced or edited; the result is its CSVs'."""
    from gco import demos

    files = _dir_files(src, bad_names=False)
    with tempfile.TemporaryDirectory() as tmp:
        d, o = Path(tmp) / "bundle", Path(tmp) / "other"
        d.mkdir()
        o.mkdir()
        _write_dir(d, files)
        _write_dir(o, _dir_files(src, bad_names=False))
        for directory in (d, o):
            _, msg = _load(lambda: demos.load_demonstrations(directory), str(directory))
            if msg is not None:
                raise Wrong(f"refused a valid directory: {msg}")
        cache = d / "demos.npz"
        other = (o / "demos.npz").read_bytes()
        labels = []
        if src.chance(0.6):  # a CSV edited, keeping its mtime (older than the cache)
            name = src.choice(sorted(files))
            path = d / name
            stamp = path.stat().st_mtime_ns
            if src.chance(0.5):
                files[name] = _csv(src, _demo(src))[0]
                labels.append("csv replaced")
            else:
                files[name], what = _mutate_csv(src, files[name])
                labels.append(f"csv {what}")
            path.write_bytes(files[name])
            os.utime(path, ns=(stamp, stamp))
        if src.chance(0.2):
            name = f"cell_2_2_added_{src.integer(0, 9)}.csv"
            files[name] = _csv(src, _demo(src))[0]
            (d / name).write_bytes(files[name])
            labels.append("csv added")
        if src.chance(0.2) and len(files) > 1:
            name = src.choice(sorted(files))
            del files[name]
            (d / name).unlink()
            labels.append("csv removed")
        if src.chance(0.7):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                labels.append(_cache_mutation(src, cache, other))
        want = _directory_reference(files)
        label = " + ".join(labels) or "unchanged"
        outcome = "ok"
        for attempt in ("first", "again"):
            result, msg = _load(lambda: demos.load_demonstrations(d), str(d))
            outcome = _judge_directory(f"{label} ({attempt})", result, msg, want)
        return outcome


def _npz_bytes(members: dict, compress: bool = False) -> bytes:
    buf = io.BytesIO()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        (np.savez_compressed if compress else np.savez)(buf, **members)
    return buf.getvalue()


def _bomb_npy(shape, descr="<f8", fortran=False, version=1, data=64) -> bytes:
    import struct

    header = repr({"descr": descr, "fortran_order": fortran, "shape": shape}) + " "
    size = 10 if version == 1 else 12
    header += " " * (-(size + len(header) + 1) % 64) + "\n"
    length = struct.pack("<H" if version == 1 else "<I", len(header))
    return b"\x93NUMPY" + bytes([version, 0]) + length + header.encode("latin1") + bytes(data)


def _bundle_members(src: Source) -> dict:
    k = src.integer(1, 4)
    ds = [_demo(src) for _ in range(k)]
    return dict(names=np.array([f"cell_{i}_1_d{i}" for i in range(k)]),
                cells=np.array([[src.choice([0, 1, 3, 999999]), src.integer(0, 9)]
                                for _ in range(k)], dtype=np.int64),
                lengths=np.array([len(d[0]) for d in ds], dtype=np.int64),
                time=np.concatenate([d[0] for d in ds]),
                positions=np.concatenate([d[1] for d in ds]),
                orientations=np.concatenate([d[2] for d in ds]),
                scene=np.array("worksite.toml"), seed=np.array(src.integer(-5, 2**31)))


def _mutate_members(src: Source, m: dict) -> str:
    kind = src.integer(0, 15)
    k = len(m["names"])
    if kind == 0:
        m["cells"] = m["cells"] + src.choice([0.5, 0.0])  # fractional, or integral floats
        return "float cells"
    if kind == 1:
        m["cells"] = m["cells"].copy()
        m["cells"][src.integer(0, k - 1), src.integer(0, 1)] = src.choice(
            [-1, 10**6, 10**12, 2**63 - 1, -2**63])
        return "cell out of range"
    if kind == 2:
        m["cells"] = m["cells"].astype(src.choice([np.uint64, np.int8, np.int32, bool]))
        return "cells dtype"
    if kind == 3:
        m["lengths"] = m["lengths"].copy()
        m["lengths"][0] += src.choice([-1, 1, -10**6, 2**62])
        if k > 1 and src.chance(0.5):
            m["lengths"][1] -= m["lengths"].sum() - len(m["time"])  # the sum still matches
        return "lengths"
    if kind == 4:
        m["lengths"] = m["lengths"].astype(src.choice([float, np.uint64, np.int16]))
        return "lengths dtype"
    if kind == 5:
        m["names"] = np.array([src.choice(["", "a\nb", "x" * 129, "ok", "\x00", "tab\t",
                                           "\u200b", "é" * 128]) for _ in range(k)])
        return "names"
    if kind == 6:
        m["names"] = np.array(list(m["names"]), dtype=object) if src.chance(0.5) else \
            np.array([n.encode() for n in m["names"]])
        return "names dtype"
    if kind == 7:
        key = src.choice(["time", "positions", "orientations"])
        with np.errstate(all="ignore"):
            m[key] = m[key].astype(src.choice([np.float32, np.float16, np.int64, np.complex128,
                                               np.longdouble, ">f8"]))
        return f"{key} dtype"
    if kind == 8:
        key = src.choice(["positions", "orientations"])
        m[key] = np.asfortranarray(m[key])
        return "fortran order"
    if kind == 9:
        key = src.choice(["time", "positions", "orientations"])
        m[key] = m[key][: src.integer(0, len(m[key]) - 1)] if src.chance(0.5) else m[key].T
        return f"{key} shape"
    if kind == 10:
        key = src.choice(["time", "positions", "orientations"])
        m[key] = m[key].copy()
        m[key].flat[src.integer(0, m[key].size - 1)] = src.choice(
            [np.nan, np.inf, 1e13, 1e16, 0.0, -1.0])
        return f"{key} value"
    if kind == 11:
        del m[src.choice(sorted(m))]
        return "member missing"
    if kind == 12:
        m["scene"] = np.array(src.choice(["", "a\nb", "s" * 300, "plain.toml"]))
        m["seed"] = np.array(src.choice([0, -1, 2**63 - 1]), dtype=src.choice([np.int64, float]))
        return "scene/seed"
    if kind == 13:
        m["extra"] = np.zeros(src.integer(0, 5))
        return "extra member"
    if kind == 14:
        m["time"] = m["time"].copy()
        if len(m["time"]) > 2:
            m["time"][1] = m["time"][0]
        return "time"
    return "none"


def _zip_mutation(src: Source, raw: bytes, members: dict) -> tuple[bytes, str]:
    """Byte- and zip-level mutations of a valid bundle (the result: the original or an error)."""
    kind = src.integer(0, 7)
    if kind == 0:
        b = bytearray(raw)
        for _ in range(src.integer(1, 3)):
            b[src.integer(0, len(b) - 1)] = src.integer(0, 255)
        return bytes(b), "byte flip"
    if kind == 1:
        return raw[: src.integer(0, len(raw) - 1)], "truncation"
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w") as z, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        bomb = src.choice(["time", "positions", "names", "cells", "lengths"])
        for key, value in members.items():
            buf = io.BytesIO()
            np.save(buf, value)
            data = buf.getvalue()
            if key == bomb and kind == 2:  # a header claiming far more than the member holds
                shape = src.choice([(10**12,), (10**12, 3), (2**62, 4), (-1,), (10**7,), (3, -4)])
                data = _bomb_npy(shape, descr=src.choice(["<f8", "<i8", "<U64"]),
                                 version=src.choice([1, 2]))
            if key == bomb and kind == 3:  # an unsupported or broken header
                data = src.choice([_bomb_npy((4,), version=3), b"\x93NUMPY\x01\x00\xff\xff",
                                   b"\x93NUMPZ" + data[6:], data[:9],
                                   _bomb_npy("(4,)"), _bomb_npy((4,), descr="|O"),
                                   _bomb_npy((4,), descr=[("a", "<f8")])])
            z.writestr(f"{key}.npy", data)
            if key == bomb and kind == 4:  # the member twice
                z.writestr(f"{key}.npy", data)
        if kind == 7:  # 1 MiB of zeros, deflated, under a name gco ignores
            z.writestr(zipfile.ZipInfo("padding.npy"), bytes(2**20),
                       compress_type=zipfile.ZIP_DEFLATED)
    data = out.getvalue()
    if kind == 5:  # the zip directory claims a member inflates to 2 GiB
        import struct

        b = bytearray(data)
        at = [m.start() for m in re.finditer(re.escape(b"PK\x01\x02"), bytes(b))]
        i = src.choice(at)
        b[i + 24:i + 28] = struct.pack("<L", src.choice([2**31, 2**32 - 2, 10**9]))
        return bytes(b), "declared size"
    if kind == 6:
        return _npz_bytes(members, compress=True), "compressed"
    return data, ["", "", "header bomb", "bad header", "duplicate member", "", "",
                  "ignored member"][kind]


def case_demo_npz(ctx, src: Source) -> str:
    """An NPZ bundle: members changed (the reference reads them) or bytes and zip structure
    broken (the original arrays or an error)."""
    from gco import demos

    members = _bundle_members(src)
    ok = reference_bundle(members)
    label, raw, want = "valid", None, ok
    if src.chance(0.5):
        label = _mutate_members(src, members)
        want = _reference(reference_bundle, members)
    elif src.chance(0.8):
        raw, label = _zip_mutation(src, _npz_bytes(members), members)
        want = ok if label in ("ignored member", "compressed") else Unknown("the original or an error")
    if raw is None:
        try:
            raw = _npz_bytes(members)
        except (ValueError, TypeError):
            return "clean"  # numpy cannot write it
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bundle.npz"
        path.write_bytes(raw)
        result, msg = _load(lambda: demos.load_bundle(path), path.name)
    if msg is not None:
        if isinstance(want, list):
            raise Wrong(f"{label}: refused a valid bundle: {msg}"[:300])
        return "clean"
    if isinstance(want, Refused):
        raise Wrong(f"{label}: accepted a bundle the format refuses ({want})")
    expect = want if isinstance(want, list) else ok  # Unknown: only the original
    got = list(zip(result.cells, result.demonstrations))
    if len(got) != len(expect) or any(c != wc or not _same(d, w)
                                      for (c, d), (wc, w) in zip(got, expect)):
        raise Wrong(f"{label}: the bundle read is not the arrays written")
    return "ok"


CASES = {f.__name__[5:]: f for f in (case_demo_csv, case_demo_directory, case_demo_cache,
                                      case_demo_npz)}

