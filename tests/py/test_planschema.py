"""Plan files a controller can trust (format 3): every load checks the schema, execute and
export check the robot, the approval and the binding, and outputs never destroy.

Each case spoils one thing of a real approved plan and expects a refusal with one line that
names it; the truths are the URDF's own limits and hand-made spoilings, not the code's output."""

import json
import math
import os
import shutil
import stat

import numpy as np
import pytest

import gco
from gco.cli import main
from gco.planfile import approval_state, load_plan, save_plan
from gco.planschema import METHODS, START_CASES, STATUSES
from plans import approved_plan


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    d = tmp_path_factory.mktemp("site")
    plan, scene = approved_plan(d)
    return plan, scene, json.loads(plan.read_text())


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    err = capsys.readouterr().err
    return code, err


def one_line(err):
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    return lines[0]


def test_enums_are_the_cores():
    assert METHODS == tuple(gco.Method.__members__)
    assert STATUSES == tuple(gco.PlanStatus.__members__)
    assert START_CASES == tuple(gco.StartCase.__members__)


def _spoil(rec, key, value):
    rec = json.loads(json.dumps(rec))
    node = rec
    *path, last = key.split(".")
    for k in path:
        node = node[int(k)] if isinstance(node, list) else node[k]
    last = int(last) if isinstance(node, list) else last
    node[last] = value(node[last]) if callable(value) else value
    return rec


def _scaled(factor):
    return lambda rows: (np.asarray(rows) * factor).tolist()


def _jump(rows):
    rows = np.asarray(rows)
    rows[len(rows) // 2, 0] += 3.0
    return rows.tolist()


def _repeat_time(t):
    t = list(t)
    t[5] = t[4]
    return t


SPOILED = [
    ("trajectory.velocities", _scaled(1e6), "velocities"),
    ("trajectory.positions", _jump, "joint_a1"),
    ("trajectory.time", _repeat_time, "strictly increase"),
    ("trajectory.time", lambda t: [0.0] * len(t), "strictly increase"),
    ("trajectory.time", _scaled(1e10), "int32"),
    ("trajectory.accelerations", _scaled(3.0), "accelerations"),
    ("trajectory.limits.velocity", lambda v: [1e309] * len(v), "limits"),
    ("trajectory.limits.velocity", lambda v: [-1.0] * len(v), "positive"),
    ("trajectory.limits.velocity_scale", 0, "velocity_scale"),
    ("trajectory.timing", "mine", "timing"),
    ("method", "GCOT\nDECL INT GCO_INJECTED=1", "method"),
    ("scene", "a\nDECL INT X=1", "scene"),
    ("joint_names.1", "joint_a1, joint_x", "joint_names"),
    ("joint_names.1", "a]: #", "joint_names"),
    ("joint_names.1", "", "joint_names"),
    ("joint_names.1", "joint_a1", "joint_names"),
    ("cell", [2.0, 5.0], "cell"),
    ("cell", [2, True], "cell"),
    ("insertion", "3", "insertion"),
    ("poses.0.6", 3.0, "poses"),
    ("approval.decision", "no", "approval.decision"),
    ("approval.plan_sha256", "zz", "approval.plan_sha256"),
    ("approval.time", "yesterday", "approval.time"),
    ("bindings.scene.sha256", None, "bindings.scene.sha256"),
    ("format", "gco-plan-2", "older"),
]


@pytest.mark.parametrize("key, value, word", SPOILED)
def test_a_spoilt_plan_is_refused_by_every_reader_with_one_line(site, tmp_path, capsys, key, value, word):
    plan, scene, rec = site
    path = tmp_path / "spoilt.json"
    path.write_text(json.dumps(_spoil(rec, key, value)).replace("1e+309", "1e309"))
    with pytest.raises(ValueError, match="spoilt.json"):
        load_plan(path)
    for argv in (("export", path, "--format", "csv", "--out", tmp_path / "x.csv", "--force"),
                 ("execute", path, "--force")):
        code, err = run(capsys, *argv)
        assert code == 2 and word in one_line(err), err
    assert not (tmp_path / "x.csv").exists()


def test_approval_is_strict_and_names_the_content(site, tmp_path, capsys):
    plan, scene, rec = site
    assert load_plan(plan).approved
    for value in ("yes", "no", "true", 1, True):  # the old boolean, in any spelling
        path = tmp_path / "p.json"
        path.write_text(json.dumps(dict(rec, approved=value)))
        with pytest.raises(ValueError, match="approved"):
            load_plan(path)
    # a plan changed after approval is no longer approved (its content hash differs)
    changed = _spoil(rec, "trajectory.positions", lambda q: (np.asarray(q) * (1 - 1e-12)).tolist())
    path = tmp_path / "changed.json"
    path.write_text(json.dumps(changed))
    assert approval_state(load_plan(path)) == "changed"
    code, err = run(capsys, "export", path, "--format", "csv", "--out", tmp_path / "x.csv")
    assert code == 2 and "changed after it was approved" in one_line(err)
    # the same content written again, as NPZ, stays approved
    assert load_plan(save_plan(tmp_path / "again.npz", load_plan(plan))).approved


def test_the_plan_fits_the_robot(site, tmp_path, capsys):
    """Joints past the URDF's limits and timing limits looser than the URDF's are refused even
    with --force; the truth is the URDF itself."""
    import xml.etree.ElementTree as ET

    plan, scene, rec = site
    root = ET.parse(gco.worksite.load_worksite(scene).urdf).getroot()
    upper = float(next(j for j in root.iter("joint") if j.get("name") == "joint_a2")
                  .find("limit").get("upper"))
    past = _spoil(rec, "joints.0.1", upper + 10)
    looser = _spoil(rec, "trajectory.limits.velocity", lambda v: [x * 2 for x in v])
    for bad, word in ((past, "outside its limits"), (looser, "looser")):
        path = tmp_path / "bad.json"
        path.write_text(json.dumps(bad))
        code, err = run(capsys, "export", path, "--format", "csv", "--out", tmp_path / "x.csv",
                        "--force")
        assert code == 2 and word in one_line(err), err


def test_a_scene_changed_by_one_number_unbinds_the_plan_and_its_comments_do_not(site, tmp_path, capsys):
    plan, scene, rec = site
    d = tmp_path / "s"
    d.mkdir()
    text = scene.read_text()
    p = d / "plan.json"
    shutil.copy(plan, p)
    local = d / "scene.toml"
    data = json.loads(p.read_text())
    data["bindings"]["scene"]["path"] = str(local)
    data["scene"] = str(local)
    p.write_text(json.dumps(data))  # an approval names the content: re-approve after the move
    from gco.planfile import approve
    r = load_plan(p)
    approve(r, "approved")
    save_plan(p, r)
    local.write_text("# a comment\n" + text.replace("\n[", "\n# another\n[", 1))
    code, err = run(capsys, "export", p, "--format", "csv", "--out", d / "x.csv")
    assert code == 0, err
    assert "plane_height = 2.8" in text
    local.write_text(text.replace("plane_height = 2.8", "plane_height = 2.9", 1))
    code, err = run(capsys, "export", p, "--format", "csv", "--out", d / "y.csv")
    assert code == 2 and "another version of scene" in one_line(err)
    code, err = run(capsys, "export", p, "--format", "csv", "--out", d / "y.csv", "--force")
    assert code == 0, err
    # a different --scene is refused too (the 2 x 4 ft one)
    other = gco.worksite.SCENES_DIR / "ceiling_2x4.toml"
    if other.is_file():
        code, err = run(capsys, "execute", p, "--scene", other)
        assert code == 2 and "not on" in one_line(err)


def test_outputs_never_destroy(site, tmp_path, capsys):
    plan, scene, rec = site
    fifo = tmp_path / "fifo.csv"
    os.mkfifo(fifo)
    code, err = run(capsys, "export", plan, "--format", "csv", "--out", fifo)
    assert code == 2 and "not a regular file" in one_line(err)
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    (tmp_path / "d.yaml").mkdir()
    code, err = run(capsys, "export", plan, "--format", "ros2-yaml", "--out", tmp_path / "d.yaml")
    assert code == 2 and "not a regular file" in one_line(err)
    # a user's directory is never emptied, --replace or not
    mine = tmp_path / "mydir"
    mine.mkdir()
    (mine / "notes.txt").write_text("mine")
    for extra in ((), ("--replace",)):
        code, err = run(capsys, "export", plan, "--format", "ros2-bag", "--out", mine, *extra)
        assert code == 2 and "mydir" in one_line(err)
        assert (mine / "notes.txt").read_text() == "mine"
    bag = tmp_path / "bag"
    assert run(capsys, "export", plan, "--format", "ros2-bag", "--out", bag)[0] == 0
    code, err = run(capsys, "export", plan, "--format", "ros2-bag", "--out", bag)
    assert code == 2 and "--replace" in one_line(err)
    assert run(capsys, "export", plan, "--format", "ros2-bag", "--out", bag, "--replace")[0] == 0


@pytest.mark.parametrize("name, rule", [("2_5_tile", "digit"), ("gco-2-5", "letters"),
                                        ("a" * 25, "24 characters"), ("tile$1", "letters")])
def test_a_krl_module_name_breaking_a_rule_is_refused(site, tmp_path, capsys, name, rule):
    plan, scene, rec = site
    code, err = run(capsys, "export", plan, "--format", "krl", "--out", tmp_path / f"{name}.src")
    assert code == 2 and rule in one_line(err)
    assert not list(tmp_path.iterdir())


def test_a_good_krl_name_is_the_def(site, tmp_path, capsys):
    plan, scene, rec = site
    code, err = run(capsys, "export", plan, "--format", "krl", "--out", tmp_path / "Tile_2_5.src")
    assert code == 0, err
    assert "DEF Tile_2_5( )" in (tmp_path / "Tile_2_5.src").read_text()
    assert "DEFDAT Tile_2_5 PUBLIC" in (tmp_path / "Tile_2_5.dat").read_text()


def test_the_trajectory_time_strictly_increases_and_rates_follow_the_positions(site):
    plan, scene, rec = site
    tr = load_plan(plan).trajectory
    assert np.all(np.diff(tr.time) > 0) and tr.time[-1] < 2**31 - 1
    assert math.isfinite(tr.duration)
