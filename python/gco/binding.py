"""What a plan is bound to: content hashes of the scene, the URDF and the demonstrations it
was planned from, the check of a plan against them, and the plan's own content hash (what an
approval names).

Hashes are of parsed content, so that a comment or the layout of a file does not unbind a
plan while one changed number does:

- the scene: the validated worksite (every field gco.worksite parsed, numbers as float64
  bytes; not its path, so a copied scene binds the same);
- the URDF: its canonical XML (C14N 2.0, comments and insignificant whitespace dropped);
- the demonstrations: names, cells and the float64 samples of every demonstration.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any, Iterable

import numpy as np


def _number(v: Any) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))


def _feed(h, value: Any) -> None:
    """Feeds `value` to hash `h` unambiguously and alike for what a file round trip keeps:
    numbers and arrays of them as float64 (an int and its float alike, a list as an array), a
    non-finite number as null (what a JSON file holds), the rest as canonical JSON."""
    a = None
    if isinstance(value, np.ndarray) and value.dtype.kind in "iuf" or (
            isinstance(value, (list, tuple)) and all(_number(v) for v in value)):
        a = np.ascontiguousarray(value, dtype="<f8")
    if a is not None and np.all(np.isfinite(a)):
        h.update(f"a{a.shape}".encode())
        h.update(a.tobytes())
    elif isinstance(value, dict):
        h.update(b"{")
        for k in sorted(value, key=str):
            h.update(json.dumps(str(k)).encode())
            _feed(h, value[k])
        h.update(b"}")
    elif isinstance(value, (list, tuple, np.ndarray)):
        h.update(b"[")
        for v in value:
            _feed(h, v)
        h.update(b"]")
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        _feed(h, {f.name: getattr(value, f.name) for f in dataclasses.fields(value)})
    elif _number(value):
        v = float(value)
        h.update(b"f" + np.float64(v).tobytes() if np.isfinite(v) else b"null")
    elif isinstance(value, (np.bool_, Path, np.str_)):
        _feed(h, value.item() if isinstance(value, np.generic) else str(value))
    else:
        h.update(json.dumps(value).encode())


def content_sha256(value: Any) -> str:
    h = hashlib.sha256()
    _feed(h, value)
    return h.hexdigest()


def scene_sha256(worksite) -> str:
    """The hash of a validated worksite's content, without its path and its URDF's path."""
    fields = {f.name: getattr(worksite, f.name) for f in dataclasses.fields(worksite)
              if f.name not in ("path", "urdf")}
    return content_sha256(fields)


def urdf_sha256(path: str | Path) -> str:
    """The hash of a URDF's canonical XML (comments and whitespace between tags dropped)."""
    try:
        text = ET.canonicalize(from_file=str(path), with_comments=False, strip_text=True)
    except (OSError, ET.ParseError) as exc:
        raise ValueError(f"{path}: cannot read the robot description ({exc})") from None
    return hashlib.sha256(text.encode()).hexdigest()


def demonstrations_sha256(demos: dict | Iterable) -> str:
    """The hash of demonstrations by cell ({cell: [Demonstration]}) or a list of them."""
    items = sorted(demos.items()) if isinstance(demos, dict) else [((), list(demos))]
    return content_sha256([[list(cell), [[np.asarray(d.time), np.asarray(d.positions),
                                           np.asarray(d.orientations)] for d in ds]]
                           for cell, ds in items])


def bindings(worksite, demonstrations=None, demonstrations_path: str | Path = "") -> dict:
    """The ``bindings`` entry of a plan made on `worksite` from `demonstrations`."""
    out = dict(scene=dict(path=str(worksite.path), sha256=scene_sha256(worksite)),
               urdf=dict(path=str(worksite.urdf), sha256=urdf_sha256(worksite.urdf)))
    if demonstrations is not None:
        out["demonstrations"] = dict(path=str(demonstrations_path),
                                     sha256=demonstrations_sha256(demonstrations))
    return out


class BindingMismatch(ValueError):
    """A plan run on a scene or robot other than the one it was planned on."""


def check_binding(record, worksite) -> None:
    """BindingMismatch (one line) unless `worksite` and its URDF are those the plan was made on."""
    b = record.bindings
    if scene_sha256(worksite) != b["scene"]["sha256"]:
        same = Path(b["scene"]["path"]) == Path(worksite.path)
        raise BindingMismatch(
            f"the plan was made on {'another version of ' if same else ''}scene "
            f"{b['scene']['path']}, not on {worksite.path}"
            + (" (it has changed since)" if same else "") + ": re-plan it with `gco plan`, "
            "or pass --force")
    if urdf_sha256(worksite.urdf) != b["urdf"]["sha256"]:
        raise BindingMismatch(f"the robot description {worksite.urdf} is not the one the plan "
                              f"was made with ({b['urdf']['path']}): re-plan it, or pass --force")


def check_against_robot(record, robot, limits) -> None:
    """ValueError (one line) unless the plan fits `robot` (its URDF): the same joint names, every
    position within the joint limits, and timing limits no looser than the URDF's velocities
    and the declared accelerations (`limits`, gco.timing.limits_of). Not overridable."""
    names = list(robot.joint_names)
    if list(record.joint_names) != names:
        raise ValueError(f"joint_names {record.joint_names} are not the robot's {names}")
    lo, hi = np.asarray(robot.lower_limits, float), np.asarray(robot.upper_limits, float)
    tol = 1e-9
    arrays = [("joints", record.joints)]
    if record.trajectory is not None:
        arrays.append(("trajectory.positions", record.trajectory.positions))
    for what, q in arrays:
        out = (q < lo - tol) | (q > hi + tol)
        if out.any():
            k, j = np.argwhere(out)[0]
            raise ValueError(f"{what}[{k}]: {names[j]} at {q[k, j]:.6g} rad is outside its "
                             f"limits [{lo[j]:.6g}, {hi[j]:.6g}]")
    tr = record.trajectory
    if tr is None:
        return
    for what, got, urdf in (("velocity", tr.limits.velocity, limits.velocity),
                            ("acceleration", tr.limits.acceleration, limits.acceleration)):
        loose = np.asarray(got) > np.asarray(urdf) * (1 + 1e-12)
        if loose.any():
            j = int(np.argmax(loose))
            raise ValueError(f"trajectory.limits.{what} of {names[j]} is {got[j]:.6g}, looser "
                             f"than the robot's {urdf[j]:.6g} ({limits.source})")

