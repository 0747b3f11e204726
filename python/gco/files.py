"""Reading input files within stated bounds, for every loader (scenes, demonstrations, plan
files): a regular file of at most a stated size, read no further than that; UTF-8 text whose
bad byte is named with its line; and NPZ files whose zip directory, members' declared sizes and
.npy headers are checked against what the caller says each member may be before numpy
allocates anything, so a decompression bomb or a header that claims 10^12 rows is one clean
ValueError naming the file, and a member of another dtype or shape is refused by name."""

from __future__ import annotations

import math
import stat
import struct
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

MAX_ZIP_ENTRIES = 1000  # members listed in an NPZ's zip directory


@dataclass(frozen=True)
class Member:
    """What one member may be: dtype kinds (numpy's kind letters), its number of dimensions,
    its trailing shape (None: any), at most `max_rows` rows (x the trailing size) and, for
    strings, at most `max_chars` characters."""

    kinds: str
    ndim: int
    trailing: tuple | None = ()
    max_rows: int = 1
    max_chars: int | None = None


class _Refused(Exception):
    """A file refused for a stated reason (the message)."""


def where(path) -> str:
    """A path for a one-line message (escaped when it holds unprintable characters)."""
    s = str(path)
    return s if s.isprintable() else ascii(s)


def one_line(exc: BaseException) -> str:
    text = str(exc).strip()
    first = text.splitlines()[0] if text else ""
    return type(exc).__name__ + (f": {first[:160]}" if first else "")


def regular_size(path: Path, limit: int, what: str) -> int:
    """The size of a regular file of at most `limit` bytes; ValueError naming it otherwise."""
    try:
        st = Path(path).stat()
    except FileNotFoundError:
        raise ValueError(f"{where(path)}: no such file") from None
    except (OSError, ValueError) as exc:
        raise ValueError(f"{where(path)}: cannot read ({one_line(exc)})") from None
    if not stat.S_ISREG(st.st_mode):
        raise ValueError(f"{where(path)}: not a regular file")
    if st.st_size > limit:
        raise ValueError(f"{where(path)}: {st.st_size} bytes, more than the {limit} a {what} "
                         "may have")
    return st.st_size


def read_bounded(path: str | Path, limit: int, what: str) -> bytes:
    """The bytes of a regular file of at most `limit` bytes (no more is read); ValueError
    naming it otherwise."""
    regular_size(path, limit, what)
    try:
        with open(path, "rb") as f:
            data = f.read(limit + 1)
    except (OSError, MemoryError) as exc:
        raise ValueError(f"{where(path)}: cannot read ({one_line(exc)})") from None
    if len(data) > limit:
        raise ValueError(f"{where(path)}: more than the {limit} bytes a {what} may have")
    return data


def decode_utf8(data: bytes, path, bom: bool = False) -> str:
    """`data` as UTF-8 text (`bom`: a leading byte-order mark allowed); ValueError naming the
    file and the line of the first bad byte."""
    try:
        return data.decode("utf-8-sig" if bom else "utf-8")
    except UnicodeDecodeError as exc:
        line = data[:exc.start].count(b"\n") + 1
        raise ValueError(f"{where(path)}: line {line}: not UTF-8 (byte 0x{data[exc.start]:02x} "
                         f"at offset {exc.start})") from None


def _zip_entries(f, size: int) -> int | None:
    """The member count the zip's end-of-directory record states (None when there is none:
    zipfile then says what is wrong)."""
    tail = min(size, 22 + 65535)
    f.seek(size - tail)
    data = f.read(tail)
    i = data.rfind(b"PK\x05\x06")
    if i < 0 or len(data) - i < 22:
        return None
    entries, cd_size = struct.unpack("<HL", data[i + 10:i + 16])
    return max(entries, cd_size // 46)


def read_npz(path: str | Path, members: dict[str, Member], required=(), max_bytes: int = 256 * 2**20,
             what: str = "NPZ file") -> dict[str, np.ndarray]:
    """The members of NPZ `path` that `members` names, each checked against its Member before it
    is read (others are skipped unread); `required` must be there. ValueError naming the file
    for anything else: not a regular file, over `max_bytes` on disk or decompressed, a zip
    that does not read, a member twice, of another dtype or shape, or claiming more than it
    holds."""
    path = Path(path)
    size = regular_size(path, max_bytes, what)
    try:
        with open(path, "rb") as f:
            entries = _zip_entries(f, size)
            if entries is not None and entries > MAX_ZIP_ENTRIES:
                raise _Refused(f"the zip directory lists {entries} members, more than "
                               f"{MAX_ZIP_ENTRIES}")
            f.seek(0)
            with zipfile.ZipFile(f) as zf:
                infos = {}
                for info in zf.infolist():
                    key = info.filename[:-4] if info.filename.endswith(".npy") else None
                    if key in members:
                        if key in infos:
                            raise _Refused(f"member {info.filename} appears twice")
                        infos[key] = info
                missing = [k for k in required if k not in infos]
                if missing:
                    raise _Refused(f"missing member(s) {', '.join(missing)}")
                declared = sum(info.file_size for info in infos.values())
                if declared > max_bytes:
                    raise _Refused(f"members declare {declared} bytes uncompressed, more than "
                                   f"{max_bytes}")
                return {key: _read_member(zf, info, members[key]) for key, info in infos.items()}
    except _Refused as exc:
        raise ValueError(f"{where(path)}: {exc}") from None
    except Exception as exc:  # noqa: BLE001 - zip, zlib, npy header, memory: all a bad file
        raise ValueError(f"{where(path)}: not a readable {what} ({one_line(exc)})") from None


def _read_member(zf: zipfile.ZipFile, info: zipfile.ZipInfo, spec: Member) -> np.ndarray:
    from numpy.lib import format as npy

    with zf.open(info) as fp:
        version = npy.read_magic(fp)
        if version == (1, 0):
            shape, fortran, dtype = npy.read_array_header_1_0(fp)
        elif version == (2, 0):
            shape, fortran, dtype = npy.read_array_header_2_0(fp)
        else:
            raise _Refused(f"{info.filename}: unsupported .npy version {version}")
        if (dtype.kind not in spec.kinds or dtype.fields is not None or dtype.subdtype is not None
                or (dtype.kind == "f" and dtype.itemsize > 8)):
            raise _Refused(f"{info.filename}: dtype {dtype.str}, expected "
                           + {"U": "a unicode string", "iu": "integers",
                              "f": "floating point numbers"}.get(spec.kinds, spec.kinds))
        trailing = tuple(shape[1:]) if spec.trailing is None else spec.trailing
        if len(shape) != spec.ndim or tuple(shape[1:]) != trailing:
            want = "()" if spec.ndim == 0 else f"{spec.ndim} dimensions" if spec.trailing is None \
                else "(n" + "".join(f", {d}" for d in trailing) + ")"
            raise _Refused(f"{info.filename}: shape {tuple(shape)}, expected {want}")
        if spec.max_chars is not None and dtype.itemsize // 4 > spec.max_chars:
            raise _Refused(f"{info.filename}: strings of {dtype.itemsize // 4} characters, more "
                           f"than {spec.max_chars}")
        if any(int(d) < 0 for d in shape):
            raise _Refused(f"{info.filename}: shape {tuple(shape)} has a negative size")
        count = math.prod(int(d) for d in shape)
        if count > spec.max_rows * max(1, math.prod(int(d) for d in trailing)):
            raise _Refused(f"{info.filename}: header claims {tuple(shape)} values, more than "
                           f"{spec.max_rows} rows")
        nbytes = count * dtype.itemsize
        if nbytes > info.file_size:
            raise _Refused(f"{info.filename}: header claims {nbytes} bytes of data, the member "
                           f"holds {info.file_size}")
        raw = fp.read(nbytes)
        if len(raw) != nbytes:
            raise _Refused(f"{info.filename}: truncated ({len(raw)} of {nbytes} bytes)")
        if fp.read(1):
            raise _Refused(f"{info.filename}: data after the array")
    a = np.frombuffer(raw, dtype=dtype).reshape(shape, order="F" if fortran else "C")
    return np.array(a, dtype=dtype.newbyteorder("="), order="C")
