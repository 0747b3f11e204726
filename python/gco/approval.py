"""Plan approval: nothing is executed before a person (or a callback) says yes.

:func:`preview` writes a rendered strip of the planned execution (PyBullet TinyRenderer,
headless) and the cylinder plot, and plays the plan in the PyBullet GUI when asked and a
display exists. :func:`approve_and_execute` calls an approval callback before anything is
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
    """Writes ``preview_strip.png`` (the planned execution rendered headless by TinyRenderer)
    and ``preview_cylinder.png`` (for a record: its cylinder, re-encoded by
    :func:`gco.planfile.cylinder_of`); with `gui` and a display also replays the simulated run
    in the PyBullet GUI at `speed` x real time. Nothing is executed for real: the strip is a
    simulated run. Returns the paths written and the simulated outcome."""
    from .plots import cylinder_figure
    from .sim import render_execution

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
    robot = robot or worksite.robot()
    written = {}
    strip_path = out_dir / "preview_strip.png"
    outcome = render_execution(worksite, q, tuple(cell), strip_path, frames=frames, robot=robot)
    written["strip"] = str(strip_path)
    if cylinder is not None:
        demo_xyz = np.asarray(cylinder.positions)
        p = cylinder_figure(cylinder, demo_xyz, poses[:, :3], out_dir / "preview_cylinder.png",
                            insertion=insertion, critical=critical, start=poses[0, :3],
                            target=poses[-1, :3], title="plan preview: cylinder and trajectory")
        written["cylinder"] = str(p)
    if gui:
        from .sim import World, has_display, record_execution

        if has_display():
            # the simulated run replayed in the GUI (physics through the GUI's command queue
            # runs ~20 ms a step: minutes for one plan)
            played, states = record_execution(worksite, q, tuple(cell), robot=robot)
            with World(worksite, gui=True) as w:
                w.replay(states, speed)
            written["gui"] = f"played ({played.status})"
        else:
            written["gui"] = "no display"
    return dict(files=written, simulated=outcome.status)


def ask_terminal(prompt: str = "Execute this plan? [y/N] ", stream_in=None, stream_out=None) -> bool:
    """y/n in the terminal, defaulting to no (also on end of input)."""
    import sys

    stream_in = stream_in or sys.stdin
    stream_out = stream_out or sys.stdout
    stream_out.write(prompt)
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
