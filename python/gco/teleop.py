"""Human demonstrations: drive the tool with the keyboard in the PyBullet GUI and record it.

Keys (PyBullet's own GUI shortcuts and debug panels are switched off while recording):

=================  ==========================================================
arrows             move the tool as the screen shows it: up / down away from /
                   toward the viewer, left / right across the view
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
robot actually reached through IK (gco.Robot), in the world frame. The window shows the state
(recording or paused, the time recorded, the speed, the last contact). Ctrl-C (SIGINT) and
SIGTERM end it within a tick and save what was recorded so far (atomically). Without a display
the recorder says so and the command exits with status 2.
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

#: the key table above, for ``gco record --help``
KEYS = __doc__.split("Keys (", 1)[1].split("\n", 1)[1].split("\nPoses are recorded")[0].strip()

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
        #: the heading (rad from world x) the up arrow moves along: the camera's, in the GUI
        self.view_yaw = math.pi / 2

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
        # the arrows along the view: forward is the camera's heading on the floor
        c, s_ = math.cos(self.view_yaw), math.sin(self.view_yaw)
        fwd, right = np.array([c, s_, 0.0]), np.array([s_, -c, 0.0])
        for key, d in ((p.B3G_LEFT_ARROW, -right), (p.B3G_RIGHT_ARROW, right),
                       (p.B3G_DOWN_ARROW, -fwd), (p.B3G_UP_ARROW, fwd),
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


def _view_heading(world) -> float:
    """The GUI camera's heading on the floor (rad from world x), from its forward vector."""
    f = world._call(world.p.getDebugVisualizerCamera)[5]
    return math.atan2(f[1], f[0])


def status_line(rec: Recorder) -> str:
    """What the window shows: recording or paused, the time recorded, the speed, the contact."""
    state = "REC" if rec.recording else "paused"
    held = rec.times[-1] - rec.times[0] if len(rec.times) > 1 else 0.0
    contact = "contact!" if rec.in_contact else "clear"
    return f"{state} {held:5.1f} s  speed x{rec.speed:g}  {contact}  (r record, enter save)"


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
    world._call(p.configureDebugVisualizer, p.COV_ENABLE_GUI, 0)  # no debug panels
    c = worksite.cell_center(*cell)
    # from the robot's side of the cell, looking at it: up moves away from the viewer
    b = np.asarray(c[:2]) - np.asarray(worksite.base_pose[:2])
    heading = math.atan2(b[1], b[0]) if np.linalg.norm(b) > 1e-6 else math.pi / 2
    # PyBullet's camera yaw 0 looks along +y; its heading is yaw + 90 degrees
    world._call(p.resetDebugVisualizerCamera, 3.0, math.degrees(heading) - 90.0, -20,
                [c[0], c[1], c[2] - 0.4])
    robot = worksite.robot()
    start = default_start(worksite, cell) if start_pose is None else np.asarray(start_pose, float)
    rec = Recorder(world, robot, start, rate)
    rec.view_yaw = heading  # the camera set above; each tick reads the GUI's own (it may turn)
    print(f"view heading {math.degrees(heading) % 360:.1f} deg from world x (the up arrow "
          "moves the tool that way)")
    print(__doc__.split("Poses are recorded")[0], flush=True)
    status = 0
    stop = {"signal": None}

    def on_signal(signum, _frame):  # the loop ends at its next tick and saves
        stop["signal"] = signum

    import signal

    previous = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    text_id, shown, last_show = -1, "", -1.0
    try:
        period = 1.0 / rate
        next_t = _time.monotonic()
        while not rec.done and stop["signal"] is None:
            if not world._call(p.isConnected):
                break
            rec.view_yaw = _view_heading(world)
            rec.handle(world._call(p.getKeyboardEvents))
            now = _time.monotonic()
            line = status_line(rec)
            if line != shown and now - last_show > 0.25:
                text_id = world._call(p.addUserDebugText, line, [c[0], c[1], c[2] + 0.25],
                                      textColorRGB=[0.8, 0.1, 0.1] if rec.recording else [0, 0, 0],
                                      textSize=1.4, replaceItemUniqueId=text_id)
                shown, last_show = line, now
            next_t += period
            _time.sleep(max(0.0, next_t - _time.monotonic()))
    except KeyboardInterrupt:
        stop["signal"] = signal.SIGINT
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        if stop["signal"] is not None:
            name = signal.Signals(stop["signal"]).name
            print(f"\n{name}: saving what was recorded", file=sys.stderr)
            status = 128 + int(stop["signal"])
        if rec.samples:
            if rec.save(out):
                print(f"saved {len(rec.samples)} samples to {out}")
            else:
                print("fewer than 2 samples: nothing saved", file=sys.stderr)
        else:
            print("nothing recorded")
        world.close()
    return status
