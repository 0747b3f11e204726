"""The review page: one self-contained HTML text from a review model (gco.review.review_model).

The 3D view is meshcat's viewer (three.js, orbit controls, lights), the script that
meshcat-python ships in its wheel, inlined into the page; the scene's objects are meshcat
commands (msgpack, as meshcat's own ``static_html`` embeds them). The animation, the scrubber,
the phase, the closest approach and the decision buttons are this page's own few lines of
script: the frames are the link and tile poses the core computed, played back, never
recomputed. Nothing is fetched: the page opens from ``file://`` with no network.
"""

from __future__ import annotations

import base64
import html
import json
from functools import lru_cache
from pathlib import Path

import numpy as np

from ._pose import quat_rotate

#: the page's colours (hex RGB): the tile's is what the browser tests look for
COLOURS = dict(tile=0xF5D90A, target=0x22AA44, robot=0x6D7A8C, grid=0xF2F2F2, slab=0x9A9A9A,
               obstacle=0x4F7FB0, feed=0x8C6D4F, platform=0x55555F)


def closest_text(model: dict) -> str:
    """One line for a person: what comes closest to what, how close and when."""
    c = model["closest"]
    if "min" not in c:
        return "closest approach: nothing near the path"
    d = c["min"]
    how = f"{d * 1000:.0f} mm" if d >= 0 else f"COLLIDES, {-d * 1000:.0f} mm deep"
    return (f"closest approach: {c['body']} to {c['obstacle'].replace('_', ' ')}, {how}, at {c['time']:.1f} s "
            f"({c['phase']})")

#: colours along the path by clearance (m): red at or under the first, blue from the last
CLEARANCE_STOPS = ((0.0, (0.85, 0.1, 0.1)), (0.02, (0.95, 0.45, 0.1)), (0.05, (0.95, 0.8, 0.2)),
                   (0.15, (0.3, 0.7, 0.9)), (0.5, (0.2, 0.35, 0.85)))
CONTACT_COLOUR = (0.6, 0.6, 0.6)


def _meshcat():
    """The meshcat package. Its __init__ imports its zmq server too, whose pyzmq import warns
    of a deprecation that is meshcat's, not ours: held back here, the page uses no server."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        import meshcat
        import meshcat.commands  # noqa: F401
        import meshcat.geometry  # noqa: F401
    return meshcat


@lru_cache(maxsize=1)
def viewer_script() -> str:
    """meshcat's built viewer (main.min.js) from the installed package."""
    meshcat = _meshcat()
    path = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
    if not path.is_file():
        raise RuntimeError(f"meshcat's viewer script is missing ({path}): reinstall meshcat")
    return path.read_text(encoding="utf-8")


def _matrix(pose7) -> np.ndarray:
    """4x4 of a pose (x, y, z, qx, qy, qz, qw): the rotated axes are its columns."""
    p = np.asarray(pose7, float)
    m = np.eye(4)
    m[:3, :3] = np.column_stack([quat_rotate(p[3:], e) for e in np.eye(3)])
    m[:3, 3] = p[:3]
    return m


_CUBE_FACES = np.array([  # the unit cube's faces: (axis, sign), four corners each
    [(a, sign, u, v) for u, v in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    for a in range(3) for sign in (-1, 1)], float)


def boxes_mesh(boxes) -> tuple[np.ndarray, np.ndarray]:
    """One triangle mesh (vertices (V, 3), faces (F, 3)) of many (size, pose) boxes: four
    vertices a face, so each face keeps its own normal. One mesh a kind of body, not one object
    a box, so that the page builds and draws its scene in a few calls."""
    verts: list[np.ndarray] = []
    faces: list[tuple[int, int, int]] = []
    for size, p in boxes:
        h = np.asarray(size, float) / 2
        m = _matrix(p)
        for face in _CUBE_FACES:
            a, sign = int(face[0, 0]), face[0, 1]
            b, c = [k for k in range(3) if k != a]
            if sign < 0:  # counter-clockwise seen from outside
                b, c = c, b
            base = len(verts)
            for _, _, u, v in face:
                x = np.zeros(3)
                x[a], x[b], x[c] = sign * h[a], u * h[b], v * h[c]
                verts.append(m[:3, :3] @ x + m[:3, 3])
            faces += [(base, base + 1, base + 2), (base, base + 2, base + 3)]
    return np.array(verts, float).reshape(-1, 3), np.array(faces, int).reshape(-1, 3)


def clearance_colours(distance: np.ndarray, counted: np.ndarray) -> np.ndarray:
    """(N, 3) RGB in [0, 1] along the path: interpolated between CLEARANCE_STOPS, grey where
    the contact is the job (not counted)."""
    d = np.nan_to_num(np.asarray(distance, float), posinf=1e3)
    xs = [s[0] for s in CLEARANCE_STOPS]
    rgb = np.stack([np.interp(d, xs, [s[1][k] for s in CLEARANCE_STOPS]) for k in range(3)], 1)
    rgb[~np.asarray(counted, bool)] = CONTACT_COLOUR
    return rgb


def scene_commands(model: dict) -> list[bytes]:
    """The static scene and the robot's shapes as meshcat commands (msgpack bytes)."""
    _meshcat()
    import meshcat.geometry as g
    import umsgpack
    from meshcat.commands import SetObject, SetProperty, SetTransform
    from meshcat.path import Path as MPath

    root = MPath(("meshcat",))
    cmds = []

    def put(path: str, geometry, colour: int, matrix=None, obj=None):
        p = root.append(path)
        o = obj or g.Mesh(geometry, g.MeshLambertMaterial(color=colour))
        cmds.append(SetObject(o, path=p))
        if matrix is not None:
            cmds.append(SetTransform(matrix, p))

    kinds: dict[str, list] = {}
    for name, kind, size, p in model["boxes"]:
        kinds.setdefault(kind, []).append((size, p))
    for kind, boxes in kinds.items():
        v, f = boxes_mesh(boxes)
        put(f"scene/{kind}", g.TriangularMeshGeometry(v, f), COLOURS[kind])
    # the target cell: a green frame under the flanges around its opening (it hides nothing)
    t = model["target"]
    cx, cy, _ = t["centre"]
    ox, oy = t["opening"]
    z = model["grid"]["plane"] - 0.004
    w = 0.03
    for k, (sx, sy, dx, dy) in enumerate(((ox + 2 * w, w, 0, (oy + w) / 2),
                                          (ox + 2 * w, w, 0, -(oy + w) / 2),
                                          (w, oy, (ox + w) / 2, 0), (w, oy, -(ox + w) / 2, 0))):
        put(f"target/edge_{k}", g.Box([sx, sy, 0.006]), COLOURS["target"],
            _matrix([cx + dx, cy + dy, z, 0, 0, 0, 1]))
    # the robot's link shapes, each at its origin in its link's frame (the frames animate)
    turn = np.array([[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1.0]])  # y to z
    for k, s in enumerate(model["shapes"]):
        size = np.asarray(s["size"], float)
        m = _matrix(s["origin"])
        if s["kind"] == "box":
            geom = g.Box(size)
        elif s["kind"] == "cylinder":
            geom, m = g.Cylinder(float(size[1]), float(size[0])), m @ turn
        else:
            geom = g.Sphere(float(size[0]))
        put(f"robot/{s['link']}/shape_{k}", geom, COLOURS["robot"], m)
    put("tile", g.Box(model["tile_size"]), COLOURS["tile"])
    # the path of the tool, coloured by clearance
    xyz = np.asarray(model["tool_path"], np.float32).T
    rgb: np.ndarray = clearance_colours(model["distance"], model["counted"]).astype(np.float32).T
    put("path", None, 0, obj=g.Line(g.PointsGeometry(xyz, rgb),
                                    g.LineBasicMaterial(vertexColors=True, linewidth=2)))
    c = model["closest"]
    if "index" in c:
        put("closest", g.Sphere(0.025), 0xD01010,
            _matrix(list(model["tool_path"][c["index"]]) + [0, 0, 0, 1]))
    # meshcat's axes and floor grid say nothing here, and with no GPU every program compiled
    # and every pixel blended is CPU time before the page is ready: all bodies are opaque
    cmds.append(SetProperty("visible", False, MPath(("Axes",))))
    cmds.append(SetProperty("visible", False, MPath(("Grid",))))
    return [umsgpack.packb(cmd.lower()) for cmd in cmds]


def _b64(a: np.ndarray) -> str:
    return base64.b64encode(np.ascontiguousarray(a, np.float32).tobytes()).decode()


def map_svg(model: dict, width: int = 220) -> str:
    """A top-down map of the grid: every cell numbered "row,col", the target filled, the
    robot's base a dot (x to the right, y up, as seen from above)."""
    gr = model["grid"]
    rows, cols = gr["rows"], gr["cols"]
    mx, my = gr["module"]
    ox, oy = gr["origin"]
    bx, by = model["base"][:2]
    x0, x1 = min(ox, bx - 0.5), max(ox + cols * mx, bx + 0.5)
    y0, y1 = min(oy, by - 0.5), max(oy + rows * my, by + 0.5)
    s = width / (x1 - x0)
    h = (y1 - y0) * s

    def X(x):
        return (x - x0) * s

    def Y(y):
        return h - (y - y0) * s

    tr, tc = model["target"]["cell"]
    out = [f'<svg id="map" xmlns="http://www.w3.org/2000/svg" width="{width}" '
           f'height="{h:.0f}" viewBox="0 0 {width} {h:.0f}">']
    for r in range(rows):
        for c in range(cols):
            target = (r, c) == (tr, tc)
            x, y = X(ox + c * mx), Y(oy + (r + 1) * my)
            out.append(f'<rect x="{x:.1f}" y="{y:.1f}" width="{mx * s:.1f}" '
                       f'height="{my * s:.1f}" fill="{"#22aa44" if target else "#f4f4f4"}" '
                       'stroke="#888" stroke-width="1"/>')
            out.append(f'<text x="{x + mx * s / 2:.1f}" y="{y + my * s / 2 + 4:.1f}" '
                       f'font-size="{min(11, mx * s / 3.2):.0f}" text-anchor="middle" '
                       f'fill="{"#fff" if target else "#333"}">{r},{c}</text>')
    out.append(f'<circle cx="{X(bx):.1f}" cy="{Y(by):.1f}" r="6" fill="#{COLOURS["robot"]:06x}" '
               'stroke="#fff" stroke-width="1.5"/>')
    out.append("</svg>")
    return "".join(out)


def page_data(model: dict) -> dict:
    """What the page's script reads: frames (base64 float32), phases, the camera's aim."""
    t = model["target"]
    c = model["closest"]
    return dict(
        commands=[base64.b64encode(b).decode() for b in scene_commands(model)],
        links=model["links"], times=_b64(model["times"]), frames=len(model["times"]),
        link_poses=_b64(model["link_poses"]), tile_poses=_b64(model["tile_poses"]),
        phases=[dict(name=p.name, start=p.start, end=p.end) for p in model["phases"]],
        duration=float(model["times"][-1]),
        aim=[t["centre"][0], t["centre"][1], t["centre"][2] - 0.25],
        seat=t["seat"], closest=dict(time=c.get("time")))


def _decision_text(plan: dict) -> str:
    d = plan.get("decision") or {}
    state = plan.get("approval", "none")
    if state == "none":
        return "not decided yet"
    words = {"approved": "APPROVED", "rejected": "REJECTED",
             "changed": "approved, but the plan changed since: NOT approved"}[state]
    note = f' &mdash; "{html.escape(d.get("note", ""))}"' if d.get("note") else ""
    return f"{words} at {html.escape(d.get('time', ''))}{note}"


def page_html(model: dict, live: bool) -> str:
    """The page. `live`: with the Approve / Reject buttons (served by gco.review.serve);
    otherwise the static record of the plan and its decision."""
    plan = model["plan"]
    data = json.dumps(page_data(model), separators=(",", ":")).replace("</", "<\\/")
    cell = plan["cell"]
    title = f"gco review: tile into cell {cell[0]},{cell[1]}"
    buttons = ("""
<div id="decide">
  <input id="note" type="text" maxlength="500" placeholder="note (optional)">
  <button id="approve" class="big ok">Approve</button>
  <button id="reject" class="big no">Reject</button>
  <div id="result"></div>
</div>""" if live else "")
    esc = html.escape
    legend = "".join(
        f'<span class="sw" style="background:rgb({int(r * 255)},{int(g * 255)},{int(b * 255)})">'
        f'</span>{label} ' for label, (r, g, b) in
        (("&le; 0", CLEARANCE_STOPS[0][1]), ("2 cm", CLEARANCE_STOPS[1][1]),
         ("5 cm", CLEARANCE_STOPS[2][1]), ("15 cm", CLEARANCE_STOPS[3][1]),
         ("&ge; 50 cm", CLEARANCE_STOPS[4][1]), ("contact by design", CONTACT_COLOUR)))
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{esc(title)}</title>
<style>
html, body {{ margin: 0; height: 100%; overflow: hidden; font: 15px/1.35 sans-serif; }}
#meshcat-pane {{ position: absolute; inset: 0; }}
#info {{ position: absolute; left: 8px; top: 8px; max-width: 270px; max-height: calc(100% - 80px);
  overflow-y: auto; background: rgba(255,255,255,.92);
  padding: 8px 10px; border-radius: 6px; box-shadow: 0 1px 4px rgba(0,0,0,.3); }}
#info h1 {{ font-size: 17px; margin: 0 0 4px; }}
#bar {{ position: absolute; left: 0; right: 0; bottom: 0; background: rgba(255,255,255,.94);
  padding: 8px 12px; display: flex; gap: 10px; align-items: center; flex-wrap: wrap; }}
#phase {{ font-size: 20px; font-weight: bold; min-width: 170px; }}
#scrub {{ flex: 1; min-width: 200px; height: 28px; }}
.big {{ font-size: 18px; padding: 8px 18px; border-radius: 6px; border: 1px solid #444; }}
.ok {{ background: #2a9d4a; color: #fff; }} .no {{ background: #c0392b; color: #fff; }}
#decide {{ margin-top: 8px; }} #note {{ width: 95%; font-size: 15px; margin-bottom: 6px; }}
.sw {{ display: inline-block; width: 12px; height: 12px; margin: 0 3px 0 6px; vertical-align: middle; }}
.small {{ font-size: 12px; color: #444; overflow-wrap: anywhere; }}
#closest {{ color: #a01010; }}
</style></head>
<body data-ready="0">
<div id="meshcat-pane"></div>
<div id="info">
  <h1>{esc(title)}</h1>
  <div>{esc(plan["method"])} plan, {plan["waypoints"]} waypoints, {plan["duration"]:.1f} s,
  status {esc(plan["status"])}</div>
  <div id="closest">{esc(closest_text(model))}
  {'<button id="goclosest">show it</button>' if "time" in model["closest"] else ""}</div>
  <div>decision: <b id="decision">{_decision_text(plan)}</b></div>
  <div class="small"><span class="sw" style="background:#{COLOURS["tile"]:06x}"></span>tile
  <span class="sw" style="background:#{COLOURS["target"]:06x}"></span>target cell
  <span class="sw" style="background:#{COLOURS["robot"]:06x}"></span>robot</div>
  <div class="small">path clearance: {legend}</div>
  {map_svg(model)}
  <div class="small">plan sha256 {esc(plan["sha256"])}<br>scene {esc(plan["scene"])}</div>
  {buttons}
</div>
<div id="bar">
  <button id="play" class="big">Play</button>
  <input id="scrub" type="range" min="0" max="{model["times"][-1]:.3f}" step="0.01" value="0">
  <span id="clock">0.0 s</span>
  <span id="phase"></span>
</div>
<script id="data" type="application/json">{data}</script>
<script>{viewer_script()}</script>
<script>
"use strict";
// the data as JSON text, not a script literal: JSON.parse reads a megabyte many times faster
const D = JSON.parse(document.getElementById("data").textContent);
const LIVE = {str(bool(live)).lower()};
{_SCRIPT}
</script>
</body></html>
"""


_SCRIPT = r"""
const T0 = performance.now();
const THREE = MeshCat.THREE;
function f32(b64) {
  const s = atob(b64), u = new Uint8Array(s.length);
  for (let i = 0; i < s.length; i++) u[i] = s.charCodeAt(i);
  return new Float32Array(u.buffer);
}
const viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
const T1 = performance.now();  // the viewer made: WebGL's context (SwiftShader: most of it)
for (const c of D.commands) {
  const s = atob(c), u = new Uint8Array(s.length);
  for (let i = 0; i < s.length; i++) u[i] = s.charCodeAt(i);
  viewer.handle_command_bytearray(u);
}
const T2 = performance.now();
const times = f32(D.times), links = f32(D.link_poses), tiles = f32(D.tile_poses);
const L = D.links.length;
const nodes = D.links.map(n => viewer.scene_tree.find(["meshcat", "robot", n]));
const tileNode = viewer.scene_tree.find(["meshcat", "tile"]);
const m4 = new THREE.Matrix4(), p3 = new THREE.Vector3(), q4 = new THREE.Quaternion(),
      one = new THREE.Vector3(1, 1, 1);
function poseMatrix(a, k) {
  p3.set(a[k], a[k + 1], a[k + 2]);
  q4.set(a[k + 3], a[k + 4], a[k + 5], a[k + 6]);
  return m4.compose(p3, q4, one).toArray();
}
function frameAt(t) {  // the last frame at or before t (the joints hold still in a stop)
  let lo = 0, hi = times.length - 1;
  if (t >= times[hi]) return hi;
  while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (times[mid] <= t) lo = mid; else hi = mid - 1; }
  return lo;
}
function phaseAt(t) {
  let best = null;
  for (const p of D.phases) if (t >= p.start && t <= p.end) best = (best && best.start > p.start) ? best : p;
  return best ? best.name : "";
}
let now = 0, playing = false, last = null;
const scrub = document.getElementById("scrub"), clock = document.getElementById("clock"),
      phase = document.getElementById("phase"), play = document.getElementById("play");
function show(t) {
  now = Math.max(0, Math.min(D.duration, t));
  const i = frameAt(now);
  for (let l = 0; l < L; l++) nodes[l].set_transform(poseMatrix(links, (i * L + l) * 7));
  tileNode.set_transform(poseMatrix(tiles, i * 7));
  scrub.value = now.toFixed(2);
  clock.textContent = now.toFixed(1) + " s / " + D.duration.toFixed(1) + " s";
  phase.textContent = phaseAt(now);
  viewer.set_dirty();
}
function tick(ts) {
  if (playing) {
    if (last !== null) show(now + (ts - last) / 1000);
    last = ts;
    if (now >= D.duration) { playing = false; play.textContent = "Play"; }
  }
  requestAnimationFrame(tick);
}
play.onclick = () => {
  if (!playing && now >= D.duration) show(0);
  playing = !playing; last = null; play.textContent = playing ? "Pause" : "Play";
};
const go = document.getElementById("goclosest");
if (go) go.onclick = () => { playing = false; play.textContent = "Play"; show(D.closest.time); };
scrub.oninput = () => { playing = false; play.textContent = "Play"; show(parseFloat(scrub.value)); };
// the camera: below and beside the target cell, looking up at it. The camera's parent is
// three's world, y up (meshcat turns the z-up scene): a scene point (x, y, z) is (x, z, -y).
const three = a => [a[0], a[2], -a[1]];
const aim = D.aim, eye = [aim[0] - 2.4, aim[1] - 2.9, aim[2] - 1.2];
viewer.camera.position.set(...three(eye));
viewer.controls.target.set(...three(aim));
viewer.controls.update();
if (LIVE) {
  const result = document.getElementById("result");
  async function decide(decision) {
    result.textContent = "writing...";
    try {
      const r = await fetch("/decision", {method: "POST", headers: {"Content-Type": "application/json"},
        body: JSON.stringify({decision: decision, note: document.getElementById("note").value})});
      const j = await r.json();
      if (!r.ok) { result.textContent = "not written: " + j.error; return; }
      const d = j.decision;
      document.getElementById("decision").textContent = d.decision.toUpperCase() + " at " + d.time +
        (d.note ? ' — "' + d.note + '"' : "");
      result.textContent = "written into the plan file; record: " + j.page;
      document.body.dataset.decision = d.decision;
    } catch (e) { result.textContent = "not written: " + e; }
  }
  document.getElementById("approve").onclick = () => decide("approved");
  document.getElementById("reject").onclick = () => decide("rejected");
}
window.gcoReview = {
  seek: show, duration: D.duration, seat: D.seat, _viewer: viewer,
  play: () => { if (!playing) play.onclick(); },
  state: () => {
    const w = new THREE.Vector3();
    tileNode.object.updateMatrixWorld(true);
    tileNode.object.getWorldPosition(w);
    // three's world is y up: back to the scene's z up
    return {time: now, frame: frameAt(now), phase: phaseAt(now), tile_scene: [w.x, -w.z, w.y]};
  },
};
show(0);
const T3 = performance.now();
requestAnimationFrame(() => {
  viewer.render();  // the first frame drawn: the shaders compiled
  document.body.dataset.ready = "1";
  // ms from navigation: the script starts; then each step's ms (bench/review.py reports them)
  window.gcoTimes = {script_start: T0, viewer: T1 - T0, scene: T2 - T1, frames: T3 - T2,
                     first_render: performance.now() - T3};
});
requestAnimationFrame(tick);
"""
