"""The supervisor's view without a browser: phases, the closest approach, decisions written
into the plan file, the local server's endpoints, the static page, the CLI and the prompt."""

import io
import json
import shutil
import subprocess
import sys
import urllib.error
import urllib.request

import numpy as np
import pytest

from gco import review, reviewpage
from gco.approval import APPROVAL_PROMPT, ask_terminal
from gco.planfile import approval_state, load_plan, plan_sha256, save_plan
from gco.worksite import load_worksite

from plans import approved_plan
from test_cli import ENV


@pytest.fixture(scope="module")
def plan_file(tmp_path_factory):
    """A real approved skill plan (cell 2, 5) and its scene, made once."""
    path, scene = approved_plan(tmp_path_factory.mktemp("review"))
    return path, load_worksite(scene)


@pytest.fixture
def fresh(plan_file, tmp_path):
    """A copy of the plan file to decide on (its scene binding still holds)."""
    path, ws = plan_file
    out = tmp_path / "plan.json"
    shutil.copy(path, out)
    return out, ws


@pytest.fixture(scope="module")
def model(plan_file):
    path, ws = plan_file
    return review.review_model(load_plan(path), ws)


def test_skill_phases_run_in_the_installers_order_and_end_seated(model, plan_file):
    _, ws = plan_file
    names = [p.name for p in model["phases"]]
    assert names == sorted(set(names), key=review.SKILL_PHASES.index)  # each once, in order
    assert names[0] == "approach" and names[-1] == "seat" and "pass the grid" in names
    seat, _ = ws.cell_target(2, 5)  # independent truth: the worksite's seated tile
    np.testing.assert_allclose(model["tile_poses"][-1][:3], seat[:3], atol=2e-3)
    lo, hi = review._corner_z(ws, model["tile_poses"])
    passing = [i for i, n in enumerate(model["phase"]) if n == "pass the grid"]
    assert lo[passing[0]] < ws.plane_height < hi[passing[0]]  # it straddles the grid there
    before = [i for i, n in enumerate(model["phase"]) if n in ("approach", "tilt")]
    assert hi[before].max() <= ws.plane_height
    tilt = review._tilt_deg(model["tile_poses"])
    assert tilt[[i for i, n in enumerate(model["phase"]) if n == "tilt"]].max() > 30  # installers tilt ~42 deg
    assert tilt[-1] < review.LEVEL_DEG


def test_closest_approach_agrees_with_the_cores_sweep(model, plan_file):
    path, ws = plan_file
    rec = load_plan(path)
    robot = ws.robot()
    sweep = ws.fcl_scene(robot).sweep_joints(np.asarray(rec.trajectory.positions), False, True)
    assert model["distance"].min() == pytest.approx(sweep.min_distance, abs=1e-6)
    c = model["closest"]
    assert c["phase"] not in review.CONTACT_PHASES and c["min"] >= sweep.min_distance - 1e-9
    assert 0 < c["min"] < 0.05 and c["body"] == "the tile"  # the tile passes the grid closely
    # the obstacle named is that far, asked alone
    import gco

    name, size, pose = next(b for b in ws.boxes() if b[0] == c["obstacle"])
    alone = gco.Scene()
    alone.add_obstacle(gco.OrientedBox(name, size, pose))
    alone.set_carried(gco.OrientedBox("tile", ws.tile_size, ws.tile_in_tool))
    i = int(np.argmin(np.abs(rec.trajectory.time - c["time"])))
    tool = robot.forward_kinematics(rec.trajectory.positions[i])
    assert alone.distance(tool) == pytest.approx(c["min"], abs=1e-6)
    assert c["obstacle"].replace("_", " ") in reviewpage.closest_text(model)


def test_cycle_stops_and_the_tile_on_the_feed():
    # parts as gco.cycle writes them: motions, the grip and release stops between them
    parts = [dict(name="approach", first=0, last=2), dict(name="lift", first=3, last=4),
             dict(name="skill", first=5, last=7), dict(name="retract", first=8, last=9)]
    times = np.array([0, 1, 2, 3.5, 4, 5, 6, 7, 9, 10], float)
    stops = review._stops(parts)
    assert stops == [("grip", 2, 3), ("release", 7, 8)]
    labels = ["to the feed"] * 3 + ["lift off the feed"] * 2 + ["seat"] * 3 + ["retract"] * 2
    ph = {p.name: (p.start, p.end) for p in review.phases(times, labels, parts)}
    assert ph["grip"] == (2.0, 3.5) and ph["release"] == (7.0, 9.0)
    ws = load_worksite()
    tool = np.tile([0, 0, 2.0, 0, 0, 0, 1.0], (10, 1))
    tool[:, 0] = np.arange(10)  # the tool moves along x
    tiles, held = review.tile_poses(ws, parts, tool)
    assert held.tolist() == [False] * 3 + [True] * 5 + [False] * 2
    assert np.all(tiles[:3, 0] == 2) and np.all(tiles[8:, 0] == 7)  # at the feed; let go


def test_approve_writes_the_decision_and_the_record_page(fresh):
    path, ws = fresh
    rec = load_plan(path)
    rec.approval = None
    save_plan(path, rec)
    done = review.decide(path, "approved", "checked\nby the foreman", ws)
    after = load_plan(path)
    assert approval_state(after) == "approved"
    assert after.approval["plan_sha256"] == plan_sha256(after)
    assert after.approval["note"] == "checked by the foreman"
    page = review.static_html_path(path)
    assert done["page"] == str(page) and page.is_file()
    text = page.read_text()
    assert "APPROVED" in text and plan_sha256(after) in text
    assert page.stat().st_size <= 5 * 2**20
    review.decide(path, "rejected", "", ws)
    assert approval_state(load_plan(path)) == "rejected"
    assert "REJECTED" in page.read_text()  # the record no longer shows the approval


def test_a_plan_changed_after_approval_is_not_approved(fresh):
    path, ws = fresh
    review.decide(path, "approved", "", ws)
    rec = load_plan(path)
    rec.joints = rec.joints.copy()
    rec.joints[3, 0] += 1e-3
    save_plan(path, rec)
    m = review.review_model(load_plan(path), ws)
    assert m["plan"]["approval"] == "changed"
    from gco.reviewpage import page_html

    assert "NOT approved" in page_html(m, live=False)


def _post(url, body, headers=None):
    req = urllib.request.Request(url + "decision", data=json.dumps(body).encode(),
                                 headers=headers or {"Content-Type": "application/json"})
    try:
        with urllib.request.urlopen(req, timeout=30) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read())


def test_server_endpoints(fresh):
    path, ws = fresh
    server = review.ReviewServer(path, ws, port=0).start()
    try:
        with urllib.request.urlopen(server.url, timeout=30) as r:
            page = r.read().decode()
        assert "Approve" in page and "Reject" in page
        before = path.read_bytes()
        code, body = _post(server.url, {"decision": "maybe"})
        assert code == 400 and "approved or rejected" in body["error"]
        assert path.read_bytes() == before  # a bad request changes nothing
        # a form posted by another site (no JSON, a foreign origin) is refused
        for headers in ({"Content-Type": "text/plain"},
                        {"Content-Type": "application/json", "Origin": "http://evil.example"}):
            code, _ = _post(server.url, {"decision": "approved"}, headers)
            assert code == 403
        assert path.read_bytes() == before
        code, body = _post(server.url, {"decision": "rejected", "note": "tee 3 is bent"})
        assert code == 200 and body["approval"] == "rejected"
        assert load_plan(path).approval["note"] == "tee 3 is bent"
        with urllib.request.urlopen(server.url + "state", timeout=30) as r:
            assert json.loads(r.read())["approval"] == "rejected"
        with pytest.raises(urllib.error.HTTPError):
            urllib.request.urlopen(server.url + "../plan.json", timeout=30)
    finally:
        server.close()


def test_a_colliding_plan_cannot_be_approved_from_the_page(fresh):
    path, ws = fresh
    rec = load_plan(path)
    rec.status, rec.trajectory, rec.approval = "Collision", None, None
    save_plan(path, rec)
    server = review.ReviewServer(path, ws, port=0).start()
    try:
        code, body = _post(server.url, {"decision": "approved"})
        assert code == 400 and "cannot be approved" in body["error"]
        assert approval_state(load_plan(path)) == "none"
    finally:
        server.close()


def test_the_prompt_says_what_approval_allows():
    out = io.StringIO()
    assert ask_terminal(stream_in=io.StringIO("y\n"), stream_out=out) is True
    text = out.getvalue()
    assert text.endswith("Approve this plan? [y/N]\n") and APPROVAL_PROMPT in text
    assert "export" in text and "execute" in text
    assert ask_terminal(stream_in=io.StringIO(""), stream_out=io.StringIO()) is False


@pytest.mark.parametrize("target, words", [("missing.json", "not found"),
                                           ("notes.txt", "end in .json or .npz"),
                                           (".", "room")])
def test_review_cli_refuses_bad_targets(target, words, tmp_path):
    r = subprocess.run([sys.executable, "-m", "gco.cli", "review", target, "--no-open",
                        "--port", "0"], env=ENV, capture_output=True, text=True, timeout=120,
                       cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.startswith("gco review: ") and words in r.stderr


@pytest.mark.slow
def test_plan_approve_yes_writes_the_page_of_a_whole_cycle(tmp_path):
    out = tmp_path / "p.json"
    r = subprocess.run([sys.executable, "-m", "gco.cli", "plan", "--cell", "2,5", "--out",
                        str(out), "--approve", "yes"], env=ENV, capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    page = review.static_html_path(out)
    assert page.is_file() and str(page) in r.stdout
    assert page.stat().st_size <= 5 * 2**20  # the target for one plan
    m = review.review_model(load_plan(out), load_worksite())
    names = [p.name for p in m["phases"]]
    for a, b in zip(["to the feed", "grip", "lift off the feed", "transfer to the grid",
                     "approach", "pass the grid", "seat", "release", "retract",
                     "back to the feed"][:-1],
                    ["grip", "lift off the feed", "transfer to the grid", "approach",
                     "pass the grid", "seat", "release", "retract", "back to the feed"]):
        assert names.index(a) < names.index(b)
    seat, _ = load_worksite().cell_target(2, 5)
    np.testing.assert_allclose(m["tile_poses"][-1][:3], seat[:3], atol=2e-3)  # left seated
    assert not m["counted"][[i for i, n in enumerate(m["phase"]) if n == "seat"]].any()


def test_a_penetration_while_seating_is_still_the_closest_approach(plan_file):
    # the same plan on a grid 5 mm higher than planned: the tile comes down into the flanges
    import dataclasses

    path, ws = plan_file
    rec = load_plan(path)
    high = dataclasses.replace(ws, plane_height=ws.plane_height + 0.005)
    times, q, parts = review.plan_samples(rec)
    tool = np.asarray(ws.robot().forward_kinematics(q)).reshape(-1, 7)
    tiles, held = review.tile_poses(ws, parts, tool)
    labels = review.phase_labels(ws, parts, tiles)
    c = review.closest_approach(high, ws.robot(), q, held, labels, times)
    assert c["phase"] == "seat" and c["min"] == pytest.approx(-0.005, abs=1e-3)
    assert "COLLIDES" in reviewpage.closest_text(dict(closest=c))
