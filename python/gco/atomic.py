"""Atomic file writes: a temporary file in the target's directory, then os.replace. A crash
or an exception leaves the old file (or none), never half of a new one."""

from __future__ import annotations

import contextlib
import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any, Iterator

import numpy as np


def check_replaceable(path: str | Path, what: str = "") -> None:
    """ValueError unless `path` is absent or a regular file: a FIFO, a device, a directory (or a
    link to one) there is never replaced. `what` names the argument in the message."""
    path = Path(path)
    if (path.exists() or path.is_symlink()) and not path.is_file():
        raise ValueError(f"{what + ' ' if what else ''}{path} exists and is not a regular file: "
                         "refusing to replace it")


@contextlib.contextmanager
def replacing(path: str | Path, suffix: str = ".tmp") -> Iterator[Path]:
    """Yields a temporary path beside `path`; on success it replaces `path`, readable as a
    normal data file (mkstemp's 0600 widened by the umask); on error it is removed. Only a
    regular file is ever replaced: ValueError for a FIFO, a device or a directory at `path`."""
    path = Path(path)
    check_replaceable(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix="." + path.name, suffix=suffix)
    os.close(fd)
    try:
        yield Path(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def write_bytes(path: str | Path, data: bytes) -> None:
    """Writes `data` to `path` atomically (flushed to disk before the rename)."""
    with replacing(path) as tmp:
        with open(tmp, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())


def write_text(path: str | Path, text: str) -> None:
    write_bytes(path, text.encode("utf-8"))


def json_ready(value: Any) -> Any:
    """numpy scalars and arrays as Python numbers and lists, tuples as lists, and NaN/inf (a
    value that does not apply, e.g. no volumetric difference after an IK failure) as null, so
    the text is strict JSON."""
    if isinstance(value, dict):
        return {str(k): json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(v) for v in value]
    if isinstance(value, np.ndarray):
        return json_ready(value.tolist())
    if isinstance(value, (np.integer, np.bool_)):
        return value.item()
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    return value


def json_text(value: Any, indent: int = 2) -> str:
    return json.dumps(json_ready(value), indent=indent, allow_nan=False)


def write_json(path: str | Path, value: Any) -> None:
    """Writes `value` as strict JSON (see json_ready), atomically."""
    write_text(path, json_text(value))
