"""Adversarial plan files, exports and output paths (the protocol of fuzzkit.py).

A case spoils a real approved plan (one field: another type, a special number, a shape, a
string with a newline, a deletion, a scaled array) or an output path (a FIFO, a device, a
directory, a user's directory, a name with a control character), and judges: a clean
ValueError, or an accepted file that is what it claims. The oracles are independent of the
schema: a time that strictly increases and fits ROS's int32, rates recomputed from positions
and times, identifiers by a regex of their own, an approval accepted only for content that was
not changed, exported numbers read back from the files, and output paths' kinds before and
after."""

from __future__ import annotations

import json
import math
import os
import re
import stat
import tempfile
from pathlib import Path

import numpy as np

from fuzzkit import FLOATS, Wrong

_SITE: dict = {}
NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
SPECIAL = FLOATS + [10**23, -1, 0, 2**31, "1.0", "", "a\nb", None, True, [], {}, [[1.0]]]


def _site():
    """One approved plan per process (built once: a plan takes a second)."""
    if not _SITE:
        from plans import approved_plan

        d = Path(tempfile.mkdtemp(prefix="gco-fuzz-plan-"))
        plan, scene = approved_plan(d)
        _SITE.update(dir=d, plan=plan, scene=scene, rec=json.loads(plan.read_text()))
    return _SITE


def _paths(node, prefix=()):
    """Every (path, value) of a JSON tree, arrays sampled at their first and last rows."""
    yield prefix, node
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list) and node:
        for i in {0, len(node) - 1}:
            yield from _paths(node[i], prefix + (i,))


def _set(rec, path, value):
    node = rec
    for k in path[:-1]:
        node = node[k]
    if value is _DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value


_DELETE = object()


def _spoilt(src) -> tuple[dict, tuple, object]:
    rec = json.loads(json.dumps(_site()["rec"]))
    paths = [p for p, _ in _paths(rec) if p]
    path = src.choice(paths)
    node = rec
    for k in path:
        node = node[k]
    kind = src.integer(0, 5)
    if kind == 0:
        value = src.choice(SPECIAL)
    elif kind == 1 and isinstance(node, (int, float)) and not isinstance(node, bool):
        value = node * src.choice([-1.0, 1e-9, 1.000001, 10.0, 1e6, 1e10, 0.0])
    elif kind == 2 and isinstance(node, list) and node:
        value = node[: src.integer(0, len(node) - 1)] if src.chance(0.5) else node + node[-1:]
    elif kind == 3 and isinstance(node, str):
        value = node + src.choice(["\n", "\r", "\x00", "]: #", ", joint_x", "$", " ", "é"])
    elif kind == 4 and isinstance(path[-1], str):
        value = _DELETE
    else:
        value = src.choice(SPECIAL)
    if isinstance(value, float) and not math.isfinite(value):
        value = str(value)  # JSON has no NaN: a string in its place
    _set(rec, path, value)
    return rec, path, value


def _equal(a, b) -> bool:
    """Deep equality of plan content: numbers as float64 (NaN as JSON's null), arrays by value."""
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_equal(a[k], b[k]) for k in a)
    try:
        x, y = np.asarray(a, float), np.asarray(b, float)
        return x.shape == y.shape and bool(np.all((x == y) | (np.isnan(x) & np.isnan(y))))
    except (TypeError, ValueError):
        pass
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_equal(u, v) for u, v in zip(a, b))
    return a == b


def _content_changed(loaded) -> bool:
    """Whether `loaded` differs from the untouched plan anywhere but its approval, by a deep
    comparison of the two records (not the code's hash)."""
    from gco.planfile import load_plan, to_dict

    if "loaded" not in _SITE:
        _SITE["loaded"] = to_dict(load_plan(_SITE["plan"]))
    a, b = dict(_SITE["loaded"]), to_dict(loaded)
    a.pop("approval", None)
    b.pop("approval", None)
    return not _equal(a, b)


def _check_accepted(loaded, rec_written, changed: bool) -> None:
    """What an accepted plan must be, judged without the schema."""
    changed = changed and _content_changed(loaded)
    tr = loaded.trajectory
    names = list(loaded.joint_names)
    if not all(NAME.match(n) for n in names) or len(set(names)) != len(names):
        raise Wrong(f"accepted joint names {names!r}")
    if not isinstance(loaded.method, str) or loaded.method not in ("GC", "GCO", "GCT", "GCOT"):
        raise Wrong(f"accepted method {loaded.method!r}")
    for text in (loaded.scene, loaded.collision, loaded.frame):
        if re.search(r"[\x00-\x1f\x7f]", text):
            raise Wrong(f"accepted a control character in {text!r}")
    if changed and loaded.approved:
        raise Wrong("a changed plan still counts as approved")
    if tr is None:
        return
    t, q = np.asarray(tr.time), np.asarray(tr.positions)
    if not (t[0] == 0 and np.all(np.diff(t) > 0) and t[-1] < 2**31):
        raise Wrong(f"accepted times {t[:3]}... {t[-1]}")
    vmax = np.asarray(tr.limits.velocity) * tr.limits.velocity_scale
    if not (np.all(np.isfinite(vmax)) and np.all(vmax > 0)):
        raise Wrong(f"accepted limits {vmax}")
    seg = np.abs(np.diff(q, axis=0)) / np.diff(t)[:, None]
    if np.any(seg > vmax * (1 + 1e-6)) or np.any(np.abs(tr.velocities) > vmax * (1 + 1e-6)):
        raise Wrong("accepted a trajectory faster than its limits")


def case_plan_file(ctx, src) -> str:
    from gco.planfile import load_plan, save_plan

    rec, path, value = _spoilt(src)
    changed = path[0] != "approval"  # the approval is not the plan's content
    d = Path(tempfile.mkdtemp(prefix="gco-fuzz-"))
    out = d / "p.json"
    text = json.dumps(rec)
    if src.chance(0.2):  # bytes of the file spoilt too
        b = bytearray(text.encode())
        for _ in range(src.integer(1, 4)):
            b[src.integer(0, len(b) - 1)] = src.integer(0, 255)
        out.write_bytes(bytes(b))
    else:
        out.write_text(text)
    try:
        loaded = load_plan(out)
    except ValueError as exc:
        if "\n" in str(exc) or not str(exc):
            raise Wrong(f"not one line: {exc!r}") from None
        return "clean"
    _check_accepted(loaded, rec, changed)
    if src.chance(0.3):  # NPZ round trip of what was accepted
        again = load_plan(save_plan(d / "p.npz", loaded))
        _check_accepted(again, rec, changed)
    return "ok"


def case_export(ctx, src) -> str:
    """A spoilt (or untouched) plan exported in every format, forced or not."""
    from gco.export import FORMATS, export

    site = _site()
    rec, changed = site["rec"], False
    if src.chance(0.7):
        rec, path, _ = _spoilt(src)
        changed = path[0] != "approval"
    d = Path(tempfile.mkdtemp(prefix="gco-fuzz-"))
    plan = d / "p.json"
    plan.write_text(json.dumps(rec))
    fmt = src.choice(FORMATS)
    out = d / {"krl": "prog.src", "ros2-bag": "bag", "ros2-yaml": "t.yaml", "csv": "t.csv"}[fmt]
    force = src.chance(0.5)
    try:
        written = export(plan, fmt, out, force=force)
    except ValueError as exc:
        if "\n" in str(exc) or not str(exc):
            raise Wrong(f"not one line: {exc!r}") from None
        return "clean"
    from gco.planfile import load_plan

    loaded = load_plan(plan)
    if changed and not force and _content_changed(loaded):
        raise Wrong(f"exported a changed plan without --force ({fmt})")
    _check_accepted(loaded, rec, changed)
    names, tr = list(loaded.joint_names), loaded.trajectory
    if fmt == "csv":
        lines = out.read_text().splitlines()
        if lines[0].split(",") != ["time"] + names or len(lines) != len(tr.time) + 1:
            raise Wrong("the CSV does not read back")
        back = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])
        if not np.array_equal(back[:, 0], tr.time) or not np.array_equal(back[:, 1:], tr.positions):
            raise Wrong("CSV numbers differ from the plan's")
    elif fmt == "ros2-yaml":
        text = out.read_text()
        m = re.search(r"^joint_names: \[(.*)\]$", text, re.M)
        if m is None or [n.strip() for n in m.group(1).split(",")] != names:
            raise Wrong("the YAML's joint names are not the plan's")
    elif fmt == "krl":
        src_text = out.read_text()
        if not re.search(r"^DEF prog\( \)$", src_text, re.M):
            raise Wrong("the KRL DEF is not the file's name")
        for p in written.paths:
            if any(ord(c) < 32 and c != "\n" for c in p.read_text()):
                raise Wrong("a control character in the KRL program")
    return "ok"


def case_output_path(ctx, src) -> str:
    """Exports and plan writes to paths that must not be destroyed."""
    from gco.export import export

    site = _site()
    d = Path(tempfile.mkdtemp(prefix="gco-fuzz-"))
    kind = src.choice(["fifo", "dir", "userdir", "symlink-dir", "device", "control", "file"])
    fmt = src.choice(["csv", "ros2-yaml", "krl", "ros2-bag"])
    name = {"krl": "prog.src", "ros2-yaml": "t.yaml"}.get(fmt, "t.csv" if fmt == "csv" else "bag")
    out = d / name
    if kind == "fifo":
        os.mkfifo(out)
    elif kind == "dir":
        out.mkdir()
    elif kind == "userdir":
        out.mkdir()
        (out / "notes.txt").write_text("mine")
    elif kind == "symlink-dir":
        (d / "real").mkdir()
        (d / "real" / "keep").write_text("keep")
        out.symlink_to(d / "real")
    elif kind == "device":
        if os.geteuid() != 0:
            return "ok"
        os.mknod(out, stat.S_IFCHR | 0o666, os.makedev(1, 3))  # a /dev/null of our own
    elif kind == "control":
        out = d / ("a\nb" + name)
    elif kind == "file":
        out.write_text("old")
    before = {p: (os.lstat(p).st_mode, p.read_bytes() if p.is_file() and not p.is_symlink()
                  and stat.S_ISREG(os.lstat(p).st_mode) else None)
              for p in d.rglob("*")}
    replace = src.chance(0.5)
    try:
        export(site["plan"], fmt, out, replace=replace)
        result = "ok"
    except ValueError as exc:
        if "\n" in str(exc):
            raise Wrong(f"not one line: {exc!r}") from None
        result = "clean"
    for p, (mode, data) in before.items():
        if not os.path.lexists(p):
            if p == out and stat.S_ISREG(mode):
                raise Wrong(f"{kind}: the regular file was removed, not replaced")
            if p != out:
                raise Wrong(f"{kind}: {p.name} was deleted")
            continue
        now = os.lstat(p).st_mode
        if stat.S_IFMT(now) != stat.S_IFMT(mode) and not (p == out and stat.S_ISREG(mode)):
            raise Wrong(f"{kind}: {p.name} changed from {stat.S_IFMT(mode):o} to {stat.S_IFMT(now):o}")
        if p.name in ("notes.txt", "keep") and p.read_bytes() != data:
            raise Wrong(f"{kind}: the user's {p.name} changed")
    return result


CASES = {"plan_file": case_plan_file, "export": case_export, "output_path": case_output_path}
