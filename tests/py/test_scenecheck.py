"""The scene check (gco check-scene): every [cells] entry reached at its seat with manipulability,
no link in the grid at the seat or at the demonstration start; experiments skip what fails; the
expert says what rejected its draws."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from gco.cli import main
from gco.scenecheck import MIN_MANIPULABILITY, check_scene
from gco.worksite import DEFAULT_SCENE, load_worksite

pytest.importorskip("pybullet")


def _scene(tmp_path: Path, name: str = "scene.toml", **subs: str) -> Path:
    """The default scene with whole lines replaced: key=value (a regex on the line's key)."""
    text = DEFAULT_SCENE.read_text()
    for key, line in subs.items():
        text, n = re.subn(rf"^{key} = .*$", line, text, count=1, flags=re.M)
        assert n == 1, key
    path = tmp_path / name
    path.write_text(text.replace('"../urdf/', f'"{DEFAULT_SCENE.parent.parent}/urdf/'))
    return path


def test_every_cell_of_the_default_scene_passes(worksite, capsys):
    checks = check_scene(worksite)
    assert [c.cell for c in checks] == worksite.demonstration_cells + worksite.target_cells
    assert all(c.ok for c in checks), [str(c) for c in checks if not c.ok]
    assert all(c.manipulability > MIN_MANIPULABILITY for c in checks)
    assert main(["check-scene", str(DEFAULT_SCENE)]) == 0
    out = capsys.readouterr().out
    assert f"{len(checks)} of {len(checks)} cells pass" in out


def test_an_unreachable_cell_is_named_with_why(tmp_path, capsys):
    # (6, 6) is 2.55 m from the a1 axis horizontally and 1.1 m above the shoulder: beyond reach
    path = _scene(tmp_path, targets="targets = [[2, 5], [6, 6]]")
    checks = {c.cell: c for c in check_scene(load_worksite(path))}
    assert checks[(2, 5)].ok
    bad = checks[(6, 6)]
    assert not bad.ok
    assert any("IK fails at the seat" in p for p in bad.problems), bad.problems
    assert main(["check-scene", str(path)]) == 1
    out = capsys.readouterr().out
    assert "target cell (6, 6): IK fails at the seat" in out
    assert "failing: (6, 6)" in out
    # planning for it warns first, with the same words
    main(["plan", "--scene", str(path), "--cell", "6,6", "--out", str(tmp_path / "p.json"),
          "--approve", "yes"])
    assert "warning: target cell (6, 6): IK fails at the seat" in capsys.readouterr().err


def test_a_seat_that_puts_a_link_in_the_grid_is_named(tmp_path):
    # Close to the robot under a low grid, the bent arm's elbow rises into the grid.
    path = _scene(tmp_path, plane_height="plane_height = 2.30",
                  height="height = 3.10", targets="targets = [[3, 4]]")
    (check,) = [c for c in check_scene(load_worksite(path)) if c.cell == (3, 4)]
    assert any(re.match(r"at the seat, link_\d hits (main|cross)_tee_\d+_(flange|web)", p)
               for p in check.problems), check.problems


def test_bad_input_exits_2(tmp_path, capsys):
    assert main(["check-scene", str(tmp_path / "missing.toml")]) == 2
    assert "not found" in capsys.readouterr().err
    path = _scene(tmp_path, demonstration="demonstration = []", targets="targets = []")
    assert main(["check-scene", str(path)]) == 2
    assert "no [cells]" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["check-scene", str(DEFAULT_SCENE), "--min-manipulability", "nan"])
    assert exc.value.code == 2


@pytest.mark.slow
def test_phase2_skips_a_failing_cell_and_counts_it(tmp_path, capsys):
    from gco.experiments import run_experiment

    path = _scene(tmp_path, targets="targets = [[2, 5], [6, 6]]")
    out = tmp_path / "p2.json"
    data = run_experiment("phase2", starts=1, scene_path=path, out=out, methods=["GCOT"],
                          quiet=True)
    err = capsys.readouterr().err
    assert "warning: skipping target cell (6, 6): IK fails at the seat" in err
    written = json.loads(out.read_text())
    assert written["skipped_cells"]["count"] == 1
    assert written["skipped_cells"]["cells"][0]["cell"] == [6, 6]
    assert [c["case"]["target_cell"] for c in data["cases"]] == [[2, 5]]
    choice = data["cases"][0]["case"]["skill_choice"]
    assert choice["skill_cell"] == [3, 5] and choice["target"] == [2, 5]


def test_the_rejection_summary_counts_reasons_and_waypoints():
    from gco.expert import Attempt, rejection_summary

    a = [Attempt(None, "fcl_robot", "link_3 hits cross_tee_4_flange at waypoint 0")] * 20
    a += [Attempt(None, "fcl_tile", f"tile hits main_tee_3_web at waypoint {w}") for w in (40, 90)]
    a += [Attempt(None, "ik", "IK MaxIterations at waypoint 7"), Attempt(None, "kept", "x")]
    text = rejection_summary(a)
    assert text.startswith("link_3 hits cross_tee_4_flange at waypoint 0 in 20 of 23 draws; ")
    assert "tile hits main_tee_3_web at waypoints 40-90 in 2 of 23 draws" in text
    assert "IK MaxIterations at waypoint 7 in 1 of 23 draws" in text
    assert rejection_summary(a, most=2).endswith("; 1 other reason")
    assert rejection_summary([]) == "no draw was tried"


def test_the_expert_says_what_rejected_its_draws_under_a_low_grid(tmp_path):
    """Issue 13: a grid at 2.60 m (base unchanged): every draw for (3, 5) is rejected, and the
    message says by what. The scene check names the same cell beforehand."""
    from gco.expert import DemonstrationFailed, VerifiedExpert, expert_rng

    ws = load_worksite(_scene(tmp_path, plane_height="plane_height = 2.60"))
    (check,) = check_scene(ws, cells=[(3, 5)])
    assert any(re.match(r"(at the demonstration start|on the demonstration's approach "
                        r"\(waypoint \d+ of \d+\)), link_\d hits cross_tee_\d+", p)
               for p in check.problems), check.problems
    expert = VerifiedExpert(ws)
    try:
        with pytest.raises(DemonstrationFailed) as exc:
            expert.demonstrate((3, 5), expert_rng(0, (3, 5)), max_attempts=25)
    finally:
        expert.world.close()
    msg = str(exc.value)
    assert msg.startswith("no verified demonstration for cell (3, 5) in 25 draws: "), msg
    m = re.search(r": (link_\d|tile) hits (\w+) at waypoints? [\d-]+ in (\d+) of 25 draws", msg)
    assert m, msg
    # the most frequent reason comes first and its count is what the attempts recorded
    assert sum(a.detail.startswith(f"{m.group(1)} hits {m.group(2)} ")
               for a in expert.attempts) == int(m.group(3))


@pytest.mark.slow
def test_a_moved_and_turned_base_runs_phase2_or_skips_cleanly(tmp_path, capsys):
    """Issue 13's base at (0.4, 0.3) m, yaw 30 degrees, with the default cells: no error mid-run;
    every target either has its cases (with the skill choice recorded) or is skipped with why."""
    from gco.experiments import run_experiment

    path = _scene(tmp_path, base_position="base_position = [0.4, 0.3, 0.60]",
                  base_yaw="base_yaw = 30.0")
    ws = load_worksite(path)
    data = run_experiment("phase2", starts=1, scene_path=path, methods=["GCOT"], quiet=True)
    skipped = {tuple(c["cell"]): c["problems"] for c in data["skipped_cells"]["cells"]}
    assert data["skipped_cells"]["count"] == len(skipped)
    assert all(skipped.values())
    run = {tuple(c["case"]["target_cell"]): c["case"]["skill_choice"] for c in data["cases"]}
    assert set(run) | set(skipped) == set(ws.target_cells) and not set(run) & set(skipped)
    for cell, choice in run.items():
        assert tuple(choice["skill_cell"]) == ws.skill_choice(*cell).cell
    err = capsys.readouterr().err
    for cell in skipped:
        assert f"warning: skipping target cell {cell}" in err
