"""Demonstrations from the recorders people own: ROS 2 bags (a ``geometry_msgs/PoseStamped``
topic, as ``vrpn_mocap`` publishes, or a frame out of ``/tf`` and ``/tf_static``) and OptiTrack
Motive's CSV export, into a bundle directory gco learns from (``gco import-demos``).

- Time: the messages' header stamps (a bag's log time when a stamp is zero); samples are sorted,
  a repeated stamp keeps its first sample, and gaps longer than ``dropout`` are reported as
  tracker dropouts.
- Several demonstrations in one recording are split at gaps longer than ``split_gap`` or at each
  message on a ``marker`` topic.
- A tracker-to-world calibration (YAML: ``translation: [x, y, z]`` in m and ``rotation: [qx, qy,
  qz, qw]``, the tracker's frame in the world) is applied on import; Motive's units and up axis
  are read from its header and turned into metres, z up.
- The poses are of the tool's link the tracked body is fixed to (``tool_frame``, default
  ``tcp``); each CSV's ``# frame:`` line says which, and loading converts them to the tcp.

Every problem is a ValueError with one line naming the file: a topic that does not exist, a
message type that is not a pose, a frame with no chain, no message in range.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._pose import compose_rows
from .demos import save_csv_frame


@dataclass
class Recording:
    """Samples of one tracked frame: time (s), positions (m), orientations (x, y, z, w)."""

    source: str
    time: np.ndarray
    positions: np.ndarray
    orientations: np.ndarray
    markers: list = field(default_factory=list)   # marker times (s)
    notes: list = field(default_factory=list)     # what was dropped or reported


@dataclass
class Imported:
    """What an import wrote: the files and, per demonstration, its samples and what was dropped."""

    paths: list
    report: list


# ------------------------------------------------------------------------------ calibration
def load_calibration(path) -> np.ndarray:
    """The tracker's frame in the world (7,) from a YAML file of ``translation`` (3 numbers, m)
    and ``rotation`` (a unit quaternion x, y, z, w)."""
    import yaml

    from .files import decode_utf8, read_bounded

    text = decode_utf8(read_bounded(path, 1 << 16, "calibration file"), path)
    try:
        d = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ValueError(f"{path}: not YAML ({str(exc).splitlines()[0]})") from None
    if not isinstance(d, dict) or set(d) != {"translation", "rotation"}:
        raise ValueError(f"{path}: a calibration holds exactly 'translation: [x, y, z]' and "
                         "'rotation: [qx, qy, qz, qw]'")
    try:
        t = np.array(d["translation"], float)
        q = np.array(d["rotation"], float)
    except (TypeError, ValueError):
        raise ValueError(f"{path}: translation and rotation must be lists of numbers") from None
    if t.shape != (3,) or q.shape != (4,) or not (np.all(np.isfinite(t)) and np.all(np.isfinite(q))):
        raise ValueError(f"{path}: translation needs 3 finite numbers, rotation 4")
    if abs(np.linalg.norm(q) - 1) > 1e-6:
        raise ValueError(f"{path}: rotation is not a unit quaternion (norm {np.linalg.norm(q):.6f})")
    return np.concatenate([t, q])


def _apply(pose7: np.ndarray, p: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """world_T_sample = pose7 * tracker_T_sample, row-wise."""
    out = compose_rows(pose7, np.column_stack([p, q]))
    return out[:, :3], out[:, 3:]


# ------------------------------------------------------------------------------ ROS 2 bags
def _stamp(header, log_ns: int) -> float:
    ns = int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)
    return (ns if ns > 0 else log_ns) * 1e-9


def read_bag(path, topic: str | None = None, frame: str | None = None,
             marker: str | None = None) -> Recording:
    """The poses of a bag (a rosbag2 directory, sqlite3 or mcap): of PoseStamped `topic`, or of
    `frame` through /tf and /tf_static (the chain from the tree's root resolved at each update);
    with `marker`, the times of that topic's messages."""
    from rosbags.highlevel import AnyReader

    path = Path(path)
    if (topic is None) == (frame is None):
        raise ValueError(f"{path}: give one of --topic (a PoseStamped topic) or --frame (a /tf frame)")
    try:
        reader = AnyReader([path])
        reader.open()
    except Exception as exc:  # noqa: BLE001 - any reader failure is a bag that does not read
        raise ValueError(f"{path}: not a readable ROS 2 bag ({type(exc).__name__}: "
                         f"{str(exc).splitlines()[0] if str(exc) else ''})") from None
    try:
        topics = {c.topic: c.msgtype for c in reader.connections}
        markers: list[float] = []
        if marker is not None and marker not in topics:
            raise ValueError(f"{path}: no marker topic {marker!r} (topics: {', '.join(sorted(topics))})")
        rows = []
        if topic is not None:
            if topic not in topics:
                raise ValueError(f"{path}: no topic {topic!r} (topics: {', '.join(sorted(topics))})")
            if topics[topic] != "geometry_msgs/msg/PoseStamped":
                raise ValueError(f"{path}: {topic} carries {topics[topic]}, not "
                                 "geometry_msgs/msg/PoseStamped")
            wanted = [c for c in reader.connections if c.topic in (topic, marker)]
            for conn, log_ns, raw in reader.messages(connections=wanted):
                msg = reader.deserialize(raw, conn.msgtype)
                if conn.topic == marker:
                    markers.append(log_ns * 1e-9)
                    continue
                p, o = msg.pose.position, msg.pose.orientation
                rows.append([_stamp(msg.header, log_ns), p.x, p.y, p.z, o.x, o.y, o.z, o.w])
        else:
            tf = [c for c in reader.connections if c.topic in ("/tf", "/tf_static", marker)]
            if not any(c.topic in ("/tf", "/tf_static") for c in tf):
                raise ValueError(f"{path}: no /tf or /tf_static topic for frame {frame!r}")
            edges: dict[str, tuple[str, np.ndarray]] = {}   # child -> (parent, pose)
            for conn, log_ns, raw in reader.messages(connections=tf):
                msg = reader.deserialize(raw, conn.msgtype)
                if conn.topic == marker:
                    markers.append(log_ns * 1e-9)
                    continue
                stamp, touched = None, False
                for ts in msg.transforms:
                    tr, r = ts.transform.translation, ts.transform.rotation
                    edges[ts.child_frame_id] = (ts.header.frame_id,
                                                np.array([tr.x, tr.y, tr.z, r.x, r.y, r.z, r.w]))
                    stamp = _stamp(ts.header, log_ns)
                    touched = True
                if touched and conn.topic == "/tf":
                    pose = _chain(edges, frame)
                    if pose is not None:
                        rows.append([stamp, *pose])
            if not rows:
                known = sorted(set(edges) | {p for p, _ in edges.values()})
                raise ValueError(f"{path}: frame {frame!r} has no chain to a root in /tf "
                                 f"(frames: {', '.join(known) or 'none'})")
    finally:
        reader.close()
    if not rows:
        raise ValueError(f"{path}: no message on {topic}")
    a = np.array(rows, float)
    return Recording(str(path), a[:, 0], a[:, 1:4], a[:, 4:8], markers)


def _chain(edges: dict, frame: str):
    """The pose of `frame` in its tree's root, composing the edges up to it; None while an edge
    is missing. A cycle is an error."""
    from ._pose import compose

    pose = np.array([0, 0, 0, 0, 0, 0, 1.0])
    seen = set()
    node = frame
    while node in edges:
        if node in seen:
            raise ValueError(f"/tf has a cycle through {node!r}")
        seen.add(node)
        parent, p = edges[node]
        pose = compose(p, pose)
        node = parent
    return pose if seen else None


# ------------------------------------------------------------------------------ Motive CSV
_UNITS = {"meters": 1.0, "centimeters": 0.01, "millimeters": 0.001}


def read_motive(path, body: str) -> Recording:
    """Rigid body `body` of an OptiTrack Motive CSV export (quaternion rotations): its header's
    Length Units and Up Axis (Y when absent, Motive's default) turned into metres, z up; rows
    where the body was not tracked (empty fields) are dropped and reported."""
    from .files import decode_utf8, read_bounded

    path = Path(path)
    text = decode_utf8(read_bounded(path, 1 << 30, "Motive CSV"), path, bom=True)
    rows = list(csv.reader(io.StringIO(text)))
    if not rows or not rows[0] or rows[0][0] != "Format Version":
        raise ValueError(f"{path}: not a Motive CSV export (its first line starts 'Format Version')")
    head = dict(zip(rows[0][0::2], rows[0][1::2]))
    if head.get("Rotation Type", "Quaternion") != "Quaternion":
        raise ValueError(f"{path}: rotations are {head['Rotation Type']}; export quaternions")
    unit = _UNITS.get(head.get("Length Units", "Meters").lower())
    if unit is None:
        raise ValueError(f"{path}: unknown Length Units {head.get('Length Units')!r}")
    up = head.get("Up Axis", "Y").upper()
    if up not in ("Y", "Z"):
        raise ValueError(f"{path}: unknown Up Axis {up!r}")
    # the header rows: label in the first or second cell (",Type,Rigid Body,..."), then the
    # kind row (",,Rotation,...,Position,...") right above "Frame,Time (Seconds),X,Y,Z,W,..."
    def labelled(word):
        return next((r for r in rows[:12] if r and word in r[:2]), None)

    types, names = labelled("Type"), labelled("Name")
    axes_at = next((i for i, r in enumerate(rows[:12]) if r and r[0] == "Frame"), None)
    if types is None or names is None or axes_at is None or axes_at < 1:
        raise ValueError(f"{path}: no Type, Name and Frame header rows (a Motive CSV export "
                         "with its header)")
    kinds, axes = rows[axes_at - 1], rows[axes_at]
    cols = [i for i, (t, n) in enumerate(zip(types, names)) if t == "Rigid Body" and n == body]
    if not cols:
        bodies = sorted({n for t, n in zip(types, names) if t == "Rigid Body"})
        raise ValueError(f"{path}: no rigid body {body!r} (bodies: {', '.join(bodies) or 'none'})")
    pick = {}
    for i in cols:
        if i < len(kinds) and i < len(axes):
            pick.setdefault((kinds[i], axes[i]), i)
    try:
        rot = [pick[("Rotation", a)] for a in "XYZW"]
        pos = [pick[("Position", a)] for a in "XYZ"]
    except KeyError:
        raise ValueError(f"{path}: rigid body {body!r} lacks rotation X, Y, Z, W or position "
                         "X, Y, Z columns") from None
    t_col = axes.index("Time (Seconds)") if "Time (Seconds)" in axes else 1
    data, dropped = [], 0
    for r in rows[axes_at + 1:]:
        if not r:
            continue
        fields = [r[k] if k < len(r) else "" for k in (t_col, *pos, *rot)]
        if any(not f.strip() for f in fields):
            dropped += 1  # the body was not tracked in this frame
            continue
        try:
            data.append([float(f) for f in fields])
        except ValueError:
            raise ValueError(f"{path}: a field of rigid body {body!r} is not a number") from None
    if not data:
        raise ValueError(f"{path}: rigid body {body!r} was never tracked")
    a = np.array(data, float)
    p, q = a[:, 1:4] * unit, a[:, 4:8]
    if up == "Y":  # Motive's frame (x, y up, z) to z up: a turn of +90 degrees about x
        r = np.array([math.sin(math.pi / 4), 0, 0, math.cos(math.pi / 4)])
        p, q = _apply(np.concatenate([[0, 0, 0], r]), p, q)
    rec = Recording(str(path), a[:, 0], p, q)
    if dropped:
        rec.notes.append(f"{dropped} frames without rigid body {body!r} dropped")
    return rec


# ------------------------------------------------------------------------------ the import
def split(rec: Recording, split_gap: float = 1.0, dropout: float = 0.1) -> list[tuple[slice, list]]:
    """The demonstrations of a recording: sorted by time, repeated stamps dropped, cut at gaps
    over `split_gap` s or at markers; each (index slice into the cleaned arrays, notes)."""
    order = np.argsort(rec.time, kind="stable")
    t = rec.time[order]
    keep = np.concatenate([[True], np.diff(t) > 0])
    notes = []
    if not np.all(order == np.arange(len(order))):
        notes.append(f"{int(np.count_nonzero(order != np.arange(len(order))))} samples out of "
                     "order, sorted")
    if not keep.all():
        notes.append(f"{int(np.count_nonzero(~keep))} repeated stamps dropped")
    idx = order[keep]
    rec.time, rec.positions, rec.orientations = rec.time[idx], rec.positions[idx], rec.orientations[idx]
    t = rec.time
    cuts = set(np.flatnonzero(np.diff(t) > split_gap) + 1)
    cuts |= {int(np.searchsorted(t, m)) for m in rec.markers}
    bounds = [0, *sorted(c for c in cuts if 0 < c < len(t)), len(t)]
    out = []
    for a, b in zip(bounds[:-1], bounds[1:]):
        if b - a < 2:
            continue
        gaps = np.diff(t[a:b])
        local = list(notes)
        if np.any(gaps > dropout):
            local.append(f"{int(np.count_nonzero(gaps > dropout))} tracker dropouts longer than "
                         f"{dropout:g} s (the longest {gaps.max():.3f} s)")
        out.append((slice(a, b), local))
    return out


def import_demos(sources, cell, out, topic=None, frame=None, marker=None, body=None,
                 calibration=None, tool_frame: str = "tcp", split_gap: float = 1.0,
                 dropout: float = 0.1) -> Imported:
    """Reads every source (a bag directory or file, or a Motive CSV with `body`), applies the
    calibration, splits the demonstrations and writes them to bundle directory `out` as
    ``cell_<r>_<c>_<source>_<k>.csv`` with the frame line `tool_frame` (atomically)."""
    out = Path(out)
    cal = load_calibration(calibration) if calibration else None
    paths, report = [], []
    for src in sources:
        src = Path(src)
        if src.suffix.lower() == ".csv":
            if not body:
                raise ValueError(f"{src}: a Motive CSV needs --body NAME (its rigid body)")
            rec = read_motive(src, body)
        else:
            rec = read_bag(src, topic=topic, frame=frame, marker=marker)
        n = np.linalg.norm(rec.orientations, axis=1, keepdims=True)
        if not (np.all(np.isfinite(rec.positions)) and np.all(n > 0.5) and np.all(n < 1.5)):
            raise ValueError(f"{src}: poses that are not finite or not unit quaternions")
        rec.orientations = rec.orientations / n
        if cal is not None:
            rec.positions, rec.orientations = _apply(cal, rec.positions, rec.orientations)
        for k, (sl, notes) in enumerate(split(rec, split_gap, dropout)):
            name = f"cell_{cell[0]}_{cell[1]}_{src.stem}_{k:02d}"
            t = rec.time[sl] - rec.time[sl][0]
            path = out / f"{name}.csv"
            save_csv_frame(path, (t, rec.positions[sl], rec.orientations[sl]), tool_frame)
            paths.append(path)
            report.append(dict(name=name, samples=int(len(t)), duration_s=float(t[-1]),
                               notes=rec.notes + notes))
    if not paths:
        raise ValueError("no demonstration of two samples or more in the sources")
    return Imported(paths, report)
