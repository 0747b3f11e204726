"""Argument checks of the ``gco`` command: bounded counts and seeds, output paths checked before
any work starts, and every failure turned into one line and an exit code (2: bad input, 1: the
job ran and failed), never a traceback."""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
import zipfile
from pathlib import Path
from typing import Callable

#: Documented upper bounds of the counts (``gco <sub> --help`` shows them).
MAX_JOBS = 256
MAX_STARTS = 10_000
MAX_PER_CELL = 100
MAX_ROUNDS = 100
MAX_SEED = 2**63 - 1


class Parser(argparse.ArgumentParser):
    """argparse with a one-line error (the usage is one --help away)."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: {message} (see {self.prog} --help)\n")


def bounded_int(lo: int, hi: int) -> Callable[[str], int]:
    """An argparse type: an integer in [lo, hi]."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"must be in [{lo}, {hi}], got {text}")
        return value
    return parse


def bounded_float(lo: float, hi: float) -> Callable[[str], float]:
    """An argparse type: a finite number in [lo, hi]."""
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        if not (math.isfinite(value) and lo <= value <= hi):
            raise argparse.ArgumentTypeError(f"must be a finite number in [{lo:g}, {hi:g}], "
                                             f"got {text}")
        return value
    return parse


seed = bounded_int(0, MAX_SEED)


def path_arg(text: str) -> str:
    """An argparse type: a path, which an empty argument is not (it would read the current
    directory, or fall back to a default silently)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("expected a path, got an empty argument")
    return text


def _probe_writable(directory: Path, what: str, path: str) -> None:
    """Creates and removes a file in the nearest existing ancestor of `directory`, the way
    gco.atomic will write there (a permission bit can lie, e.g. in /proc or for root)."""
    d = directory
    while not d.exists():
        if d.parent == d:
            break
        d = d.parent
    if not d.is_dir():
        raise ValueError(f"{what} {path}: {d} is not a directory")
    try:
        fd, tmp = tempfile.mkstemp(dir=d, prefix=".gco-probe")
        os.close(fd)
        os.unlink(tmp)
    except OSError as exc:
        raise ValueError(f"{what} {path}: cannot write in {d} ({exc.strerror})") from None


def output_file(path: str | os.PathLike | None, what: str) -> None:
    """ValueError unless `path` can be written as a regular file (None: not requested)."""
    if path is None:
        return
    from .atomic import check_replaceable

    check_replaceable(path, what)
    _probe_writable(Path(path).parent, what, str(path))


def output_dir(path: str | os.PathLike | None, what: str) -> None:
    """ValueError unless `path` is (or can be created as) a writable directory."""
    if path is None:
        return
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise ValueError(f"{what} {path} exists and is not a directory")
    _probe_writable(p, what, str(path))


def run(command: str, func: Callable[[], int]) -> int:
    """Runs a subcommand; every exception becomes one line on stderr and an exit code.
    Warnings (numpy's, a library's) are held back: on bad input the one line is all that is
    printed, with the first warning's text in it; otherwise each is one line after the work."""
    import warnings

    def fail(code: int, message: str) -> int:
        if code == 2 and caught:
            message += f" (warning: {str(caught[0].message).splitlines()[0]})"
        print(f"gco {command}: {message}", file=sys.stderr)
        return code

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("default")
        try:
            code = func()
        except KeyboardInterrupt:
            return fail(130, "interrupted")
        except (ValueError, zipfile.BadZipFile) as exc:  # bad input, also from the C++ core
            return fail(2, str(exc).replace("\n", " "))
        except OSError as exc:  # an input that cannot be read (missing, a device, EIO, ...)
            where = f": {exc.filename}" if exc.filename else ""
            return fail(2, f"{exc.strerror or exc}{where}")
        except RecursionError:  # nesting past Python's stack, in a parser we do not own
            return fail(2, "an input nested too deeply to read")
        except (RuntimeError, MemoryError) as exc:  # a step that could not be carried out
            return fail(1, str(exc).replace("\n", " ") or type(exc).__name__)
        except Exception as exc:  # noqa: BLE001 - the promise is one line, never a traceback
            if os.environ.get("GCO_TRACEBACK"):
                raise
            return fail(1, f"internal error ({type(exc).__name__}: {exc}); set GCO_TRACEBACK=1 "
                           "for the traceback")
    for w in caught:
        print(f"gco {command}: warning: {str(w.message).splitlines()[0]}", file=sys.stderr)
    return code
