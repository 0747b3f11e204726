"""The scene check (gco check-scene): every [cells] entry reached at its seat with manipulability,
no link in the grid at the seat or at the demonstration start, no building-services obstacle at
the seat or on its column (one on the expert's way in is a note); experiments skip what fails;
the expert says what rejected its draws."""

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


# --- building-services obstacles (issue 21 item 7) ----------------------------------------
def _with_obstacle(tmp_path: Path, name: str, size, position, base: Path = DEFAULT_SCENE) -> Path:
    """A bundled scene with one more [[obstacles]] box, written to tmp."""
    text = base.read_text().replace('"../urdf/', f'"{DEFAULT_SCENE.parent.parent}/urdf/')
    size, position = [float(v) for v in size], [float(v) for v in position]
    text += f'\n[[obstacles]]\nname = "{name}"\nsize = {list(size)}\nposition = {list(position)}\n'
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return path


def test_a_box_through_a_seat_fails_that_cell_naming_it(tmp_path, capsys):
    """A sprinkler head dropped through the seat of (2, 5): today's gco plan would report
    "tile hits sprinkler_head" only after planning; the check names it first."""
    ws = load_worksite(_with_obstacle(tmp_path, "sprinkler_head", [0.05, 0.05, 0.12],
                                      [1.2, -0.6, 2.85]))
    assert tuple(ws.cell_center(2, 5)[:2]) == pytest.approx((1.2, -0.6))
    checks = {c.cell: c for c in check_scene(ws)}
    bad = checks[(2, 5)]
    assert bad.problems == ["at the seat, the tile hits sprinkler_head (or comes within 5 mm of "
                            "it, the margin plans keep)"], bad.problems
    assert all(c.ok for cell, c in checks.items() if cell != (2, 5))
    assert main(["check-scene", str(ws.path)]) == 1
    out = capsys.readouterr().out
    assert "target cell (2, 5): at the seat, the tile hits sprinkler_head" in out
    assert "failing: (2, 5)" in out


@pytest.mark.parametrize("position, size, where", [
    ([1.2, -0.6, 2.60], [0.05, 0.05, 0.05], "below the seat"),  # in the opening's column
    ([1.2, -0.6, 2.865], [0.05, 0.05, 0.02], "above the seat"),  # where it is levelled
])
def test_a_box_on_the_seats_column_fails_the_cell(tmp_path, position, size, where):
    ws = load_worksite(_with_obstacle(tmp_path, "box", size, position))
    (check,) = check_scene(ws, cells=[(2, 5)])
    assert len(check.problems) == 1 and check.problems[0].startswith(where), check.problems
    assert "the tile hits box" in check.problems[0]


def test_a_box_elsewhere_in_the_plenum_passes(tmp_path, capsys):
    # over cell (5, 1), far from every listed cell and every way in
    far = load_worksite(_with_obstacle(tmp_path, "duct_far", [0.3, 0.3, 0.3], [-1.5, 1.2, 3.3]))
    assert all(c.ok and not c.notes for c in check_scene(far))
    # beside the seat, 6 mm from the seated tile's side: 1 mm outside the 5 mm margin
    half = far.tile_size[0] / 2
    near = load_worksite(_with_obstacle(tmp_path, "rod", [0.01, 0.01, 0.5],
                                        [1.2 + half + 0.006 + 0.005, -0.6, 3.2]))
    (check,) = check_scene(near, cells=[(2, 5)])
    assert not any("seat" in p for p in check.problems), check.problems
    assert main(["check-scene", str(far.path)]) == 0


def test_an_obstacle_on_the_experts_way_in_is_a_note_not_a_failure():
    """The obstacle scenes of gco experiment hitl are made so that plans meet their obstacle:
    going round it is refinement's job, so the cell passes, with a note."""
    from gco.worksite import SCENES_DIR

    ws = load_worksite(SCENES_DIR / "cable_tray.toml")
    (check,) = check_scene(ws, cells=[(2, 5)])
    assert check.ok, check.problems
    assert check.notes and "meets cable_tray" in check.notes[0]
    assert "; note: the expert's typical demonstration meets cable_tray" in str(check)
    assert check.as_dict()["notes"] == check.notes


def test_a_warning_while_checking_is_the_cells_problem(worksite, monkeypatch, capfd):
    import gco.expert

    real = gco.expert.Expert.nominal_path

    def noisy(self, *args, **kwargs):
        np.float64(1e308) * 10.0  # numpy warns: overflow
        return real(self, *args, **kwargs)

    monkeypatch.setattr(gco.expert.Expert, "nominal_path", noisy)
    (check,) = check_scene(worksite, cells=[(2, 5)])
    assert check.problems == ["RuntimeWarning while checking the cell: overflow encountered "
                              "in scalar multiply"], check.problems
    assert capfd.readouterr().err == ""


@pytest.mark.slow
def test_the_reach_map_of_the_whole_grid(capsys):
    """Every cell once: the scene's cells where the scene lists them, the cell over the a1 axis
    (3, 3) unreachable (the shoulder singularity the scene's comments place there), the far
    corners beyond the arm's 2.92 m reach."""
    from gco.cli import main
    from gco.worksite import DEFAULT_SCENE, load_worksite

    ws = load_worksite()
    assert main(["check-scene", str(DEFAULT_SCENE), "--all-cells"]) == 0
    out = capsys.readouterr().out.splitlines()
    rows = {int(ln.split()[0]): ln.split()[1] for ln in out if re.match(r"^\s+\d+ [oxDTdt]+$", ln)}
    assert sorted(rows) == list(range(ws.rows)) and all(len(r) == ws.cols for r in rows.values())
    for r, c in ws.demonstration_cells:
        assert rows[r][c] == "D"
    for r, c in ws.target_cells:
        assert rows[r][c] == "T"
    assert rows[3][3] == "x" and rows[0][0] == "x" and rows[6][6] == "x"
    assert out[-1].endswith(f"of {ws.rows * ws.cols} cells reachable")
