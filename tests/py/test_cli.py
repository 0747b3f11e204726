"""The gco command: --help of every subcommand, bad arguments, plan files, exit codes."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
ENV = dict(os.environ, PYTHONPATH=str(ROOT / "python"))
SUBCOMMANDS = ("generate-demos", "record", "plan", "preview", "review", "execute", "export",
               "experiment", "demo", "check-scene")


def gco(*args, stdin=None, timeout=120):
    return subprocess.run([sys.executable, "-m", "gco.cli", *map(str, args)], env=ENV,
                          capture_output=True, text=True, input=stdin, timeout=timeout)


@pytest.mark.parametrize("sub", SUBCOMMANDS)
def test_help_of_every_subcommand(sub):
    r = gco(sub, "--help")
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith(f"usage: gco {sub}")


def test_top_level_help_lists_every_subcommand():
    r = gco("--help")
    assert r.returncode == 0
    for sub in SUBCOMMANDS:
        assert sub in r.stdout


@pytest.mark.parametrize("args, message", [
    (("plan", "--out", "x.json"), "--cell"),
    (("plan", "--cell", "9,9", "--out", "x.json"), "outside"),
    (("plan", "--cell", "2;5", "--out", "x.json"), "ROW,COL"),
    (("plan", "--cell", "2,5", "--out", "x.txt"), ".json or .npz"),
    (("plan", "--cell", "2,5", "--out", "x.json", "--shift-ratio", "1.5"), "shift-ratio"),
    (("plan", "--cell", "2,5", "--out", "x.json", "--start", "1,2"), "3 or 7"),
    (("plan", "--cell", "2,5", "--out", "x.json", "--start", "1,2,3,0,0,0,2"), "unit"),
    (("plan", "--cell", "3,5", "--out", "x.json", "--scene", "nope.toml"), "not found"),
    (("plan", "--cell", "2,5", "--out", "x.json", "--refine", "--demonstrator", "file"),
     "--corrections"),
    (("execute", "missing.json"), "not found"),
    (("preview", "missing.npz"), "not found"),
    (("experiment", "hitl", "--methods", "GC"), "--methods"),
    (("experiment", "nope"), "invalid choice"),
    (("experiment", "hitl", "--jobs", "0"), "--jobs"),
])
def test_bad_arguments_exit_non_zero_with_a_message(tmp_path, args, message):
    r = subprocess.run([sys.executable, "-m", "gco.cli", *args], env=ENV, capture_output=True,
                       text=True, cwd=tmp_path, timeout=120)
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert message in r.stderr
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "x.json").exists()


def test_execute_rejects_a_foreign_file(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"joints": [[0] * 6] * 3}))
    r = gco("execute", bad)
    assert r.returncode == 2 and "not a gco plan file" in r.stderr
    bad.write_text("{not json")
    r = gco("execute", bad)
    assert r.returncode == 2 and "not a readable plan file" in r.stderr


@pytest.mark.slow
def test_plan_round_trip_and_execute_exit_codes(tmp_path):
    from gco.planfile import load_plan

    js, npz = tmp_path / "p.json", tmp_path / "p.npz"
    r = gco("plan", "--cell", "2,5", "--out", js, "--approve", "yes", "--seed", "1")
    assert r.returncode == 0, r.stderr
    assert "Ok" in r.stdout and f"wrote {js}" in r.stdout
    r = gco("plan", "--cell", "2,5", "--out", npz, "--approve", "yes", "--seed", "1")
    assert r.returncode == 0, r.stderr
    a, b = load_plan(js), load_plan(npz)
    assert a.joints.shape == b.joints.shape and a.joints.shape[1] == 6
    np.testing.assert_array_equal(a.joints, b.joints)  # the same seed, the same plan
    np.testing.assert_array_equal(a.poses, b.poses)
    np.testing.assert_array_equal(a.trajectory.velocities, b.trajectory.velocities)
    assert a.cell == b.cell == (2, 5) and a.approved and b.approved
    # the plan file's joints reproduce its own tool poses (independent FK)
    from gco.worksite import load_worksite

    robot = load_worksite().robot()
    for i in (0, len(a.joints) // 2, len(a.joints) - 1):
        fk = np.asarray(robot.forward_kinematics(a.joints[i]))
        np.testing.assert_allclose(fk[:3], a.poses[i][:3], atol=2e-3)
    r = gco("execute", npz)
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.startswith("outcome: success")
    assert f"{a.trajectory.duration:.2f} s" in r.stdout  # played as exported


@pytest.mark.slow
def test_plan_ask_defaults_to_no_and_execute_refuses(tmp_path):
    out = tmp_path / "p.json"
    r = gco("plan", "--cell", "2,5", "--out", out, "--approve", "ask", "--preview-dir",
            tmp_path / "pv", stdin="\n")
    assert r.returncode == 1
    assert "[y/N]" in r.stdout and "approved: no" in r.stdout
    assert (tmp_path / "pv" / "preview_strip.png").is_file()
    assert json.loads(out.read_text())["approval"]["decision"] == "rejected"
    r = gco("execute", out)
    assert r.returncode == 2 and "was rejected" in r.stderr


@pytest.mark.slow
def test_colliding_plan_is_not_approved_and_fails_when_forced(tmp_path):
    out = tmp_path / "p.json"
    r = gco("plan", "--cell", "2,5", "--out", out, "--approve", "yes", "--scene",
            ROOT / "assets" / "scenes" / "cable_tray.toml")
    assert r.returncode == 1
    assert "cable_tray" in r.stdout
    rec = json.loads(out.read_text())
    assert rec["status"] == "Collision" and "approval" not in rec
    r = gco("execute", out, "--force")
    assert r.returncode == 1 and "outcome: collided" in r.stdout


@pytest.mark.slow
def test_an_approver_that_raises_leaves_no_file(tmp_path, monkeypatch, capsys):
    from gco import approval, cli

    def boom(*a, **k):
        raise RuntimeError("approver crashed")

    monkeypatch.setattr(approval, "ask_terminal", boom)
    out = tmp_path / "p.json"
    rc = cli.main(["plan", "--cell", "2,5", "--out", str(out), "--approve", "ask",
                   "--preview-dir", str(tmp_path / "pv")])
    assert rc == 1
    assert "approver crashed" in capsys.readouterr().err
    assert not out.exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".p.json")]


def test_save_plan_is_atomic(tmp_path):
    from gco.planfile import PlanRecord, save_plan

    from gco.planfile import from_dict
    from plans import minimal_plan_dict

    out = tmp_path / "p.json"
    rec = from_dict(minimal_plan_dict())
    save_plan(out, rec)
    before = out.read_bytes()
    rec.refinement = {"bad": object()}
    with pytest.raises(TypeError):
        save_plan(out, rec)
    assert out.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.json"]


def test_malformed_plan_files_exit_2_with_a_message(tmp_path, capsys):
    import json

    from gco import cli
    from plans import JOINTS, minimal_plan_dict

    for change, word in (({"cell": None}, "cell"), ({"cell": [2]}, "cell"),
                         ({"cell": [2.0, 5]}, "cell"), ({"scene": None}, "scene"),
                         ({"cylinder_positions": [[[0.0, 0.0, 0.0]]] * 2,
                           "cylinder_minimum_radius": 1e-3}, "cylinder_positions"),
                         ({"cylinder_positions": [[[0.0, 0.0, 0.0]]] * 3}, "cylinder_positions"),
                         ({"cylinder_minimum_radius": True,
                           "cylinder_positions": [[[0.0, 0.0, 0.0]] * 2] * 3}, "cylinder_minimum_radius"),
                         ({"poses": None}, "poses"), ({"critical_indices": [5]}, "critical_indices"),
                         ({"insertion": None}, "insertion"), ({"insertion": 1.0}, "insertion"),
                         ({"method": "GCOT\nDECL INT X=1"}, "method"),
                         ({"joint_names": ["joint_a1, joint_x"] + JOINTS[1:]}, "joint_names"),
                         ({"joint_names": [JOINTS[0]] * 6}, "joint_names"),
                         ({"approval": {"decision": "no", "plan_sha256": "0" * 64,
                                        "time": "2026-01-01T00:00:00+00:00"}}, "approval"),
                         ({"approved": "no"}, "approved"), ({"scene": "a\nb"}, "scene")):
        bad = minimal_plan_dict()
        bad.update(change)  # None: null in the file
        path = tmp_path / "bad.json"
        path.write_text(json.dumps(bad))
        assert cli.main(["execute", str(path), "--force"]) == 2, change
        err = capsys.readouterr().err
        assert word in err and len(err.strip().splitlines()) == 1, (change, err)


def test_gui_without_a_display_is_an_error_not_a_dead_process(monkeypatch):
    from gco.sim import World
    from gco.worksite import load_worksite

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(RuntimeError, match="display"):
        World(load_worksite(), gui=True)


def test_results_json_is_strict(tmp_path):
    import json

    from gco.atomic import write_json

    out = tmp_path / "r.json"
    write_json(out, {"vd": float("nan"), "q": np.array([1.0, np.inf]), "n": np.int64(3)})
    assert json.loads(out.read_text(), parse_constant=lambda c: pytest.fail(c)) == {
        "vd": None, "q": [1.0, None], "n": 3}


@pytest.mark.slow
@pytest.mark.parametrize("flag, follow", ((None, True), ("--no-follow-guide", False)))
def test_plan_records_how_refinement_follows_the_guide(tmp_path, flag, follow):
    out = tmp_path / "p.json"
    r = gco("plan", "--cell", "2,5", "--out", out, "--approve", "yes", "--refine",
            "--demonstrator", "expert", *([flag] if flag else []))
    assert r.returncode == 0, r.stderr
    assert json.loads(out.read_text())["refinement"]["follow_guide"] is follow
