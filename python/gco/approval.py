"""Plan approval: nothing is executed before a person (or a callback) says yes.

:func:`preview` writes a rendered strip of the planned execution (PyBullet TinyRenderer,
headless, each frame captioned with its time and phase), a map of the grid and the cylinder
plot, and plays the plan in the PyBullet GUI when asked and a display exists.
:func:`ask_terminal` is the terminal's question (``gco review``, :mod:`gco.review`, asks in a
browser). :func:`approve_and_execute` calls an approval callback before anything is
executed: a callback that returns False prevents execution; one that raises propagates and
nothing is executed (all files written by this module are written atomically).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from .worksite import Worksite


def preview(plan_or_record, worksite: Worksite, out_dir: str | Path, cell=None, robot=None,
            gui: bool = False, frames: int = 6, speed: float = 1.0) -> dict:
    """Writes ``preview_strip.png`` (the planned execution rendered headless by TinyRenderer,
    each frame captioned with its time and phase, the target cell outlined green),
    ``preview_map.png`` (the grid from above: cells numbered, the target, the robot, the tool's
    path) and ``preview_cylinder.png`` (for a plan with its cylinder: the tile's path above the
    space the demonstrations used, the cell's opening and the tile at its seat); with `gui` and
    a display also replays the simulated run in the PyBullet GUI (:func:`play_in_gui`). Nothing
    is executed for real: the strip is a simulated run. Returns the paths written and the
    simulated outcome."""
    from .plots import SITE_WORDS, cylinder_figure, grid_map_figure

    out_dir = Path(out_dir)
    # a gco.Plan, or a gco.planfile.PlanRecord (the same attributes, and its cell)
    q = np.asarray(plan_or_record.joints, float)
    poses = np.asarray(plan_or_record.poses, float)
    cell = cell or getattr(plan_or_record, "cell", None)
    cylinder = plan_or_record.cylinder
    insertion = int(plan_or_record.insertion)
    critical = np.asarray(plan_or_record.critical_indices, int)
    if cell is None:
        raise ValueError("preview: the target cell is needed")
    cell = tuple(int(c) for c in cell)
    robot = robot or worksite.robot()
    written = {}
    strip_path = out_dir / "preview_strip.png"
    outcome = strip_preview(worksite, q, cell, strip_path, frames=frames, robot=robot)
    written["strip"] = str(strip_path)
    written["map"] = str(grid_map_figure(worksite, cell, out_dir / "preview_map.png",
                                         tool_xy=poses[:, :2]))
    if cylinder is not None:
        demo_xyz = np.asarray(cylinder.positions)
        p = cylinder_figure(cylinder, demo_xyz, poses[:, :3], out_dir / "preview_cylinder.png",
                            insertion=insertion, critical=critical, start=poses[0, :3],
                            target=poses[-1, :3], worksite=worksite, cell=cell,
                            words=SITE_WORDS,
                            title=f"Planned path of the tile into cell {cell[0]},{cell[1]}")
        written["cylinder"] = str(p)
    if gui:
        from .sim import has_display

        written["gui"] = (play_in_gui(worksite, q, cell, robot=robot, speed=speed)
                          if has_display() else "no display")
    return dict(files=written, simulated=outcome.status)


def _mark_target(world, worksite: Worksite, cell) -> None:
    """Outlines the target cell's opening in green just under the flanges: visual bodies
    only, nothing the tile or the robot can touch."""
    p = world.p
    cx, cy, _ = worksite.cell_center(*cell)
    ox, oy = (float(v) for v in worksite.opening)
    w, z = 0.03, worksite.plane_height - 0.004
    for sx, sy, dx, dy in ((ox + 2 * w, w, 0, (oy + w) / 2), (ox + 2 * w, w, 0, -(oy + w) / 2),
                           (w, oy, (ox + w) / 2, 0), (w, oy, -(ox + w) / 2, 0)):
        vis = world._call(p.createVisualShape, p.GEOM_BOX, halfExtents=[sx / 2, sy / 2, 0.003],
                          rgbaColor=[0.13, 0.67, 0.27, 1])
        world._call(p.createMultiBody, 0, -1, vis, basePosition=[cx + dx, cy + dy, z])


def _skill_labels(worksite: Worksite, robot, q: np.ndarray) -> list[str]:
    """The skill's phase at each waypoint (gco.review.skill_phase_labels of the tile)."""
    from .review import skill_phase_labels

    tool = np.asarray(robot.forward_kinematics(q), float).reshape(-1, 7)
    return skill_phase_labels(worksite, np.array([worksite.tile_pose_for_tool(t) for t in tool]))


def strip_preview(worksite: Worksite, q: np.ndarray, cell, path: str | Path, frames: int = 6,
                  robot=None, width: int = 400, height: int = 300):
    """Simulates q headless, renders `frames` evenly spread frames looking up at the target
    cell (outlined green), and writes them captioned "t = ... s, phase" (the phase of the
    waypoint being driven to; "released" once the joint path has ended and the tile settles).
    Returns the simulated outcome."""
    from .plots import strip_figure
    from .sim import World, time_parameterize

    robot = robot or worksite.robot()
    labels = _skill_labels(worksite, robot, q)
    with World(worksite) as world:
        _mark_target(world, worksite, cell)
        times = time_parameterize(q, world.limits)
        centre = worksite.cell_center(*cell)
        target = [centre[0], centre[1], centre[2] - 0.45]
        shots: list[tuple[float, np.ndarray]] = []

        def grab(w, t: float) -> None:
            shots.append((t, w.render(width, height, target=target, distance=2.6, yaw=35.0,
                                      pitch=14.0)))

        every = times[-1] / max(1, frames - 1)
        out = world.execute(q, cell, times=times, robot=robot, frame_callback=grab,
                            frame_every=every * 0.999)
        shots = shots[:frames - 1] + [(max(times[-1], shots[-1][0] if shots else 0.0),
                                       world.render(width, height, target=target, distance=2.6,
                                                    yaw=35.0, pitch=14.0))]
    captions = []
    for t, _ in shots:
        i = int(np.searchsorted(times, t - 1e-9))
        phase = labels[i] if i < len(labels) else "released, settled"
        captions.append(f"t = {t:.1f} s: {phase}")
    strip_figure([f for _, f in shots], captions, path,
                 title=f"Cell {cell[0]},{cell[1]} (outlined green): the plan simulated, "
                       f"{out.status}")
    return out


def play_in_gui(worksite: Worksite, q: np.ndarray, cell, robot=None, speed: float = 1.0,
                until_closed: bool = True) -> str:
    """Plays the simulated run in the PyBullet GUI, the camera aimed at the target cell from
    below, the debug panels hidden. Keys: space pauses and resumes, the left and right arrows
    step back and forward a second, Home restarts, q finishes. At the end it holds the last
    state until q or the window is closed (`until_closed`). Returns what was played."""
    import math
    import time

    from .sim import World, record_execution

    if not (speed > 0 and math.isfinite(speed)):
        raise ValueError(f"speed must be a finite number > 0, got {speed}")
    # the simulated run recorded headless (physics through the GUI's queue is ~20 ms a step)
    played, states = record_execution(worksite, q, tuple(cell), robot=robot)
    times = np.array([s.time for s in states])
    print("gco preview --gui: space pauses, left/right step a second, Home restarts; "
          "q or closing the window finishes", flush=True)
    with World(worksite, gui=True) as w:
        p = w.p
        _mark_target(w, worksite, cell)
        w._call(p.configureDebugVisualizer, p.COV_ENABLE_GUI, 0)
        c = worksite.cell_center(*cell)
        w._call(p.resetDebugVisualizerCamera, 2.8, 35.0, 12.0, [c[0], c[1], c[2] - 0.45])
        w.release()
        now, playing, last = 0.0, True, time.monotonic()
        while w._call(p.isConnected):
            keys = w._call(p.getKeyboardEvents)
            pressed = {k for k, v in keys.items() if v & p.KEY_WAS_TRIGGERED}
            if ord(" ") in pressed:
                playing = not playing
            if p.B3G_LEFT_ARROW in pressed:
                now, playing = max(0.0, now - 1.0), False
            if p.B3G_RIGHT_ARROW in pressed:
                now, playing = min(times[-1], now + 1.0), False
            if p.B3G_HOME in pressed:
                now, playing = 0.0, True
            if ord("q") in pressed:
                break
            t = time.monotonic()
            if playing:
                now = min(times[-1], now + (t - last) * speed)
                if now >= times[-1] and not until_closed:
                    break
            last = t
            st = states[min(len(states) - 1, int(np.searchsorted(times, now)))]
            w.set_joints(st.joints)
            w._call(p.resetBasePositionAndOrientation, w.tile, list(st.tile_pose[:3]),
                    list(st.tile_pose[3:]))
            time.sleep(1.0 / 30.0)
    return f"played ({played.status})"


#: what a yes allows, said before the question
APPROVAL_MEANING = ("Approving lets `gco export` and `gco execute` send this plan to the robot "
                    "(a plan changed afterwards is no longer approved); anything but y rejects it.")
APPROVAL_PROMPT = "Approve this plan? [y/N]\n"


def ask_terminal(prompt: str = APPROVAL_PROMPT, stream_in=None, stream_out=None) -> bool:
    """The approval asked in the terminal, after a line saying what it allows: y or yes
    approves; anything else, and end of input, rejects."""
    import sys

    stream_in = stream_in or sys.stdin
    stream_out = stream_out or sys.stdout
    stream_out.write(APPROVAL_MEANING + "\n" + prompt)
    stream_out.flush()
    line = stream_in.readline()
    return line.strip().lower() in ("y", "yes")


@dataclass
class ApprovalResult:
    approved: bool
    outcome: object = None   # gco.sim.Outcome when executed


def approve_and_execute(q_path: np.ndarray, worksite: Worksite, cell, approve: Callable[[], bool],
                        world=None, robot=None) -> ApprovalResult:
    """Calls `approve()` first; executes in PyBullet only on True. An exception from `approve`
    propagates before anything runs."""
    if not approve():
        return ApprovalResult(False)
    from .sim import World

    robot = robot or worksite.robot()
    own = world is None
    world = world or World(worksite)
    try:
        out = world.execute(np.asarray(q_path, float), tuple(cell), robot=robot)
    finally:
        if own:
            world.close()
    return ApprovalResult(True, out)
