"""Imperfect demonstrations end to end: CSV directories as bundles, the whole-bundle swap, the
human model's perturbations, and a noisy set with an outlier learnt, planned and executed."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import gco
from gco import demos, human

IDEAL = Path(__file__).resolve().parents[2] / "data" / "demos_ideal"


def _ideal(cell=(3, 5)):
    return demos.load_bundle(IDEAL / "demos.npz").for_cell(cell)


def _write(directory: Path, cell, ds, frame_line: bool = True) -> list[Path]:
    """CSVs as a user leaves them: with the writer's ``# frame:`` line, or (frame_line False,
    for all but the first) without one, which reads as the tcp."""
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for k, d in enumerate(ds):
        p = directory / f"cell_{cell[0]}_{cell[1]}_demo_{k}.csv"
        text = demos.csv_text(d.time, d.positions, d.orientations)
        if not frame_line and k > 0:
            text = text.split("\n", 1)[1]
        p.write_text(text)
        paths.append(p)
    return paths


def test_a_csv_directory_is_a_bundle_and_its_npz_a_cache(tmp_path):
    ds = _ideal()
    paths = _write(tmp_path, (3, 5), ds, frame_line=False)
    got = demos.load_demonstrations(tmp_path)
    assert list(got) == [(3, 5)] and len(got[(3, 5)]) == 4
    np.testing.assert_array_equal(got[(3, 5)][0].positions, ds[0].positions)
    cache = tmp_path / "demos.npz"
    assert cache.is_file()  # built from the CSVs
    # An edited CSV (newer than the cache) is what is read, and the cache follows it.
    edited = np.asarray(ds[1].positions).copy()
    edited[:, 0] += 0.01
    paths[1].write_text(demos.csv_text(ds[1].time, edited, ds[1].orientations))
    os.utime(paths[1], ns=(cache.stat().st_mtime_ns + 10**9,) * 2)
    again = demos.load_demonstrations(tmp_path)[(3, 5)]
    np.testing.assert_array_equal(again[1].positions, edited)
    np.testing.assert_array_equal(demos.load_bundle(cache).for_cell((3, 5))[1].positions, edited)


def test_csv_bundle_errors_name_the_file(tmp_path):
    ds = _ideal()
    _write(tmp_path, (3, 5), ds[:3])
    (tmp_path / "my_recording.csv").write_text(demos.csv_text(ds[3].time, ds[3].positions,
                                                              ds[3].orientations))
    with pytest.raises(ValueError, match="my_recording.csv.*cell_<row>_<col>"):
        demos.load_demonstrations(tmp_path)
    (tmp_path / "my_recording.csv").unlink()
    p = tmp_path / "cell_3_5_demo_0.csv"
    p.write_text(p.read_text().replace("# frame: tcp", "# frame: base_link"))
    with pytest.raises(ValueError, match="cell_3_5_demo_0.csv.*base_link"):
        demos.load_demonstrations(tmp_path)


def test_replace_set_swaps_the_whole_bundle(tmp_path):
    ds = _ideal()
    out = tmp_path / "bundle"
    _write(out, (9, 9), ds)  # an old bundle of another cell, plus a README
    (out / "README.md").write_text("kept")
    demos.replace_set(out, ds[:3], [(3, 5)] * 3, [f"cell_3_5_demo_{k}" for k in range(3)])
    names = sorted(p.name for p in out.iterdir())
    assert names == ["README.md", "cell_3_5_demo_0.csv", "cell_3_5_demo_1.csv",
                     "cell_3_5_demo_2.csv", "demos.npz"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bundle"]  # nothing left beside it


def test_human_perturbations_have_their_figures():
    rng = np.random.default_rng(3)
    x = human.band_limited(rng, 5000, 50.0, 1e-3)
    assert np.sqrt(np.mean(np.sum(x**2, axis=1))) == pytest.approx(1e-3)
    f = np.fft.rfftfreq(5000, 1 / 50.0)
    power = np.abs(np.fft.rfft(x[:, 0])) ** 2
    assert power[(f < 0.9) | (f > 6.1)].sum() < 1e-9 * power.sum()  # band-limited
    d = _ideal()[0]
    T, P = np.asarray(d.time), np.column_stack([d.positions, d.orientations])
    noisy = human.tracker_noise(P, 3e-3, 0.0, rng)
    assert np.std(noisy[:, :3] - P[:, :3]) == pytest.approx(3e-3, rel=0.1)
    T2, P2 = human.insert_pauses(T, P, 3, (0.5, 2.0), rng)
    assert len(T2) > len(T) and np.all(np.diff(T2) > 0)
    assert 1.5 - 0.1 <= T2[-1] - T[-1] <= 6.0 + 0.1
    np.testing.assert_array_equal(P2[-1], P[-1])
    with pytest.raises(ValueError, match="unknown human model"):
        human.human_model("perfect")


def _noisy_bundle(tmp_path: Path) -> Path:
    """Every cell: its four ideal demos with 1 mm / 0.5 deg tremor and 2-4 pauses; cell (3, 5)
    also gets a fifth demo, of another cell (an outlier the learning must drop)."""
    rng = np.random.default_rng(2026)
    b = demos.load_bundle(IDEAL / "demos.npz")
    out = tmp_path / "noisy"
    for cell in b.target_cells:
        ds = []
        for d in b.for_cell(cell):
            T = np.asarray(d.time)
            P = np.column_stack([d.positions, d.orientations])
            P[:, :3] += human.band_limited(rng, len(P), 50.0, 1e-3)
            P = human.rotate_by(P, human.band_limited(rng, len(P), 50.0, np.radians(0.5)))
            T, P = human.insert_pauses(T, P, int(rng.integers(2, 5)), (0.5, 2.0), rng)
            ds.append(demos._demonstration(T, P[:, :3], P[:, 3:]))
        if cell == (3, 5):
            ds.append(b.for_cell((5, 3))[0])
        _write(out, cell, ds)
    return out


def test_a_noisy_set_with_an_outlier_is_learnt_planned_and_executed(tmp_path):
    from gco.experiments import run_experiment
    from gco.skill import learn_bundle, preprocess_notes

    bundle = _noisy_bundle(tmp_path)
    skills = learn_bundle(bundle)
    assert list(skills[(3, 5)].report.dropped) == [4]
    assert all(len(s.report.dropped) == 0 for c, s in skills.items() if c != (3, 5))
    notes = preprocess_notes(skills)
    assert any("cell 3,5: demonstration 4 dropped" in n for n in notes), notes
    data = run_experiment("phase1", starts=1, methods=["GCO-near"], bundle_dir=bundle,
                          quiet=True)
    summary = data["methods"]["GCO-near"]
    assert summary["success"] == summary["cases"] == 3, data["cases"]


def test_robustness_sweep_writes_its_table_json_and_plot(tmp_path):
    """One outlier among four (a demo of another cell): the robust steps drop it and succeed;
    the paper's steps average it in and fail (the issue's measurement, here as a test)."""
    import json

    from gco.experiments.robustness import run_robustness

    out = tmp_path / "robustness.json"
    data = run_robustness(starts=1, sweep={"outlier4": ("wrong_cell",)}, methods=("GCO-near",),
                          out=out, quiet=True, work_dir=tmp_path / "bundles")
    robust = data["methods"]["outlier4 wrong_cell GCO-near"]
    raw = data["methods"]["outlier4 wrong_cell GCO-near/raw"]
    assert robust["cases"] == raw["cases"] == 3
    assert robust["success"] == 3 and raw["success"] < 3
    assert json.loads(out.read_text())["cases"][0]["kind"] == "outlier4"
    assert data["skipped_cells"] == {"count": 0, "cells": []}
    assert out.with_suffix(".png").stat().st_size > 5_000
