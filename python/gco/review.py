"""The supervisor's view of a plan: what a person sees before deciding that a robot may move.

:func:`review_model` computes, once, everything the page shows: the scene's boxes, the robot's
link shapes and their poses along the timed trajectory (the core's forward kinematics), the tile
(at the feed, carried, or seated), the phases named from the trajectory's parts and the tile's
geometry (:func:`phases`), and the closest approach along the path (:func:`closest_approach`, the
core's FCL distance queries). :mod:`gco.reviewpage` turns the model into one self-contained HTML
page; :func:`serve` serves it with Approve and Reject, whose decision is written into the plan
file by :func:`decide` (gco.planfile.approve, the one writer of approvals) together with the
static page beside it (:func:`write_static_html`), the record of what was decided.

A room (``gco review ROOM_DIR``) is meant to come in as one more function taking that directory
and returning the room's map (cells by status and order, each linking to its plan's page) and,
per cell, a model of the same kind. It is not here yet: ``gco room`` (gco.roomrun) and its
``room.json`` were being written at the same time, and a cell's model needs that cell's
worksite (the room's scene at its station, with the tiles installed before it) rebuilt from
the room file, which room.json does not record as such yet.
"""

from __future__ import annotations

import json
import math
import threading
from dataclasses import dataclass
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

import numpy as np

from ._pose import quat_rotate
from .worksite import SLAB, Worksite, is_grid

#: animation frames a page carries: FRAME_RATE a second of the plan, at most MAX_FRAMES (a
#: longer trajectory is subsampled, the ends of its parts and the closest approach kept)
FRAME_RATE = 40.0
MAX_FRAMES = 2400
#: tilt (deg) of the tile below which it counts as level
LEVEL_DEG = 3.0
#: phases whose contacts are the job (the tile on the feed's rails, on its seat): their
#: touches are drawn grey, not taken for the "closest approach" (a penetration still is)
CONTACT_PHASES = ("lift off the feed", "seat")
#: names of the cycle's parts (gco.cycle.PARTS) on the page; "skill" is split by geometry
PART_PHASES = {"approach": "to the feed", "grip": "grip", "lift": "lift off the feed",
               "transfer_in": "transfer to the grid", "release": "release",
               "retract": "retract", "transfer_out": "back to the feed"}
#: the skill's phases, in the order an installer does them
SKILL_PHASES = ("approach", "tilt", "pass the grid", "level", "seat")


@dataclass(frozen=True)
class Phase:
    """One named stretch of the trajectory: [start, end] s from its start."""

    name: str
    start: float
    end: float


def plan_samples(record) -> tuple[np.ndarray, np.ndarray, list[dict]]:
    """(time (N,), joints (N, dof), parts [{name, first, last}]) of a plan record: its timed
    trajectory, or for a plan without one (not collision free) its joint path at one waypoint
    a tenth of a second."""
    tr = record.trajectory
    if tr is not None:
        return np.asarray(tr.time, float), np.asarray(tr.positions, float), tr.part_list
    q = np.asarray(record.joints, float)
    return np.arange(len(q)) * 0.1, q, [dict(name="skill", first=0, last=len(q) - 1)]


def _tilt_deg(tile_poses: np.ndarray) -> np.ndarray:
    """Angle (deg) between each tile's normal and the world's z."""
    up = np.array([quat_rotate(p[3:], [0.0, 0.0, 1.0]) for p in tile_poses])
    return np.degrees(np.arccos(np.clip(np.abs(up[:, 2]), -1.0, 1.0)))


def _corner_z(ws: Worksite, tile_poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lowest and highest z of the tile's corners at each pose."""
    h = np.asarray(ws.tile_size, float) / 2
    corners = np.array([[sx * h[0], sy * h[1], sz * h[2]]
                        for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    z = np.array([[p[2] + quat_rotate(p[3:], c)[2] for c in corners] for p in tile_poses])
    return z.min(axis=1), z.max(axis=1)


def skill_phase_labels(ws: Worksite, tile_poses: np.ndarray) -> list[str]:
    """The skill's phase at each tile pose, from its geometry: below the grid level it is
    "approach", tilted it is "tilt"; straddling the grid's plane "pass the grid"; wholly above
    and still tilted "level"; level above the grid, lowering onto the flanges, "seat". Phases
    only move forward (a tile that dips back is still passing)."""
    tilt = _tilt_deg(tile_poses)
    lo, hi = _corner_z(ws, tile_poses)
    plane = ws.plane_height
    labels, k = [], 0
    for i in range(len(tile_poses)):
        if hi[i] <= plane:
            want = 1 if tilt[i] > LEVEL_DEG else 0
        elif lo[i] < plane + ws.flange_thickness * 0.5:
            want = 2
        else:
            want = 3 if tilt[i] > LEVEL_DEG else 4
        k = max(k, want)
        labels.append(SKILL_PHASES[k])
    return labels


def phase_labels(ws: Worksite, parts: list[dict], tile_poses: np.ndarray) -> list[str]:
    """The phase name of every sample: the cycle's parts by name, the skill by its geometry."""
    labels = [""] * len(tile_poses)
    for part in parts:
        a, b = int(part["first"]), int(part["last"])
        if part["name"] == "skill":
            labels[a:b + 1] = skill_phase_labels(ws, tile_poses[a:b + 1])
        else:
            labels[a:b + 1] = [PART_PHASES.get(part["name"], part["name"])] * (b - a + 1)
    for i in range(1, len(labels)):  # samples between parts (none in gco's files) carry on
        labels[i] = labels[i] or labels[i - 1]
    return labels


def _stops(parts: list[dict]) -> list[tuple[str, int, int]]:
    """The cycle's stops between two parts (gco.cycle.STOPS: the grip after the approach, the
    release after the skill) as (name, last sample before, first sample after)."""
    from .cycle import PARTS, STOPS

    out = []
    for a, b in zip(parts, parts[1:]):
        if a["name"] in PARTS and b["name"] in PARTS:
            i = PARTS.index(a["name"])
            if PARTS.index(b["name"]) == i + 2 and PARTS[i + 1] in STOPS:
                out.append((PARTS[i + 1], int(a["last"]), int(b["first"])))
    return out


def phases(times: np.ndarray, labels: list[str], parts: list[dict] | None = None) -> list[Phase]:
    """Runs of equal labels as Phases (start and end times), with the cycle's stops (the grip,
    the release: the joints hold still between two samples) in between."""
    out: list[Phase] = []
    start = 0
    for i in range(1, len(labels) + 1):
        if i == len(labels) or labels[i] != labels[start]:
            out.append(Phase(labels[start], float(times[start]), float(times[i - 1])))
            start = i
    for name, a, b in _stops(list(parts or [])):
        out.append(Phase(PART_PHASES.get(name, name), float(times[a]), float(times[b])))
    return sorted(out, key=lambda p: (p.start, p.end))


def tile_poses(ws: Worksite, parts: list[dict], tool_poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The tile's world pose at each sample and whether the tool holds it: until the grip it
    lies on the feed where the grip takes it, after the release it stays where it was let go."""
    n = len(tool_poses)
    held: np.ndarray = np.ones(n, bool)
    carried = np.array([ws.tile_pose_for_tool(p) for p in tool_poses])
    out = carried.copy()
    for name, a, b in _stops(parts):
        if name == "grip":
            out[:b], held[:b] = carried[a], False
        elif name == "release":
            out[b:], held[b:] = carried[a], False
    return out, held


def closest_approach(ws: Worksite, robot, q: np.ndarray, held: np.ndarray, labels: list[str],
                     times: np.ndarray) -> dict:
    """Signed distance (m) at each sample between the robot's links (and the tile while held)
    and the scene's obstacles (FCL, gco.Scene.distance_configuration), and the closest approach
    outside the phases whose contacts are the job (:data:`CONTACT_PHASES`; there a sample
    counts only if it penetrates deeper than the contact tolerance, a real collision): its
    distance, time, phase, sample, what comes close (the tile or the arm) and to which
    obstacle."""
    scenes = {True: ws.fcl_scene(robot, carry_tile=True), False: ws.fcl_scene(robot, carry_tile=False)}
    d = np.array([scenes[bool(h)].distance_configuration(qi) for qi, h in zip(q, held)])
    # a touch is the job there; a penetration past FCL's contact tolerance is not
    deep = d < -scenes[True].contact_tolerance
    counted = np.array([lab not in CONTACT_PHASES for lab in labels]) | deep
    out = dict(distance=d, counted=counted)
    if not counted.any() or not np.isfinite(d[counted]).any():
        return out
    i = int(np.flatnonzero(counted)[np.argmin(d[counted])])
    out.update(index=i, min=float(d[i]), time=float(times[i]), phase=labels[i],
               **_closest_pair(ws, robot, q[i], bool(held[i]), float(d[i])))
    return out


def _closest_pair(ws: Worksite, robot, q: np.ndarray, held: bool, dmin: float) -> dict:
    """Which body (the tile or the arm) and which obstacle are dmin apart at q: each obstacle
    asked on its own (one FCL scene per box, only for this one sample)."""
    from . import _core

    tool = np.asarray(robot.forward_kinematics(q), float)
    best = (math.inf, "", "")
    for name, size, p in ws.boxes():
        box = _core.OrientedBox(name, np.asarray(size, float), np.asarray(p, float))
        arm = _core.Scene()
        arm.add_obstacle(box)
        arm.set_robot(robot)
        da = arm.distance_configuration(q)
        dt = math.inf
        if held:
            tile = _core.Scene()
            tile.add_obstacle(box)
            tile.set_carried(_core.OrientedBox("tile", np.asarray(ws.tile_size, float),
                                               ws.tile_in_tool))
            dt = tile.distance(tool)
        d, body = (dt, "the tile") if dt <= da else (da, "the arm")
        if d < best[0]:
            best = (d, body, name)
    return dict(body=best[1], obstacle=best[2])


def _keep(n: int, parts: list[dict], most: int) -> np.ndarray:
    """At most `most` sample indices of n, evenly spread, every part's first and last kept."""
    if n <= most:
        return np.arange(n)
    ends = {int(p[k]) for p in parts for k in ("first", "last")}
    even = np.linspace(0, n - 1, max(2, most - len(ends))).round().astype(int)
    return np.unique(np.concatenate([even, sorted(ends)]))


def frames_for(duration: float, most: int = MAX_FRAMES) -> int:
    """How many frames a plan of `duration` s is shown with."""
    return int(min(most, max(2, math.ceil(duration * FRAME_RATE))))


def _kept_parts(parts: list[dict], keep: np.ndarray) -> list[dict]:
    """Parts with their sample indices into the kept samples (keep holds every part's ends)."""
    at = {int(k): i for i, k in enumerate(keep)}
    return [dict(p, first=at[int(p["first"])], last=at[int(p["last"])]) for p in parts]


def review_model(record, worksite: Worksite, robot=None, max_frames: int = MAX_FRAMES) -> dict:
    """Everything the page shows, as plain data (numpy arrays for the per-frame poses).

    Keys: ``boxes`` [(name, kind, size, pose)], ``shapes`` (the robot's collision shapes,
    gco.Robot.collision_shapes), ``links`` (their link names, the order of ``link_poses``),
    ``times`` (F,), ``link_poses`` (F, L, 7), ``tile_poses`` (F, 7), ``tool_path`` (F, 3),
    ``phase`` (F names), ``phases`` [Phase], ``distance`` (F,) and ``closest`` (dict, see
    :func:`closest_approach`), ``target`` (the cell, its centre, opening and seated tile pose),
    ``tile_size``, ``grid`` (rows, cols, origin, module, plane height) and ``plan`` (summary)."""
    from .planfile import approval_state, plan_sha256

    robot = robot or worksite.robot()
    times, q, parts = plan_samples(record)
    if len(q) < 1:
        raise ValueError("review: the plan has no waypoints")
    tool = np.asarray(robot.forward_kinematics(q), float).reshape(-1, 7)
    tiles, held = tile_poses(worksite, parts, tool)
    labels = phase_labels(worksite, parts, tiles)
    near = closest_approach(worksite, robot, q, held, labels, times)
    keep = _keep(len(times), parts, frames_for(float(times[-1]), max_frames))
    if "index" in near:  # the closest sample is shown, whatever the subsampling
        keep = np.union1d(keep, [near["index"]])
        near["index"] = int(np.searchsorted(keep, near["index"]))
    near["distance"], near["counted"] = near["distance"][keep], near["counted"][keep]
    links = list(robot.collision_links())
    link_poses = np.array([np.asarray(robot.link_poses(q[i]), float) for i in keep])
    cell = tuple(int(c) for c in record.cell)
    seat, _ = worksite.cell_target(*cell)
    boxes = []
    for name, size, p in worksite.boxes():
        kind = ("grid" if is_grid(name) else "slab" if name == SLAB
                else "feed" if name.startswith("feed_") else "obstacle")
        boxes.append((name, kind, np.asarray(size, float), np.asarray(p, float)))
    if worksite.platform_size is not None:
        ps, bp = np.asarray(worksite.platform_size, float), worksite.base_pose
        boxes.append(("platform", "platform", ps,
                      np.array([bp[0], bp[1], bp[2] - ps[2] / 2, 0, 0, 0, 1.0])))
    kept_labels = [labels[i] for i in keep]
    approval = record.approval or {}
    summary = dict(cell=list(cell), method=record.method, status=record.status,
                   waypoints=int(len(record.joints)), duration=float(times[-1]),
                   scene=str(record.scene), sha256=plan_sha256(record),
                   approval=approval_state(record), decision=dict(approval))
    return dict(
        boxes=boxes, shapes=list(robot.collision_shapes()), links=links,
        times=times[keep], link_poses=link_poses, tile_poses=tiles[keep],
        tool_path=tool[keep, :3], phase=kept_labels, phases=phases(times[keep], kept_labels, _kept_parts(parts, keep)),
        distance=near.pop("distance"), counted=near.pop("counted"), closest=near,
        target=dict(cell=list(cell), centre=worksite.cell_center(*cell).tolist(),
                    opening=np.asarray(worksite.opening, float).tolist(), seat=seat.tolist()),
        tile_size=np.asarray(worksite.tile_size, float).tolist(),
        grid=dict(rows=worksite.rows, cols=worksite.cols, origin=worksite.origin.tolist(),
                  module=np.asarray(worksite.module, float).tolist(),
                  plane=float(worksite.plane_height), tee=float(worksite.tee_width)),
        base=np.asarray(worksite.base_pose, float).tolist(), plan=summary)


# ------------------------------------------------------------------------------- deciding
def static_html_path(plan_path: str | Path) -> Path:
    """Where the static page of a plan file is written: beside it, ``<stem>.review.html``."""
    p = Path(plan_path)
    return p.with_name(p.stem + ".review.html")


def write_static_html(plan_path: str | Path, record=None, worksite: Worksite | None = None,
                      model: dict | None = None) -> Path:
    """Writes the self-contained static page of the plan file at `plan_path` beside it
    (:func:`static_html_path`, atomically) and returns its path."""
    from .atomic import write_text
    from .planfile import load_plan
    from .reviewpage import page_html
    from .worksite import load_worksite

    if model is None:
        record = record or load_plan(plan_path)
        worksite = worksite or load_worksite(record.bindings["scene"]["path"])
        model = review_model(record, worksite)
    out = static_html_path(plan_path)
    write_text(out, page_html(model, live=False))
    return out


def record_page(plan_path: str | Path, record, worksite: Worksite) -> Path | None:
    """The static page after a decision on the plan file at `plan_path` was written: for an
    approved plan it is written (the record of what was approved); for any other, a page
    already beside it is rewritten so that it no longer shows an approval. Returns the page
    written, or None."""
    from .planfile import approval_state

    page = static_html_path(plan_path)
    if approval_state(record) == "approved" or page.exists():
        return write_static_html(plan_path, record, worksite)
    return None


def decide(plan_path: str | Path, decision: str, note: str = "", worksite=None) -> dict:
    """Writes a person's `decision` (approved or rejected) and `note` into the plan file at
    `plan_path` with its content hash and the time (gco.planfile.approve, the file replaced
    atomically), then the static page beside it (:func:`record_page`). Returns the approval
    and the page's path (or None)."""
    from .planfile import approve, load_plan, save_plan
    from .worksite import load_worksite

    note = " ".join(str(note).split())[:500]  # one printable line, as the schema wants
    record = load_plan(plan_path)
    approve(record, decision, note)
    save_plan(plan_path, record)
    worksite = worksite or load_worksite(record.bindings["scene"]["path"])
    page = record_page(plan_path, record, worksite)
    return dict(approval=record.approval, page=None if page is None else str(page))


# ------------------------------------------------------------------------------- serving
class ReviewServer:
    """The local review page of one plan file: GET / (the page), GET /state (the plan's
    approval now), POST /decision ({decision, note}: :func:`decide`). Nothing else is served,
    and the page loads nothing from anywhere."""

    def __init__(self, plan_path: str | Path, worksite: Worksite | None = None,
                 host: str = "127.0.0.1", port: int = 8080):
        from .planfile import load_plan
        from .reviewpage import page_html
        from .worksite import load_worksite

        self.plan_path = Path(plan_path)
        record = load_plan(self.plan_path)
        self.worksite = worksite or load_worksite(record.bindings["scene"]["path"])
        self.model = review_model(record, self.worksite)
        self.page = page_html(self.model, live=True).encode()
        self.lock = threading.Lock()
        self.httpd = ThreadingHTTPServer((host, port), self._handler())
        self.thread: threading.Thread | None = None

    @property
    def url(self) -> str:
        host, port = self.httpd.server_address[:2]
        return f"http://{host!s}:{port}/"

    def state(self) -> dict:
        from .planfile import approval_state, load_plan

        rec = load_plan(self.plan_path)
        return dict(approval=approval_state(rec), decision=rec.approval or {})

    def _handler(self):
        server = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args):  # the terminal shows the URL and decisions only
                pass

            def _send(self, code: int, body: bytes, kind: str) -> None:
                self.send_response(code)
                self.send_header("Content-Type", kind)
                self.send_header("Content-Length", str(len(body)))
                self.send_header("Cache-Control", "no-store")
                self.end_headers()
                self.wfile.write(body)

            def _json(self, code: int, value: dict) -> None:
                from .atomic import json_text

                self._send(code, json_text(value).encode(), "application/json")

            def do_GET(self):
                if self.path in ("/", "/index.html"):
                    self._send(200, server.page, "text/html; charset=utf-8")
                elif self.path == "/state":
                    self._json(200, server.state())
                else:
                    self._send(404, b"not found", "text/plain")

            def do_POST(self):
                if self.path != "/decision":
                    return self._send(404, b"not found", "text/plain")
                # only this page decides: a JSON body (a page elsewhere cannot send one to us
                # without a CORS preflight, which is never answered) from our own origin
                origin = self.headers.get("Origin")
                if (self.headers.get("Content-Type", "").split(";")[0].strip() != "application/json"
                        or (origin is not None and origin != f"http://{self.headers.get('Host')}")):
                    return self._json(403, dict(error="decisions come from the review page only"))
                try:
                    n = int(self.headers.get("Content-Length", "0"))
                    if not 0 <= n <= 65536:
                        raise ValueError("request too large")
                    body = json.loads(self.rfile.read(n) or b"{}")
                    if not isinstance(body, dict):
                        raise ValueError("a decision is a JSON object")
                    with server.lock:
                        done = decide(server.plan_path, str(body.get("decision", "")),
                                      str(body.get("note", "")), server.worksite)
                except (ValueError, json.JSONDecodeError) as exc:
                    return self._json(400, dict(error=" ".join(str(exc).split())))
                print(f"gco review: {done['approval']['decision']} {server.plan_path} "
                      f"(plan sha256 {done['approval']['plan_sha256'][:12]})"
                      + (f"; wrote {done['page']}" if done["page"] else ""), flush=True)
                self._json(200, dict(server.state(), page=done["page"]))

        return Handler

    def start(self) -> "ReviewServer":
        """Serves in a background thread (tests, the bench); :meth:`close` stops it."""
        self.thread = threading.Thread(target=self.httpd.serve_forever, daemon=True)
        self.thread.start()
        return self

    def serve_forever(self) -> None:
        try:
            self.httpd.serve_forever()
        except KeyboardInterrupt:
            pass
        finally:
            self.httpd.server_close()

    def close(self) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()


def serve(target: str | Path, scene=None, host: str = "127.0.0.1", port: int = 8080,
          open_browser: bool = True) -> int:
    """``gco review``: serves the review page of the plan file `target` on host:port, prints
    its URL (and opens it in a browser when asked and one is there) until interrupted."""
    from .worksite import load_worksite

    target = Path(target)
    if target.is_dir():
        raise ValueError(f"{target} is a directory: a room's review needs the room.json that "
                         "`gco room` writes, which this version does not have yet; review one "
                         "of its plan files")
    try:
        server = ReviewServer(target, None if scene is None else load_worksite(scene), host, port)
    except OSError as exc:
        raise ValueError(f"cannot serve on {host}:{port} ({exc.strerror or exc}): pass another "
                         "--port (0 picks a free one)") from None
    print(f"reviewing {target}: open {server.url} (Ctrl-C to stop)", flush=True)
    if open_browser:
        import webbrowser

        webbrowser.open(server.url)
    server.serve_forever()
    return 0
