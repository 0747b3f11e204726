"""Reading NPZ files within stated bounds: every member's declared size and .npy header are
checked before numpy allocates anything, so a decompression bomb or a header that claims
10^12 rows is one clean ValueError, not an allocation failure."""

from __future__ import annotations

import struct
import zipfile
import zlib
from pathlib import Path

import numpy as np
from numpy.lib import format as npy


def read_npz(path: str | Path, max_bytes: int, members: tuple[str, ...] | None = None,
             what: str = "NPZ file") -> dict[str, np.ndarray]:
    """The arrays of NPZ `path` (those named in `members`, default all; no pickles). ValueError
    naming the file when it is not a readable NPZ, holds more than `max_bytes` decompressed,
    or a member's header claims more data than the member holds."""
    path = Path(path)
    try:
        with zipfile.ZipFile(path) as zf:
            infos = [i for i in zf.infolist() if i.filename.endswith(".npy")]
            if sum(i.file_size for i in infos) > max_bytes:
                raise ValueError(f"{path}: more than {max_bytes} bytes decompressed")
            out = {}
            for info in infos:
                name = info.filename[:-4]
                if members is not None and name not in members:
                    continue
                with zf.open(info) as f:
                    version = npy.read_magic(f)
                    readers = {(1, 0): npy.read_array_header_1_0, (2, 0): npy.read_array_header_2_0}
                    if version not in readers:
                        raise ValueError(f"member {name!r}: unsupported .npy version {version}")
                    shape, fortran, dtype = readers[version](f)
                    if dtype.hasobject:
                        raise ValueError(f"member {name!r} holds Python objects")
                    claimed = int(np.prod(shape, dtype=object)) * dtype.itemsize
                    if claimed > info.file_size:
                        raise ValueError(f"member {name!r}: its header claims {claimed} bytes, "
                                         f"it holds {info.file_size}")
                    data = f.read(claimed)
                    if len(data) != claimed:
                        raise ValueError(f"member {name!r} is truncated")
                a = np.frombuffer(data, dtype=dtype)
                out[name] = (a.reshape(shape[::-1]).T if fortran else a.reshape(shape)).copy()
            return out
    except ValueError as exc:
        msg = str(exc)
        raise ValueError(msg if msg.startswith(str(path)) else f"{path}: not a readable {what} "
                         f"({msg})") from None
    except (OSError, EOFError, zipfile.BadZipFile, zlib.error, struct.error, OverflowError,
            UnicodeDecodeError, KeyError, NotImplementedError, RuntimeError, SyntaxError) as exc:
        # RuntimeError: an encrypted member; SyntaxError: numpy's header parser (literal_eval)
        raise ValueError(f"{path}: not a readable {what} ({type(exc).__name__}: {exc})") from None
