"""The GUI for real: the keyboard recorder and the preview playback in the PyBullet GUI on a
virtual display (Xvfb), keys typed by xdotool as X events. `make test` installs both programs."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from gco.demos import load_csv
from gco.worksite import load_worksite

pytestmark = [pytest.mark.gui,
              pytest.mark.skipif(not (shutil.which("Xvfb") and shutil.which("xdotool")),
                                 reason="needs Xvfb and xdotool (make test installs them)")]
KEYS_SHOWN = "escape / q"   # the last line of the key table, printed as the loop starts
GCO = [sys.executable, "-m", "gco.cli"]


@pytest.fixture(scope="module")
def display():
    read, write = os.pipe()
    xvfb = subprocess.Popen(["Xvfb", "-displayfd", str(write), "-screen", "0", "1024x768x24",
                             "-nolisten", "tcp"], pass_fds=(write,),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(write)
    with os.fdopen(read) as f:
        number = f.readline().strip()
    assert number.isdigit(), "Xvfb did not report a display"
    yield f":{number}"
    xvfb.terminate()
    xvfb.wait(10)


class Session:
    """A GUI program under test and the keys typed into its window."""

    def __init__(self, display: str, argv: list[str], log: Path):
        self.env = dict(os.environ, DISPLAY=display)
        self.log = log
        with open(log, "w") as out:
            self.proc = subprocess.Popen(argv, env=self.env, stdout=out, stderr=subprocess.STDOUT)
        try:
            deadline = time.monotonic() + 120
            while KEYS_SHOWN not in log.read_text():
                assert self.proc.poll() is None, f"exited early:\n{log.read_text()}"
                assert time.monotonic() < deadline, f"no key table:\n{log.read_text()}"
                time.sleep(0.2)
            # the only GUI window: every session kills its program on the way out (PyBullet's
            # window carries no _NET_WM_PID to search by)
            self.window = self._x("search", "--sync", "--name", "Bullet").split()[0]
            time.sleep(1.0)
        except BaseException:
            self.close()
            raise

    def close(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(10)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _x(self, *args: str, check: bool = True) -> str:
        return subprocess.run(["xdotool", *args], env=self.env, capture_output=True, text=True,
                              timeout=30, check=check).stdout

    def hold(self, key: str, seconds: float = 0.2) -> None:
        # pressed across several recorder ticks, so the loop sees it as a held key
        self._x("keydown", "--window", self.window, key)
        time.sleep(seconds)
        self._x("keyup", "--window", self.window, key)
        time.sleep(0.3)

    def finish(self) -> str:
        self._x("keydown", "--window", self.window, "Return")
        self.proc.wait(60)
        self._x("keyup", "--window", self.window, "Return", check=False)  # the window is gone
        return self.log.read_text()


def test_gco_record_moves_the_tool_with_the_keys_and_saves(display, tmp_path):
    out = tmp_path / "demo.csv"
    with Session(display, [*GCO, "record", "--cell", "2,5", "--out", str(out)],
                 tmp_path / "log") as s:
        s.hold("r")
        s.hold("Up", 1.0)     # +y
        s.hold("e", 1.0)      # +z (PyBullet's X11 window reports page up as key -1)
        log = s.finish()
    assert s.proc.returncode == 0, log
    assert "recording" in log and f"to {out}" in log
    demo = load_csv(out)
    T, P, Q = (np.asarray(a, float) for a in (demo.time, demo.positions, demo.orientations))
    assert len(T) >= 5 and np.all(np.diff(T) > 0)  # ticks: a loaded machine runs fewer
    # the camera looks at the cell from the robot's side: its heading is the base-to-cell
    # bearing (the scene's geometry), and the up arrow moves the tool along it, away from the
    # viewer, as the screen shows
    ws = load_worksite()
    c, b = ws.cell_center(2, 5), ws.base_pose
    bearing = np.degrees(np.arctan2(c[1] - b[1], c[0] - b[0])) % 360
    heading = float(next(ln for ln in log.splitlines() if ln.startswith("view heading")).split()[2])
    assert abs((heading - bearing + 180) % 360 - 180) < 1.0, (heading, bearing)
    move = P[-1, :2] - P[0, :2]
    h = np.radians(heading)
    along = move @ [np.cos(h), np.sin(h)]
    assert along > 0.003 and abs(move @ [-np.sin(h), np.cos(h)]) < 1e-3, move
    dz = P[-1, 2] - P[0, 2]
    assert dz > 0.003, dz
    # along the view first, then z: the up arrow was held before e
    k = int(np.argmax(P[:, 2] > P[0, 2] + 1e-4))
    assert (P[k, :2] - P[0, :2]) @ [np.cos(h), np.sin(h)] > 0.8 * along
    np.testing.assert_allclose(np.linalg.norm(Q, axis=1), 1.0, atol=1e-9)


def test_keyboard_demonstrator_records_from_the_plan_start(display, tmp_path):
    ws = load_worksite()
    c = ws.cell_center(2, 5)
    start = [c[0] - 0.25, c[1], 2.45, 0.0, 0.0, 0.0, 1.0]
    script = (
        "import sys, numpy as np\n"
        "from gco.demonstrators import KeyboardDemonstrator\n"
        "from gco.worksite import load_worksite\n"
        f"d = KeyboardDemonstrator(out_dir={str(tmp_path / 'corr')!r})\n"
        f"demo = d.demonstrate(load_worksite(), (2, 5), np.array({start!r}), 'tile hits duct')\n"
        "print('returned', len(demo), *np.asarray(demo.positions)[0])\n")
    with Session(display, [sys.executable, "-c", script], tmp_path / "log") as s:
        s.hold("r")
        s.hold("Left", 1.0)   # across the view, to the viewer's left
        log = s.finish()
    assert s.proc.returncode == 0, log
    assert "the plan would collide: tile hits duct" in log
    saved = tmp_path / "corr" / "correction_0.csv"
    demo = load_csv(saved)
    P = np.asarray(demo.positions, float)
    line = next(x for x in log.splitlines() if x.startswith("returned"))
    n, *first = line.split()[1:]
    assert int(n) == len(P)
    np.testing.assert_allclose([float(v) for v in first], P[0], atol=1e-9)
    # the recording starts where the rejected plan starts, and the left arrow moved it to the
    # left of the view (heading h: left is h + 90 degrees)
    np.testing.assert_allclose(P[0], start[:3], atol=2e-3)
    h = np.radians(float(next(ln for ln in log.splitlines()
                              if ln.startswith("view heading")).split()[2]))
    move = P[-1, :2] - P[0, :2]
    assert move @ [-np.sin(h), np.cos(h)] > 0.003 and abs(move @ [np.cos(h), np.sin(h)]) < 1e-3


def test_sigint_and_sigterm_end_the_recorder_and_keep_the_recording(display, tmp_path):
    """A person's Ctrl-C (or a session manager's SIGTERM) while recording: the recorder ends
    within a few ticks and the samples so far are saved, atomically (a whole CSV)."""
    import signal

    for sig in (signal.SIGINT, signal.SIGTERM):
        out = tmp_path / f"demo_{sig.name}.csv"
        with Session(display, [*GCO, "record", "--cell", "2,5", "--out", str(out)],
                     tmp_path / f"log_{sig.name}") as s:
            s.hold("r")
            s.hold("e", 0.8)
            s.proc.send_signal(sig)
            code = s.proc.wait(10)  # a generous bound on a loaded machine; a tick is 20 ms
            log = s.log.read_text()
        assert code == 128 + int(sig), log
        assert f"{sig.name}: saving what was recorded" in log and f"to {out}" in log
        demo = load_csv(out)
        assert len(demo.time) >= 5 and np.asarray(demo.positions)[-1, 2] > \
            np.asarray(demo.positions)[0, 2]
        assert not [p for p in tmp_path.iterdir() if p.name.startswith(f".{out.name}")]


def test_preview_plays_the_plan_in_the_gui(display, tmp_path):
    env = dict(os.environ, DISPLAY=display)
    plan = tmp_path / "plan.npz"
    r = subprocess.run([*GCO, "plan", "--cell", "2,5", "--out", str(plan), "--approve", "yes"],
                       env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    log = tmp_path / "preview.log"
    with open(log, "w") as out:
        proc = subprocess.Popen([*GCO, "preview", str(plan), "--out", str(tmp_path / "pv"),
                                 "--gui", "--speed", "8"], env=env, stdout=out,
                                stderr=subprocess.STDOUT)
    try:
        deadline = time.monotonic() + 240
        while "q or closing the window finishes" not in log.read_text():
            assert proc.poll() is None, f"exited early:\n{log.read_text()}"
            assert time.monotonic() < deadline, log.read_text()
            time.sleep(0.2)
        window = subprocess.run(["xdotool", "search", "--sync", "--name", "Bullet"], env=env,
                                capture_output=True, text=True, timeout=60).stdout.split()[0]
        time.sleep(8.0)  # the cycle (~20 s) at speed 8 is over: the window stays for a look
        assert proc.poll() is None, log.read_text()
        subprocess.run(["xdotool", "keydown", "--window", window, "q"], env=env, timeout=30)
        proc.wait(60)
        subprocess.run(["xdotool", "keyup", "--window", window, "q"], env=env, timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(10)
    text = log.read_text()
    assert proc.returncode == 0, text
    assert "gui: played (success)" in text
    assert (tmp_path / "pv" / "preview_cylinder.png").is_file()
