"""The keyboard recorder, driven by synthetic PyBullet key events in a headless world."""

from __future__ import annotations

import numpy as np
import pytest

from gco import demos, teleop
from gco.sim import World
from gco.worksite import load_worksite

pb = pytest.importorskip("pybullet")


@pytest.fixture()
def rec():
    ws = load_worksite()
    world = World(ws)
    cell = ws.demonstration_cells[0]
    r = teleop.Recorder(world, ws.robot(), teleop.default_start(ws, cell), rate=50.0)
    yield r
    world.close()


def _tap(key):
    return {key: pb.KEY_WAS_TRIGGERED | pb.KEY_IS_DOWN}


def _hold(key):
    return {key: pb.KEY_IS_DOWN}


def test_records_the_reached_pose_at_a_fixed_rate(rec, tmp_path):
    rec.handle(_tap(ord("r")))
    start = rec.world.tool_pose()
    for _ in range(20):
        rec.handle(_hold(pb.B3G_PAGE_UP))
    assert rec.recording and len(rec.samples) == 21
    path = tmp_path / "d.csv"
    assert rec.save(path)
    d = demos.load_csv(path)
    assert np.allclose(np.diff(d.time), 1 / 50.0)
    dz = np.diff(d.positions[:, 2])
    # 0.1 m/s at speed x1 and 50 Hz: 2 mm per tick, through IK (reached, not commanded)
    assert np.allclose(dz[1:], 0.002, atol=1e-6)
    assert d.positions[-1, 2] - start[2] == pytest.approx(0.040, abs=1e-5)


def test_speed_rotation_pause_and_discard(rec):
    rec.handle(_tap(ord("]")))
    assert rec.speed == 2.0
    rec.handle(_tap(ord("r")))
    q0 = rec.world.tool_pose()[3:]
    for _ in range(10):
        rec.handle(_hold(ord("i")))
    q1 = rec.world.tool_pose()[3:]
    ang = 2 * np.degrees(np.arccos(min(1.0, abs(float(np.dot(q0, q1))))))
    assert ang == pytest.approx(10 * 20.0 * 2.0 / 50.0, abs=0.01)  # 20 deg/s x2 for 0.2 s
    rec.handle(_tap(ord("r")))  # pause: nothing more is recorded
    n = len(rec.samples)
    rec.handle(_hold(pb.B3G_LEFT_ARROW))
    assert len(rec.samples) == n
    rec.handle(_tap(ord("x")))
    assert rec.samples == [] and not rec.recording


def test_unreachable_command_is_refused(rec):
    before = rec.target.copy()
    rec.target[0] += 10.0  # far out of reach: the next step's IK fails and nothing moves
    far = rec.target.copy()
    rec.handle(_hold(pb.B3G_UP_ARROW))
    assert np.allclose(rec.target, far)
    assert any("unreachable" in m for m in rec.messages)
    rec.target = before


def test_contact_is_shown(rec):
    """Driving the level tile straight up into the grid: the recorder reports the contact."""
    for _ in range(200):
        rec.handle(_hold(pb.B3G_PAGE_UP))
        if rec.in_contact:
            break
    assert rec.in_contact
    assert any("touches" in m and "tee" in m for m in rec.messages)


def test_no_display_exits_non_zero(monkeypatch, capsys, tmp_path):
    monkeypatch.setattr(teleop, "has_display", lambda: False)
    ws = load_worksite()
    assert teleop.run(ws, ws.demonstration_cells[0], tmp_path / "d.csv") == 2
    assert "no display" in capsys.readouterr().err
    assert not (tmp_path / "d.csv").exists()


def test_ctrl_c_saves_what_was_recorded(monkeypatch, tmp_path):
    """The GUI loop with a DIRECT world: record a few ticks, then Ctrl-C."""
    import gco.sim as sim

    monkeypatch.setattr(teleop, "has_display", lambda: True)
    real_world = sim.World
    monkeypatch.setattr(sim, "World", lambda ws, gui=False: real_world(ws, gui=False))
    script = [_tap(ord("r"))] + [_hold(pb.B3G_PAGE_UP)] * 5
    calls = {"n": 0}

    def events(*a, **k):
        i = calls["n"]
        calls["n"] += 1
        if i >= len(script):
            raise KeyboardInterrupt
        return script[i]

    monkeypatch.setattr(pb, "getKeyboardEvents", events)
    ws = load_worksite()
    out = tmp_path / "d.csv"
    assert teleop.run(ws, ws.demonstration_cells[0], out, rate=200.0) == 130
    d = demos.load_csv(out)
    assert len(d.time) == 6
