"""Human demonstrations: drive the tool with the keyboard in the PyBullet GUI and record it.

Keys (PyBullet's own GUI shortcuts are switched off while recording):

=================  ==========================================================
arrows             move the tool in x / y (world)
e / d              move the tool up / down (also page up / down, where the GUI maps them:
                   PyBullet's X11 window does not)
i / k              tilt about world x       j / l   tilt about world y
u / o              twist about world z (yaw)
[ / ]              slower / faster (speed steps x 0.5 ... x 4)
r                  start / stop (pause) recording
x                  discard what was recorded so far (and stop)
t                  back to the start pose (not recorded)
enter              save and quit            escape / q   quit (saves if recorded)
=================  ==========================================================

Poses are recorded at a fixed rate (default 50 Hz) while recording is on: the tcp pose the
robot actually reached through IK (gco.Robot), in the world frame. Ctrl-C saves what was
recorded so far (atomically) before exiting. Without a display the recorder says so and the
command exits with status 2.
"""

from __future__ import annotations

import math
import sys
import time as _time
from pathlib import Path

import numpy as np

from ._pose import pose, quat_axis_angle, quat_mul
from .demos import save_csv
from .sim import has_display  # (also this module's API: tests and callers patch it here)
from .worksite import Worksite

LINEAR_SPEED = 0.10            # m/s at speed x 1
ANGULAR_SPEED = math.radians(20.0)  # rad/s at speed x 1
SPEEDS = (0.125, 0.25, 0.5, 1.0, 2.0, 4.0)


class Recorder:
    """Keyboard teleoperation state: the commanded tool pose, the recording, the robot.

    The GUI loop (:func:`run`) feeds it PyBullet keyboard events; tests drive it with
    synthetic events in a DIRECT world.
    """

    def __init__(self, world, robot, start_pose: np.ndarray, rate: float = 50.0):
        self.world = world
        self.robot = robot
        self.rate = rate
        self.start_pose = np.asarray(start_pose, float).copy()
        self.target = self.start_pose.copy()
        self.speed_index = SPEEDS.index(1.0)
        self.recording = False
        self.done = False
        self.save_requested = False
        self.samples: list[np.ndarray] = []
        self.times: list[float] = []
        self.t = 0.0
        self.q = self._solve(self.target, robot.nominal_configuration())
        if self.q is None:
            raise RuntimeError("the start pose is not reachable by the robot")
        world.set_joints(self.q)
        self.messages: list[str] = []
        self._unreachable = False
        self.in_contact = False

    @property
    def speed(self) -> float:
        return SPEEDS[self.speed_index]

    def _solve(self, target: np.ndarray, seed) -> np.ndarray | None:
        res = self.robot.inverse_kinematics(target, np.asarray(seed, float))
        return np.asarray(res.q) if res.ok() else None

    def _say(self, text: str) -> None:
        self.messages.append(text)
        print(text, flush=True)

    def handle(self, keys: dict[int, int]) -> None:
        """Applies one tick of keyboard state (PyBullet getKeyboardEvents() dict)."""
        p = self.world.p
        down = {k for k, s in keys.items() if s & p.KEY_IS_DOWN}
        pressed = {k for k, s in keys.items() if s & p.KEY_WAS_TRIGGERED}
        dt = 1.0 / self.rate
        v = LINEAR_SPEED * self.speed * dt
        w = ANGULAR_SPEED * self.speed * dt
        move = np.zeros(3)
        for key, d in ((p.B3G_LEFT_ARROW, (-1, 0, 0)), (p.B3G_RIGHT_ARROW, (1, 0, 0)),
                       (p.B3G_DOWN_ARROW, (0, -1, 0)), (p.B3G_UP_ARROW, (0, 1, 0)),
                       (p.B3G_PAGE_UP, (0, 0, 1)), (p.B3G_PAGE_DOWN, (0, 0, -1)),
                       (ord("e"), (0, 0, 1)), (ord("d"), (0, 0, -1))):
            if key in down:
                move += np.array(d, float)
        rot = np.array([0.0, 0.0, 0.0, 1.0])
        for key, axis, sign in ((ord("i"), (1, 0, 0), 1), (ord("k"), (1, 0, 0), -1),
                                (ord("j"), (0, 1, 0), 1), (ord("l"), (0, 1, 0), -1),
                                (ord("u"), (0, 0, 1), 1), (ord("o"), (0, 0, 1), -1)):
            if key in down:
                rot = quat_mul(quat_axis_angle(axis, sign * w), rot)
        if ord("[") in pressed and self.speed_index > 0:
            self.speed_index -= 1
            self._say(f"speed x{self.speed}")
        if ord("]") in pressed and self.speed_index < len(SPEEDS) - 1:
            self.speed_index += 1
            self._say(f"speed x{self.speed}")
        if ord("r") in pressed:
            self.recording = not self.recording
            self._say("recording" if self.recording else f"paused ({len(self.samples)} samples)")
        if ord("x") in pressed:
            self.samples.clear()
            self.times.clear()
            self.recording = False
            self._say("discarded")
        if ord("t") in pressed:
            self.target = self.start_pose.copy()
        if p.B3G_RETURN in pressed:
            self.save_requested = True
            self.done = True
        if 27 in pressed or ord("q") in pressed:
            self.done = True
        if np.any(move) or not np.allclose(rot, [0, 0, 0, 1]):
            cand = pose(self.target[:3] + v * move, quat_mul(rot, self.target[3:]))
            q = self._solve(cand, self.q)
            if q is None:
                if not self._unreachable:
                    self._say("unreachable: the robot cannot follow there")
                self._unreachable = True
            else:
                self._unreachable = False
                self.target, self.q = cand, q
                self.world.set_joints(q)
                self._show_contacts()
        self.tick()

    def _show_contacts(self) -> None:
        """Tints the tile red while it (or the robot) touches the grid or an obstacle."""
        w, p = self.world, self.world.p
        w._call(p.performCollisionDetection)
        hits = w._contacts_now(-1, self.t, 0.0005)
        colour = [0.9, 0.2, 0.2, 1] if hits else [0.93, 0.92, 0.86, 1]
        if hits and not self.in_contact:
            self._say(f"contact: {hits[0].part} touches {hits[0].body}")
        self.in_contact = bool(hits)
        w._call(p.changeVisualShape, w.tile, -1, rgbaColor=colour)

    def tick(self) -> None:
        """Advances the clock by one period and records the reached pose if recording."""
        if self.recording:
            self.times.append(self.t)
            self.samples.append(np.asarray(self.world.tool_pose()))
        self.t += 1.0 / self.rate

    def save(self, path: str | Path) -> bool:
        """Writes the recording (atomically); False when fewer than 2 samples exist."""
        if len(self.samples) < 2:
            return False
        P = np.array(self.samples)
        T = np.array(self.times) - self.times[0]
        for i in range(1, len(P)):  # keep quaternion signs continuous
            if np.dot(P[i, 3:], P[i - 1, 3:]) < 0:
                P[i, 3:] *= -1
        save_csv(path, (T, P[:, :3], P[:, 3:]))
        return True


def default_start(worksite: Worksite, cell: tuple[int, int]) -> np.ndarray:
    """A level tool pose under the cell, on the robot's side, tile top 0.3 m under the grid."""
    c = worksite.cell_center(*cell)
    b = worksite.base_pose[:2] - c[:2]
    b = b / max(np.linalg.norm(b), 1e-9)
    pos = [c[0] + 0.2 * b[0], c[1] + 0.2 * b[1],
           worksite.plane_height - 0.30 - float(worksite.tile_size[2])]
    return pose(pos)


def run(worksite: Worksite, cell: tuple[int, int], out: str | Path, rate: float = 50.0,
        start_pose: np.ndarray | None = None) -> int:
    """The interactive recorder (blocking). Returns the process exit status. `start_pose`
    (tcp, 7) defaults to :func:`default_start` (a corrective demonstration starts where the
    rejected plan starts)."""
    if not has_display():
        print("gco record: no display (DISPLAY / WAYLAND_DISPLAY unset): the keyboard recorder "
              "needs the PyBullet GUI. Run it on a desktop session, or use "
              "`gco generate-demos` for scripted demonstrations.", file=sys.stderr)
        return 2
    from .sim import World  # looked up at run time (tests swap in a DIRECT world)

    try:
        world = World(worksite, gui=True)
    except RuntimeError as exc:
        print(f"gco record: {exc}", file=sys.stderr)
        return 2
    p = world.p
    world._call(p.configureDebugVisualizer, p.COV_ENABLE_KEYBOARD_SHORTCUTS, 0)
    c = worksite.cell_center(*cell)
    world._call(p.resetDebugVisualizerCamera, 3.0, 30, -20, [c[0], c[1], c[2] - 0.4])
    robot = worksite.robot()
    start = default_start(worksite, cell) if start_pose is None else np.asarray(start_pose, float)
    rec = Recorder(world, robot, start, rate)
    print(__doc__.split("Poses are recorded")[0], flush=True)
    status = 0
    try:
        period = 1.0 / rate
        next_t = _time.monotonic()
        while not rec.done:
            if not world._call(p.isConnected):
                break
            rec.handle(world._call(p.getKeyboardEvents))
            next_t += period
            _time.sleep(max(0.0, next_t - _time.monotonic()))
    except KeyboardInterrupt:
        print("\ninterrupted: saving what was recorded", file=sys.stderr)
        status = 130
    finally:
        if rec.samples:
            if rec.save(out):
                print(f"saved {len(rec.samples)} samples to {out}")
            else:
                print("fewer than 2 samples: nothing saved", file=sys.stderr)
        else:
            print("nothing recorded")
        world.close()
    return status
