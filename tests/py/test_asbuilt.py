"""The as-built tolerance model (gco.asbuilt), the simulated sensing (gco.sensing) and the
asbuilt experiment's cases."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from gco.asbuilt import AsBuilt, Tolerance
from gco.sensing import SPACING, SimulatedLineLaser, measure_cell
from gco.sim import World
from gco.worksite import SCENES_DIR, load_worksite

CELL = (2, 5)


def _scene_with(tmp_path: Path, table: str) -> Path:
    """The default scene with its [tolerance] table replaced (a top-level key goes first)."""
    text = (SCENES_DIR / "ceiling_t24.toml").read_text()
    head, _, rest = text.partition("[tolerance]")
    rest = rest[rest.index("# Obstacles"):]
    head = head.replace('"../urdf/', f'"{SCENES_DIR.parent}/urdf/')
    path = tmp_path / "scene.toml"
    if table.startswith("["):
        path.write_text(head + table + "\n" + rest)
    else:
        path.write_text(table + "\n" + head + rest)
    return path


# --------------------------------------------------------------------------- the TOML table
def test_the_default_scene_has_a_tolerance_table(worksite):
    t = worksite.tolerance
    assert t.grid_offset > 0 and t.tee_offset > 0 and t.plane_height > 0
    assert t.tee_twist == pytest.approx(math.radians(0.3))  # degrees in the file


def test_a_scene_without_the_table_is_built_to_the_drawing():
    ws = load_worksite(SCENES_DIR / "duct_over_cell.toml")
    assert ws.tolerance.is_zero


@pytest.mark.parametrize("table, message", [
    ("[tolerance]\ntee_ofset = 0.001", "unknown key 'tolerance.tee_ofset'"),
    ("[tolerance]\ntee_offset = -0.001", "tolerance.tee_offset"),
    ("[tolerance]\nplane_height = nan", "tolerance.plane_height"),
    ("[tolerance]\nseed = 1.5", "tolerance.seed"),
    ("tolerance = 3", "'tolerance' must be a table"),
])
def test_bad_tolerance_tables_name_the_key(tmp_path, table, message):
    with pytest.raises(ValueError, match=message):
        load_worksite(_scene_with(tmp_path, table))


def test_a_level_scales_the_installation_not_the_parts(worksite):
    base = worksite.tolerance
    t = base.at_level(0.005)
    assert t.tee_position == pytest.approx(0.005)
    f = t.grid_offset / base.grid_offset
    assert t.plane_height == pytest.approx(base.plane_height * f)
    assert t.grid_rotation == pytest.approx(base.grid_rotation * f)
    assert (t.tee_offset, t.tee_twist, t.tile_size) == (base.tee_offset, base.tee_twist,
                                                        base.tile_size)
    assert base.at_level(0.0).is_zero
    with pytest.raises(ValueError, match="grid_offset"):
        Tolerance(plane_height=0.001).at_level(0.002)
    with pytest.raises(ValueError, match="own offset"):
        base.at_level(base.tee_offset / 2)


# --------------------------------------------------------------------------- the draws
def test_seeded_draws_reproduce_and_keys_differ(worksite):
    a, b = worksite.as_built((7, 2, 5)), worksite.as_built((7, 2, 5))
    c = worksite.as_built((8, 2, 5))
    for f in dataclasses.fields(AsBuilt):
        assert np.array_equal(getattr(a, f.name), getattr(b, f.name)), f.name
    assert not np.array_equal(a.main_offset, c.main_offset)
    other_seed = dataclasses.replace(worksite.tolerance, seed=worksite.tolerance.seed + 1)
    assert not np.array_equal(a.cross_offset, worksite.as_built((7, 2, 5), other_seed).cross_offset)
    # the same key at another level is the same site, only further off
    big = worksite.as_built((7, 2, 5), worksite.tolerance.scaled(3.0))
    assert np.allclose(big.main_offset, 3.0 * a.main_offset)
    assert big.plane_offset == pytest.approx(3.0 * a.plane_offset)


def test_the_zero_tolerance_scene_is_todays_scene_box_for_box(worksite):
    design = worksite.boxes()
    drawn = worksite.boxes(worksite.as_built((3,), Tolerance(seed=5)))
    assert [b[0] for b in drawn] == [b[0] for b in design]
    for (_, s0, p0), (_, s1, p1) in zip(design, drawn):
        assert np.array_equal(s0, s1)
        assert np.allclose(p0, p1, atol=1e-12)
    zero = AsBuilt.design(worksite)
    for cell in [CELL, (0, 0), (6, 6)]:
        assert np.allclose(zero.cell_target(worksite, *cell), worksite.cell_target(*cell)[0],
                           atol=1e-12)


def test_the_spread_of_the_drawn_boxes_matches_the_table(worksite):
    """The sigma of the boxes' own departures, measured on the boxes, against the TOML's
    (loose bounds: 200 sites give 3,200 tee offsets and 400 grid offsets)."""
    t = worksite.tolerance
    design = {n: p for n, _, p in worksite.boxes()}
    tee, grid, dz, yaw = [], [], [], []
    only_tees = dataclasses.replace(t, grid_offset=0.0, grid_rotation=0.0, plane_height=0.0,
                                    tee_twist=0.0)
    for k in range(200):
        for n, _, p in worksite.boxes(worksite.as_built((k,), only_tees)):
            if n.startswith("main_tee_") and n.endswith("_flange"):
                tee.append(p[1] - design[n][1])
            elif n.startswith("cross_tee_") and n.endswith("_flange"):
                tee.append(p[0] - design[n][0])
        site = worksite.as_built((k,))
        grid.extend(site.grid_offset)
        dz.append(site.plane_offset)
        yaw.append(site.grid_rotation)
    assert np.std(tee) == pytest.approx(t.tee_offset, rel=0.1)
    assert abs(np.mean(tee)) < 4 * t.tee_offset / math.sqrt(len(tee))
    assert np.std(grid) == pytest.approx(t.grid_offset, rel=0.2)
    assert np.std(dz) == pytest.approx(t.plane_height, rel=0.25)
    assert np.std(yaw) == pytest.approx(t.grid_rotation, rel=0.25)


def test_a_drawn_cell_is_midway_between_its_moved_tees(worksite):
    site = AsBuilt.rigid(worksite, (0.0, 0.0), 0.0, 0.0)
    site = dataclasses.replace(site, cross_offset=site.cross_offset + np.eye(worksite.cols + 1)[5] * 0.004)
    c = site.cell_center(worksite, *CELL)
    assert c[0] - worksite.cell_center(*CELL)[0] == pytest.approx(0.002)  # its left tee moved
    assert site.opening(worksite, *CELL)[0] == pytest.approx(worksite.opening[0] - 0.004)


# --------------------------------------------------------------------------- sensing
def _measure(worksite, site, **noise):
    with World(worksite, as_built=site) as world:
        est = measure_cell(SimulatedLineLaser(world, **noise), worksite, CELL)
        return est, world.seat(CELL)


def test_sensing_recovers_a_known_cell_offset_exactly_without_noise(worksite):
    site = AsBuilt.rigid(worksite, (0.0042, -0.0031), math.radians(0.2), 0.0025)
    est, seat = _measure(worksite, site, range_noise=0.0, pose_noise=0.0)
    e = est.error(worksite, seat)
    # the beams are SPACING apart on the plane: an edge is bracketed to half of it
    assert abs(e["dx"]) <= SPACING / 2 + 1e-4 and abs(e["dy"]) <= SPACING / 2 + 1e-4
    assert abs(e["dz"]) < 1e-4
    assert abs(e["dyaw"]) < math.radians(0.02)
    # and the design: no offset found where there is none, and the same opening (Bullet's ray
    # test rounds a box's edges by its collision margin: both edges read ~1.5 mm in, the same
    # on every edge, so the opening reads narrow and its centre does not move)
    est0, seat0 = _measure(worksite, AsBuilt.design(worksite), range_noise=0.0, pose_noise=0.0)
    assert est0.error(worksite, seat0)["horizontal"] <= SPACING
    assert est.opening == pytest.approx(est0.opening, abs=SPACING)
    assert est0.opening == pytest.approx(worksite.opening, abs=0.005)


def test_sensing_recovers_a_known_cell_offset_within_the_modelled_noise(worksite):
    site = AsBuilt.rigid(worksite, (-0.0065, 0.0048), math.radians(-0.15), -0.003)
    range_noise, pose_noise = 0.0003, 0.0003
    for seed in range(3):
        est, seat = _measure(worksite, site, range_noise=range_noise, pose_noise=pose_noise,
                             seed=seed)
        e = est.error(worksite, seat)
        # the sensor's own position error moves the estimate with it (4 sigma), plus the
        # beams' spacing and the range noise's share of each edge
        bound = 4 * pose_noise + SPACING
        assert abs(e["dx"]) < bound and abs(e["dy"]) < bound, e
        assert abs(e["dz"]) < 4 * pose_noise + range_noise, e
        assert abs(e["dyaw"]) < math.radians(0.05), e


def test_sensing_sees_a_shrunk_opening(worksite):
    site = AsBuilt.design(worksite)
    moved = site.main_offset.copy()
    moved[CELL[0] + 1] -= 0.003  # the cell's upper main tee 3 mm in: its opening shrinks
    site = dataclasses.replace(site, main_offset=moved)
    est, seat = _measure(worksite, site, range_noise=0.0, pose_noise=0.0)
    est0, _ = _measure(worksite, AsBuilt.design(worksite), range_noise=0.0, pose_noise=0.0)
    assert est.opening[1] - est0.opening[1] == pytest.approx(-0.003, abs=SPACING)
    assert est.opening[0] == pytest.approx(est0.opening[0], abs=SPACING)
    assert est.center[1] == pytest.approx(seat[1], abs=SPACING / 2 + 1e-4)


def test_sensing_from_the_scan_pose_with_the_arm_there(worksite, robot):
    site = worksite.as_built((11, *CELL), worksite.tolerance.at_level(0.005))
    with World(worksite, as_built=site) as world:
        est = measure_cell(SimulatedLineLaser(world, robot, seed=1), worksite, CELL)
        e = est.error(worksite, world.seat(CELL))
    assert e["horizontal"] < 0.0015 and abs(e["dz"]) < 0.0015


def test_an_edge_outside_the_scan_is_an_error(worksite):
    site = AsBuilt.rigid(worksite, (0.08, 0.0), 0.0, 0.0)
    with World(worksite, as_built=site) as world, pytest.raises(RuntimeError, match="edge"):
        measure_cell(SimulatedLineLaser(world, range_noise=0.0, pose_noise=0.0), worksite, CELL)


# --------------------------------------------------------------------------- the experiment
def test_asbuilt_methods_and_sites_are_paired(worksite, skills):
    from gco.experiments.asbuilt import asbuilt_cases, case_site, parse_method

    cases = asbuilt_cases(skills, worksite, (0.0, 5.0), 1, 0, targets=[CELL])
    assert [c.method for c in cases] == ["GCOT@0mm", "GCOT+sensing@0mm", "GCOT@5mm",
                                         "GCOT+sensing@5mm"]
    assert parse_method("GCOT+sensing@10mm") == (10.0, True)
    with pytest.raises(ValueError):
        parse_method("GCOT@5")
    blind, sensed = case_site(worksite, cases[2]), case_site(worksite, cases[3])
    assert np.array_equal(blind.main_offset, sensed.main_offset)
    assert np.all(case_site(worksite, cases[0]).main_offset == 0)


@pytest.mark.slow
def test_the_asbuilt_experiment_runs_and_sensing_fixes_a_far_off_grid(tmp_path):
    from gco.experiments.asbuilt import run_asbuilt

    out = tmp_path / "asbuilt.json"
    data = run_asbuilt(starts=1, levels=(10.0,), targets=[CELL], out=out, quiet=True)
    assert set(data["methods"]) == {"GCOT@10mm", "GCOT+sensing@10mm"}
    assert out.is_file() and out.with_suffix(".png").is_file()
    sensed = [c for c in data["cases"] if c["case"]["method"] == "GCOT+sensing@10mm"]
    assert sensed and all("sensing" in c for c in sensed)
    assert all(c["sensing"]["horizontal"] < 0.002 for c in sensed)
    assert data["skipped_cells"] == {"count": 0, "cells": []}


def test_a_reused_context_builds_each_case_its_own_site(worksite):
    from gco.experiments.records import Case
    from gco.experiments.runner import Settings, context

    case = Case(0, "GCOT@10mm", (3, 5), CELL, np.zeros(7), 0)
    far = AsBuilt.rigid(worksite, (0.01, 0.0), 0.0, 0.0)
    ctx = context(case, Settings(), as_built=lambda ws: far)
    assert ctx.world.seat(CELL)[0] == pytest.approx(worksite.cell_target(*CELL)[0][0] + 0.01)
    ctx = context(case, Settings())  # the next case, on the design: no draw left behind
    assert np.allclose(ctx.world.seat(CELL), worksite.cell_target(*CELL)[0])


def test_the_planners_scene_has_the_measured_cell_where_it_was_measured(worksite):
    site = AsBuilt.rigid(worksite, (0.006, -0.004), math.radians(0.1), 0.003)
    est, seat = _measure(worksite, site, range_noise=0.0, pose_noise=0.0)
    measured = est.as_built(worksite)
    # the grid as measured (the design moved and turned as a whole about the drawn cell)
    # seats the tile where the measurement says, which is where the real cell seats it
    assert np.allclose(measured.cell_target(worksite, *CELL), est.seat(worksite), atol=1e-9)
    assert np.allclose(est.seat(worksite)[:3], seat[:3], atol=SPACING)
