"""Adversarial scene files and their judge, for the hypothesis test (tests/py/test_fuzz_scenes.py)
and the long campaign (the cases follow tests/py/fuzzkit.py's protocol: ``CASES[name](ctx, src)``,
``ctx`` unused here, ``src`` a fuzzkit.Source).

Each case takes a bundled scene (assets/scenes/*.toml), spoils it (a key deleted, misspelt or
added; a value of another type, non-finite, negative, zero, huge, a float for an integer; the
text truncated, bytes inserted, not UTF-8, nested deeply, too large; the URDF path broken),
writes it to a temporary directory and loads it with gco.worksite.load_worksite. The judge:
``clean`` is a ValueError whose message is one line naming the file; ``ok`` is a loaded
worksite whose every value is what the TOML text says (read again with tomllib, checked against
the documented domain stated here, not in gco.worksite); anything else is ``wrong`` (a Wrong) or
a ``traceback`` (another exception). One case in twenty of ``check_scene_cli`` runs
``gco check-scene`` in a subprocess: exit 0, 1 or 2, at most one line on stderr, no traceback."""

from __future__ import annotations

import atexit
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

import numpy as np

from fuzzkit import Source, Wrong

ROOT = Path(__file__).resolve().parents[2]
SCENES = sorted((ROOT / "assets" / "scenes").glob("*.toml"))
URDF_DIR = ROOT / "assets" / "urdf"

# The documented domain (docs of gco.worksite.load_worksite and the scene files), stated here
# independently: the keys of every table, which are optional, and the bounds of the values.
KEYS = {
    "grid": {"module", "rows", "cols", "origin", "plane_height", "tee_width", "tee_depth",
             "flange_thickness", "web_thickness"},
    "slab": {"height", "thickness"},
    "tile": {"size", "mass"},
    "robot": {"urdf", "base_link", "tip_link", "base_position", "base_yaw", "platform_size"},
    "cells": {"demonstration", "targets"},
    "feed": {"position", "yaw", "lift", "approach", "slide", "rail"},
    "tool": {"mass", "com", "inertia", "vacuum_output", "vacuum_switch", "switch_timeout", "grip",
             "settle", "retract", "stop"},
}
OBSTACLE_KEYS = {"name", "size", "position", "rpy"}
TOLERANCE_KEYS = {"tee_offset", "tee_twist", "grid_offset", "grid_rotation", "plane_height",
                  "tile_size", "seed"}
MAX_LENGTH, MAX_ANGLE, MAX_BYTES = 1000.0, 360.0, 1 << 20

# Values a key may be set to: other types, special and extreme numbers.
VALUES = ["true", "false", "'2.8'", '""', "inf", "-inf", "nan", "+nan", "-1.0", "0", "0.0",
          "-0.0", "1e308", "-1e308", "1e-320", "5e-324", "99999999999999999999999",
          "0x7fffffffffffffff", "-9223372036854775808", "1e6", "7.0", "7", "2.0", "[]",
          "[1, 2]", "[1.0, 2.0, 3.0]", "[0.5, nan, 0.1]", "[inf, 0, 0]", "[true, 1, 2]",
          "[[2, 5]]", "[[2.0, 5]]", "[[2, 5], [2, 5]]", "[[-1, 0]]", "[[99999999999, 0]]",
          "{}", "{ a = 1 }", "1979-05-27", "07:32:00", "1979-05-27T07:32:00Z", "'x\\ny'",
          '"a\\u0000b"', '"\\u2028"', "[[1, 2], 3]", "[\"a\", \"b\", \"c\"]", "0.6", "3.6",
          "[0.6, 1.2]", "[0.595, 0.595, 0.015]", "1.0e-4", "1e-7", "-1e-9", "1000.0",
          "1000.5", "360.0", "361.0"]
INSERTS = [b"\x00", b"\xff", b"\xc3", b"\xe2\x80\xa8", b"\n[", b"]", b"=", b'"', b"'", b"#",
           b"\r", b"\n", b"[[obstacles]]\n", b"\n[grid]\n", b"\t", b"\\", b"{", b"\xef\xbb\xbf"]
_KEY_LINE = re.compile(r"^(\s*)([A-Za-z_][A-Za-z0-9_]*)(\s*=\s*)(.*?)(\s*(#.*)?)$")

_TMP: list[Path] = []


def _tmp() -> Path:
    """This process's scratch directory (removed at exit)."""
    if not _TMP:
        d = Path(tempfile.mkdtemp(prefix="gco-fuzz-scenes-"))
        atexit.register(shutil.rmtree, d, True)
        _TMP.append(d)
    return _TMP[0]


def _source_text(src: Source) -> str:
    """A bundled scene with its URDF path made absolute (the copy lives elsewhere)."""
    text = src.choice(SCENES).read_text()
    return text.replace('"../urdf/', f'"{URDF_DIR}/')


def _key_lines(text: str) -> list[tuple[int, re.Match]]:
    return [(i, m) for i, line in enumerate(text.split("\n")) if (m := _KEY_LINE.match(line))]


def _replace_line(text: str, i: int, line: str | None) -> str:
    lines = text.split("\n")
    if line is None:
        del lines[i]
    else:
        lines[i] = line
    return "\n".join(lines)


def _misspell(key: str, src: Source) -> str:
    k = src.integer(0, 4)
    i = src.integer(0, len(key) - 1)
    if k == 0 and len(key) > 2:  # swap two letters
        i = min(i, len(key) - 2)
        return key[:i] + key[i + 1] + key[i] + key[i + 2:]
    if k == 1 and len(key) > 1:  # drop one
        return key[:i] + key[i + 1:]
    if k == 2:  # double one
        return key[:i] + key[i] + key[i:]
    if k == 3:
        return key.upper()
    return key + src.choice(["s", "_", "2", "_x"])


def _write(text: str | bytes, name: str = "scene.toml") -> Path:
    path = _tmp() / name
    if isinstance(text, str):
        path.write_text(text, encoding="utf-8", newline="")
    else:
        path.write_bytes(text)
    return path


# --------------------------------------------------------------------------------- the judge
def judge(path: Path, text: str | bytes) -> str:
    """``clean`` or ``ok`` for what load_worksite does with `path` (whose content is `text`);
    a Wrong otherwise. Other exceptions propagate (a traceback)."""
    from gco.worksite import load_worksite

    try:
        ws = load_worksite(path)
    except ValueError as exc:
        msg = str(exc)
        if not msg.strip():
            raise Wrong("ValueError without a message") from None
        if len(msg.splitlines()) != 1 or "\n" in msg or "\r" in msg:
            raise Wrong(f"a message of {len(msg.splitlines())} lines: {msg!r}"[:300]) from None
        if str(path) not in msg:
            raise Wrong(f"the message does not name the file: {msg!r}"[:300]) from None
        if "cannot validate the scene" in msg:  # the loader's safety net: a missed check
            raise Wrong(f"an unchecked error: {msg}"[:300]) from None
        if len(msg) > 600:
            raise Wrong(f"a message of {len(msg)} characters") from None
        return "clean"
    oracle(ws, path, text)
    return "ok"


def _num(raw, what: str, lo=-MAX_LENGTH, hi=MAX_LENGTH) -> float:
    if isinstance(raw, bool) or not isinstance(raw, (int, float)):
        raise Wrong(f"{what} = {raw!r} accepted as a number")
    if not (math.isfinite(raw) and lo <= raw <= hi):
        raise Wrong(f"{what} = {raw!r} accepted outside [{lo}, {hi}]")
    return float(raw)


def _size(raw, what: str) -> float:
    v = _num(raw, what)
    if v <= 0:
        raise Wrong(f"{what} = {raw!r} accepted as a size")
    return v


def _vec(raw, n: int, what: str, item=_num) -> np.ndarray:
    if not isinstance(raw, list) or len(raw) != n:
        raise Wrong(f"{what} = {raw!r} accepted as {n} numbers")
    return np.array([item(v, f"{what}[{k}]") for k, v in enumerate(raw)])


def _same(got, want, what: str, tol: float = 0.0) -> None:
    g, w = np.asarray(got, float), np.asarray(want, float)
    if g.shape != w.shape or not np.all(np.abs(g - w) <= tol):
        raise Wrong(f"{what}: loaded {got!r}, the file says {want!r}"[:300])


def _same_rotation(q, want_matrix, what: str) -> None:
    from scipy.spatial.transform import Rotation

    got = Rotation.from_quat(np.asarray(q, float)).as_matrix()
    if not np.allclose(got, want_matrix, atol=1e-9):
        raise Wrong(f"{what}: loaded orientation {q!r} is not the file's")


def _cells(raw, what: str, rows: int, cols: int) -> list[tuple[int, int]]:
    if not isinstance(raw, list):
        raise Wrong(f"{what} = {raw!r} accepted as cells")
    out = []
    for c in raw:
        if (not isinstance(c, list) or len(c) != 2
                or any(isinstance(v, bool) or not isinstance(v, int) for v in c)):
            raise Wrong(f"{what}: {c!r} accepted as a cell")
        if not (0 <= c[0] < rows and 0 <= c[1] < cols):
            raise Wrong(f"{what}: {c!r} accepted outside the {rows} x {cols} grid")
        out.append((c[0], c[1]))
    if len(set(out)) != len(out):
        raise Wrong(f"{what}: a cell listed twice accepted")
    return out


def oracle(ws, path: Path, text: str | bytes) -> None:
    """Every value of the loaded worksite `ws` is what `text` says, and what it says is within
    the documented domain."""
    from scipy.spatial.transform import Rotation

    data = text.encode() if isinstance(text, str) else text
    if len(data) > MAX_BYTES:
        raise Wrong(f"a scene of {len(data)} bytes accepted")
    try:
        raw = tomllib.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError, RecursionError, ValueError) as exc:
        raise Wrong(f"accepted a file tomllib refuses ({type(exc).__name__}: "
                    f"{exc})"[:300]) from None
    for key in raw:
        if key not in (*KEYS, "obstacles", "tolerance"):
            raise Wrong(f"unknown key {key!r} accepted")
    for table, keys in KEYS.items():
        t = raw.get(table, {})
        if not isinstance(t, dict) or set(t) - keys:
            raise Wrong(f"[{table}] with keys {sorted(t) if isinstance(t, dict) else t!r} accepted")
    g, slab, tile, robot = raw["grid"], raw["slab"], raw["tile"], raw["robot"]
    cells = raw.get("cells", {})
    # grid
    mod = g["module"]
    module = _vec(mod, 2, "grid.module", _size) if isinstance(mod, list) else \
        np.full(2, _size(mod, "grid.module"))
    _same(ws.module, module, "grid.module")
    for key in ("rows", "cols"):
        v = g[key]
        if isinstance(v, bool) or not isinstance(v, int) or not 5 <= v <= 200:
            raise Wrong(f"grid.{key} = {v!r} accepted")
        _same(getattr(ws, key), v, f"grid.{key}")
    if g["rows"] * g["cols"] > 2500:
        raise Wrong("more than 2,500 cells accepted")
    _same(ws.origin, _vec(g["origin"], 2, "grid.origin"), "grid.origin")
    _same(ws.plane_height, _num(g["plane_height"], "grid.plane_height"), "grid.plane_height")
    for key in ("tee_width", "tee_depth", "flange_thickness", "web_thickness"):
        _same(getattr(ws, key), _size(g[key], f"grid.{key}"), f"grid.{key}")
    # slab and tile
    _same(ws.slab_height, _num(slab["height"], "slab.height"), "slab.height")
    _same(ws.slab_thickness, _size(slab["thickness"], "slab.thickness"), "slab.thickness")
    _same(ws.tile_size, _vec(tile["size"], 3, "tile.size", _size), "tile.size")
    _same(ws.tile_mass, _size(tile.get("mass", 1.6), "tile.mass"), "tile.mass")
    # robot
    urdf = robot["urdf"]
    if not isinstance(urdf, str):
        raise Wrong(f"robot.urdf = {urdf!r} accepted")
    want = (path.parent / urdf).resolve()
    if Path(ws.urdf) != want or not want.is_file():
        raise Wrong(f"robot.urdf: loaded {ws.urdf}, the file says {want}")
    for key, default in (("base_link", "base_link"), ("tip_link", "tcp")):
        v = robot.get(key, default)
        if not isinstance(v, str) or not v or not v.isprintable():
            raise Wrong(f"robot.{key} = {v!r} accepted")
        if getattr(ws, key) != v:
            raise Wrong(f"robot.{key}: loaded {getattr(ws, key)!r}, the file says {v!r}")
    _same(ws.base_pose[:3], _vec(robot["base_position"], 3, "robot.base_position"),
          "robot.base_position")
    yaw = _num(robot.get("base_yaw", 0.0), "robot.base_yaw", -MAX_ANGLE, MAX_ANGLE)
    _same_rotation(ws.base_pose[3:], Rotation.from_euler("z", yaw, degrees=True).as_matrix(),
                   "robot.base_yaw")
    if "platform_size" in robot:
        _same(ws.platform_size, _vec(robot["platform_size"], 3, "robot.platform_size", _size),
              "robot.platform_size")
    elif ws.platform_size is not None:
        raise Wrong("robot.platform_size: loaded one the file has not")
    # cells
    if not isinstance(cells, dict):
        raise Wrong(f"cells = {cells!r} accepted")
    demo = _cells(cells.get("demonstration", []), "cells.demonstration", g["rows"], g["cols"])
    targets = _cells(cells.get("targets", []), "cells.targets", g["rows"], g["cols"])
    if set(demo) & set(targets):
        raise Wrong("a cell both demonstration and target accepted")
    if ws.demonstration_cells != demo or ws.target_cells != targets:
        raise Wrong(f"cells: loaded {ws.demonstration_cells}, {ws.target_cells}, the file says "
                    f"{demo}, {targets}")
    # obstacles
    obs = raw.get("obstacles", [])
    if not isinstance(obs, list) or len(obs) != len(ws.obstacles):
        raise Wrong(f"obstacles: loaded {len(ws.obstacles)}, the file says {obs!r}"[:300])
    names = set()
    for i, (ob, (name, size, at)) in enumerate(zip(obs, ws.obstacles)):
        if not isinstance(ob, dict) or set(ob) - OBSTACLE_KEYS:
            raise Wrong(f"obstacles[{i}] = {ob!r} accepted"[:300])
        if ob.get("name") != name or not isinstance(name, str) or not name.isprintable():
            raise Wrong(f"obstacles[{i}].name: loaded {name!r}, the file says {ob.get('name')!r}")
        if name in names or name == "slab" or name.startswith(("main_tee_", "cross_tee_",
                                                               "feed_")):
            raise Wrong(f"obstacles[{i}].name {name!r} used twice accepted")
        names.add(name)
        _same(size, _vec(ob["size"], 3, f"obstacles[{i}].size", _size), f"obstacles[{i}].size")
        _same(at[:3], _vec(ob["position"], 3, f"obstacles[{i}].position"),
              f"obstacles[{i}].position")
        rpy = _vec(ob.get("rpy", [0.0, 0.0, 0.0]), 3, f"obstacles[{i}].rpy",
                   lambda v, w: _num(v, w, -MAX_ANGLE, MAX_ANGLE))
        _same_rotation(at[3:], Rotation.from_euler("xyz", rpy, degrees=True).as_matrix(),
                       f"obstacles[{i}].rpy")
    # tolerance
    tol = raw.get("tolerance", {})
    if not isinstance(tol, dict) or set(tol) - TOLERANCE_KEYS:
        raise Wrong(f"tolerance = {tol!r} accepted"[:300])
    for key in TOLERANCE_KEYS - {"seed"}:
        v = _num(tol.get(key, 0.0), f"tolerance.{key}", 0.0, MAX_LENGTH)
        want_v = math.radians(v) if key in ("tee_twist", "grid_rotation") else v
        _same(getattr(ws.tolerance, key), want_v, f"tolerance.{key}", 1e-15)
    seed = tol.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0 or seed != ws.tolerance.seed:
        raise Wrong(f"tolerance.seed = {seed!r} loaded as {ws.tolerance.seed!r}")
    # feed and tool (gco.cycle): what the file says, within the domain, or the defaults
    feed = raw.get("feed")
    if feed is None:
        if ws.feed is not None:
            raise Wrong("a feed without [feed]")
    else:
        if ws.feed is None:
            raise Wrong("[feed] dropped")
        _same(ws.feed.position, _vec(feed.get("position"), 3, "feed.position"), "feed.position")
        _same(ws.feed.yaw, math.radians(_num(feed.get("yaw", 0.0), "feed.yaw", -MAX_ANGLE,
                                             MAX_ANGLE)), "feed.yaw", 1e-15)
        for key, default in (("lift", 0.05), ("approach", 0.05), ("slide", 0.40), ("rail", 0.03)):
            _same(getattr(ws.feed, key), _size(feed.get(key, default), f"feed.{key}"), f"feed.{key}")
    tool = raw.get("tool", {})
    defaults = dict(mass=8.0, com=[0.0, 0.0, 0.1], inertia=[0.06, 0.06, 0.03], vacuum_output=1,
                    vacuum_switch=1, switch_timeout=2.0, grip=0.5, settle=1.0, retract=0.1,
                    stop=0.1)
    for key, default in defaults.items():
        v = tool.get(key, default)
        if key in ("com", "inertia"):
            want = _vec(v, 3, f"tool.{key}", _size if key == "inertia" else _num)
        elif key.startswith("vacuum"):
            if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= 4096:
                raise Wrong(f"tool.{key} = {v!r} accepted")
            want = v
        elif key == "retract":
            want = _size(v, "tool.retract")
        elif key == "mass":
            want = _num(v, "tool.mass", 0.0, 1000.0)
            if want <= 0:
                raise Wrong(f"tool.mass = {v!r} accepted")
        else:
            want = _num(v, f"tool.{key}", 0.0, 60.0)
        _same(getattr(ws.tool, key), want, f"tool.{key}")
    # and the derived geometry is finite
    for name, size, at in ws.boxes():
        if not (np.all(np.isfinite(size)) and np.all(size > 0) and np.all(np.isfinite(at))):
            raise Wrong(f"box {name} of size {size} at {at}")


# --------------------------------------------------------------------------------- the cases
def case_scene_key(ctx, src: Source) -> str:
    """A key deleted, misspelt, added unknown, or a table renamed or duplicated."""
    text = _source_text(src)
    lines = _key_lines(text)
    i, m = src.choice(lines)
    kind = src.integer(0, 4)
    if kind == 0:
        text = _replace_line(text, i, None)
    elif kind == 1:
        text = _replace_line(text, i, m.group(1) + _misspell(m.group(2), src) + m.group(3)
                             + m.group(4))
    elif kind == 2:
        text = _replace_line(text, i, m.group(0) + "\n" + src.choice(
            ["colour = 1", "spacing = 0.6", "plane_hieght = 2.8", "Rows = 7", "size_ = 1",
             "'rows' = 7", "grid.rows = 7", "\"a\\nb\" = 1", "tile = 1"]))
    elif kind == 3:
        headers = [h for h in re.findall(r"^\[\[?[a-z]+\]\]?$", text, flags=re.M)]
        h = src.choice(headers)
        name = h.strip("[]")
        text = text.replace(h, h.replace(name, _misspell(name, src)), 1)
    else:  # a key written twice (TOML refuses) or moved to the top
        if src.chance(0.5):
            text = _replace_line(text, i, m.group(0) + "\n" + m.group(0))
        else:
            text = m.group(0).strip() + "\n" + _replace_line(text, i, None)
    return judge(_write(text), text)


def case_scene_value(ctx, src: Source) -> str:
    """A value of another type, non-finite, negative, zero, huge, tiny, a float for an integer,
    or one element of an array spoilt."""
    text = _source_text(src)
    i, m = src.choice(_key_lines(text))
    value = m.group(4)
    if value.startswith("[") and src.chance(0.5):
        items = [s for s in re.split(r"([\d.eE+\-]+)", value)]
        nums = [k for k, s in enumerate(items) if re.fullmatch(r"[\d.eE+\-]+", s)]
        if nums:
            k = src.choice(nums)
            items[k] = src.choice(VALUES)
        new = "".join(items)
    elif src.chance(0.3) and re.fullmatch(r"-?[\d.]+(e-?\d+)?", value):
        new = repr(float(value) * src.choice([-1.0, 0.0, 1e-9, 1e3, 1e12, 1.0 + 1e-12, 0.5, 2.0]))
        new = {"inf": "inf", "-inf": "-inf", "nan": "nan"}.get(new, new)
    else:
        new = src.choice(VALUES)
    text = _replace_line(text, i, m.group(1) + m.group(2) + m.group(3) + new)
    return judge(_write(text), text)


def case_scene_bytes(ctx, src: Source) -> str:
    """The text truncated, bytes inserted, re-encoded, nested deeply or grown too large."""
    data = _source_text(src).encode()
    kind = src.integer(0, 6)
    if kind == 0:
        data = data[: src.integer(0, len(data))]
    elif kind == 1:
        for _ in range(src.integer(1, 3)):
            at = src.integer(0, len(data))
            data = data[:at] + src.choice(INSERTS) + data[at:]
    elif kind == 2:
        data = src.choice([data.decode().encode("utf-16"), data.replace(b"metres", b"m\xe8tres")
                           + b"# caf\xe9\n", b"\xef\xbb\xbf" + data, data.replace(b"\n", b"\r\n"),
                           data.replace(b"\n", b"\r"), data + b"\x1a"])
    elif kind == 3:
        depth = src.choice([10, 100, 500, 990, 1200, 5000, 100000])
        open_, close = src.choice([(b"[", b"]"), (b"{a=", b"}")])
        inner = b"1" if open_ == b"{a=" else b""
        line = b"deep = " + open_ * depth + inner + close * depth + b"\n"
        at = data.index(b"\n", data.index(b"[grid]")) + 1
        data = data[:at] + line + data[at:]
    elif kind == 4:
        size = src.choice([MAX_BYTES - len(data) - 10, MAX_BYTES, MAX_BYTES + 1, 4 * MAX_BYTES])
        data = data + b"#" * max(0, size - len(data)) + b"\n"
    elif kind == 5:  # a line duplicated or dropped
        lines = data.split(b"\n")
        k = src.integer(0, len(lines) - 1)
        lines.insert(k, lines[k]) if src.chance(0.5) else lines.pop(k)
        data = b"\n".join(lines)
    else:  # a deeply dotted table, or a long line
        if src.chance(0.5):
            data = b"[" + b".".join([b"a"] * src.choice([3, 300, 3000])) + b"]\n" + data
        else:
            digits = b"1" * src.choice([20, 400, 5000])
            data = data.replace(b"rows = ", b"rows = " + digits + b" #", 1)
    return judge(_write(data), data)


def case_scene_urdf(ctx, src: Source) -> str:
    """robot.urdf missing, a directory, a device, not a URDF, empty, odd characters, long."""
    text = _source_text(src)
    tmp = _tmp()
    (tmp / "a_dir").mkdir(exist_ok=True)
    (tmp / "not_urdf.txt").write_text("hello\n")
    (tmp / "empty.urdf").write_text("")
    link = tmp / "loop.urdf"
    if not link.is_symlink():
        link.symlink_to(link)
    value = src.choice([
        '"missing.urdf"', '"a_dir"', f'"{tmp}"', '"/dev/null"', '"/dev/zero"', '"/proc/self/mem"',
        '"not_urdf.txt"', '"empty.urdf"', '"loop.urdf"', '""', '"a\\u0000b"', '"a\\nb"',
        '"' + "x" * 5000 + '"', '"' + "d/" * 3000 + 'r.urdf"', "3", "true", "[\"a\"]",
        f'"{URDF_DIR / "kuka_kr6r900sixx.urdf"}"', '"../../etc/passwd"', '"scene.toml"',
        f'"{URDF_DIR}/../urdf/./kuka_kr120r2500pro.urdf"'])
    text = re.sub(r"^urdf = .*$", lambda _: f"urdf = {value}", text, count=1, flags=re.M)
    return judge(_write(text), text)


def case_scene_valid(ctx, src: Source) -> str:
    """Plausible edits (values moved a little, optional keys dropped, obstacles turned, a
    tolerance set): a load whose values are the file's, or a clean refusal."""
    text = _source_text(src)
    for _ in range(src.integer(1, 4)):
        lines = _key_lines(text)
        i, m = src.choice(lines)
        key, value = m.group(2), m.group(4)
        if re.fullmatch(r"-?\d+\.\d*", value):
            v = float(value) * src.uniform(0.95, 1.05) + src.uniform(-0.01, 0.01)
            new = repr(v)
        elif key == "rpy" or key == "base_yaw":
            new = (f"[{src.uniform(-180, 180)}, {src.uniform(-90, 90)}, {src.uniform(-360, 360)}]"
                   if key == "rpy" else repr(src.uniform(-360, 360)))
        elif (key in ("mass", "base_yaw", "platform_size", "base_link", "tip_link")
              and src.chance(0.5)):
            text = _replace_line(text, i, None)
            continue
        else:
            continue
        text = _replace_line(text, i, m.group(1) + key + m.group(3) + new)
    if src.chance(0.3):
        text = re.sub(r"^seed = \d+", lambda _: f"seed = {src.integer(0, 2**62)}", text,
                      flags=re.M)
    return judge(_write(text), text)


def case_check_scene_cli(ctx, src: Source) -> str:
    """Mostly a spoilt scene loaded in process; one time in twenty ``gco check-scene`` on it
    in a subprocess (slow): exit 0, 1 or 2 and at most one line on stderr, no traceback."""
    if not src.chance(0.05):
        return src.choice([case_scene_value, case_scene_key, case_scene_urdf])(ctx, src)
    return check_scene_cli(src)


def check_scene_cli(src: Source) -> str:
    """``gco check-scene`` on a scene spoilt by one of the cases (or left whole)."""
    # Spoil a scene as a case does, but keep the file the case wrote.
    mutate = src.choice([case_scene_value, case_scene_key, case_scene_urdf, case_scene_bytes,
                         case_scene_valid, None])
    if mutate is None:
        path = _write(_source_text(src))
        loads = "ok"
    else:
        loads = mutate(None, src)
        path = _tmp() / "scene.toml"
    env = dict(os.environ, PYTHONPATH=str(ROOT / "python"))
    env.pop("GCO_TRACEBACK", None)
    r = subprocess.run([sys.executable, "-m", "gco.cli", "check-scene", str(path)], env=env,
                       capture_output=True, text=True, timeout=300)
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    if r.returncode not in (0, 1, 2):
        raise Wrong(f"check-scene exit {r.returncode}: {r.stderr[-300:]!r}")
    if len(lines) > 1 or "Traceback" in r.stderr:
        raise Wrong(f"check-scene wrote {len(lines)} lines on stderr: {r.stderr[-400:]!r}")
    if loads == "clean" and r.returncode != 2:
        raise Wrong(f"a scene load_worksite refuses gave exit {r.returncode}")
    if r.returncode == 2 and not lines:
        raise Wrong("exit 2 without a message")
    if r.returncode in (0, 1) and not r.stdout.rstrip().endswith(("cells pass",)) and \
            "cells pass" not in r.stdout:
        raise Wrong(f"exit {r.returncode} without the summary: {r.stdout[-300:]!r}")
    return "ok" if r.returncode in (0, 1) else "clean"


CASES = {f.__name__[5:]: f for f in (case_scene_key, case_scene_value, case_scene_bytes,
                                      case_scene_urdf, case_scene_valid, case_check_scene_cli)}

