"""Demonstration files: round trips, validation naming the row, atomic writes, the bundled set."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import gco
from gco import demos
from gco.worksite import load_worksite

DATA = Path(__file__).resolve().parents[2] / "data" / "demos"


def _random_demo(rng, n=50):
    t = np.cumsum(rng.uniform(0.001, 0.05, n))
    p = rng.normal(size=(n, 3))
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return t, p, q


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_csv_round_trip_is_exact(tmp_path, seed):
    t, p, q = _random_demo(np.random.default_rng(seed))
    path = tmp_path / "d.csv"
    demos.save_csv(path, (t, p, q))
    d = demos.load_csv(path)
    assert isinstance(d, gco.Demonstration)
    assert np.array_equal(d.time, t) and np.array_equal(d.positions, p)
    assert np.array_equal(d.orientations, q)
    assert path.read_text().splitlines()[:2] == ["# frame: tcp", "t,x,y,z,qx,qy,qz,qw"]
    demos.save_csv(tmp_path / "e.csv", d)  # a Demonstration saves the same bytes
    assert (tmp_path / "e.csv").read_bytes() == path.read_bytes()


def test_csv_frame_line(tmp_path):
    """No frame line: read as the tcp; another frame: refused; rows keep their file lines."""
    t, p, q = _random_demo(np.random.default_rng(3))
    text = demos.csv_text(t, p, q)
    bare = tmp_path / "bare.csv"
    bare.write_text(text.split("\n", 1)[1])
    assert np.array_equal(demos.load_csv(bare).positions, p)
    flange = tmp_path / "flange.csv"
    flange.write_text(text.replace("# frame: tcp", "# frame: tool0"))
    with pytest.raises(ValueError, match="tool0"):
        demos.load_csv(flange)
    bad = tmp_path / "bad.csv"
    lines = text.splitlines()
    lines[4] = lines[4].replace(",", ",x", 1)
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match="row 5:"):
        demos.load_csv(bad)


def test_bundle_round_trip_and_determinism(tmp_path):
    rng = np.random.default_rng(3)
    ds = [_random_demo(rng, n) for n in (10, 20, 30)]
    cells = [(1, 2), (1, 2), (4, 0)]
    demos.save_bundle(tmp_path / "b.npz", ds, cells, ["a", "b", "c"], scene="s.toml", seed=9)
    b = demos.load_bundle(tmp_path / "b.npz")
    assert b.names == ["a", "b", "c"] and b.cells == cells and b.seed == 9 and b.scene == "s.toml"
    for (t, p, q), d in zip(ds, b.demonstrations):
        assert np.array_equal(d.time, t) and np.array_equal(d.positions, p)
        assert np.array_equal(d.orientations, q)
    assert len(b.for_cell((1, 2))) == 2 and b.target_cells == [(1, 2), (4, 0)]
    assert demos.bundle_bytes(ds, cells, ["a", "b", "c"]) == demos.bundle_bytes(ds, cells, ["a", "b", "c"])


HEADER = "t,x,y,z,qx,qy,qz,qw\n"
GOOD = "0.0,0,0,0,0,0,0,1\n0.1,0,0,0,0,0,0,1\n0.2,0,0,0,0,0,0,1\n"


@pytest.mark.parametrize("text,match", [
    ("t,x,y,z,qx,qy,qw\n0,0,0,0,0,0,1\n1,0,0,0,0,0,1\n", "missing column.*qz"),
    (HEADER + "0.0,0,0,0,0,0,0,1\n0.1,0,nan,0,0,0,0,1\n", "row 3.*'y'.*not finite"),
    (HEADER + GOOD + "0.15,0,0,0,0,0,0,1\n", "row 5.*time.*does not increase"),
    (HEADER + "0.0,0,0,0,0,0,0,1\n0.1,0,0,abc,0,0,0,1\n", "row 3.*'z'.*not a number"),
    (HEADER + "0.0,0,0,0,0,0,0,1\n0.1,0,0,0,0,0,0.5,1\n", "row 3.*quaternion"),
    (HEADER + "0.0,0,0,0,0,0,0,1\n0.1,0,0\n", "row 3"),
    (HEADER + "0.0,0,0,0,0,0,0,1\n", "at least 2"),
    ("", "empty"),
    (HEADER + "0.0,0,0,inf,0,0,0,1\n0.1,0,0,0,0,0,0,1\n", "row 2.*'z'"),
])
def test_corrupt_csv_raises_value_error_naming_the_row(tmp_path, text, match):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ValueError, match=match):
        demos.load_csv(path)


def test_corrupt_bundle(tmp_path):
    rng = np.random.default_rng(4)
    t, p, q = _random_demo(rng, 10)
    path = tmp_path / "b.npz"
    demos.save_bundle(path, [(t, p, q)], [(0, 0)], ["only"])
    z = dict(np.load(path))
    z["time"] = z["time"].copy()
    z["time"][4] = z["time"][3]
    np.savez(tmp_path / "c.npz", **z)
    with pytest.raises(ValueError, match="'only'.*row 4.*does not increase"):
        demos.load_bundle(tmp_path / "c.npz")
    del z["positions"]
    np.savez(tmp_path / "d.npz", **z)
    with pytest.raises(ValueError, match="missing member.*positions"):
        demos.load_bundle(tmp_path / "d.npz")
    (tmp_path / "e.npz").write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="not an NPZ"):
        demos.load_bundle(tmp_path / "e.npz")


def test_writes_are_atomic(tmp_path, monkeypatch):
    rng = np.random.default_rng(5)
    path = tmp_path / "d.csv"
    demos.save_csv(path, _random_demo(rng))
    before = path.read_bytes()

    def boom(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError):
        demos.save_csv(path, _random_demo(rng))
    assert path.read_bytes() == before          # the old file is untouched
    assert sorted(os.listdir(tmp_path)) == ["d.csv"]  # and no temporary file is left


def test_bundled_set_is_three_cells_by_four_and_ends_seated():
    ws = load_worksite()
    b = demos.load_bundle(DATA / "demos.npz")
    assert len(b.demonstrations) == 12
    assert b.target_cells == [tuple(c) for c in ws.demonstration_cells]
    for cell in b.target_cells:
        ds = b.for_cell(cell)
        assert len(ds) == 4
        _, tool = ws.cell_target(*cell)
        for d in ds:
            # Where the worker let go (the typical human): between the webs, so within their
            # clearance horizontally, on or above the flanges, plus the tracker's noise (<= 1 mm
            # sigma, 4 sigma allowed).
            end = np.asarray(d.positions[-1]) - tool[:3]
            clearance = (ws.module - ws.web_thickness - ws.tile_size[:2]) / 2.0
            assert np.all(np.abs(end[:2]) <= clearance + 4e-3), end
            assert -4e-3 <= end[2] <= 10e-3, end
            # starts level, under the grid, tile top at least 0.25 m below the grid plane
            assert d.positions[0][2] < ws.plane_height - 0.25
            assert abs(d.orientations[0] @ [0, 0, 0, 1]) > np.cos(np.radians(10) / 2)
        # four different demonstrations, not copies, and they do not end on one pose
        assert len({round(float(d.time[-1]), 3) for d in ds}) == 4
        assert len({tuple(np.round(np.asarray(d.positions[-1]), 6)) for d in ds}) == 4
    for name, d in zip(b.names, b.demonstrations):  # the CSVs hold the same data
        c = demos.load_csv(DATA / f"{name}.csv")
        assert np.array_equal(c.positions, d.positions) and np.array_equal(c.time, d.time)


@pytest.mark.slow
def test_bundled_set_is_reproducible_from_its_seed(tmp_path):
    """gco generate-demos is byte-for-byte reproducible: regenerate the first cell's first
    demonstration (the expert's stream for that cell starts the same) and compare the CSV."""
    from gco.expert import generate_demos

    ws = load_worksite()
    b = demos.load_bundle(DATA / "demos.npz")
    cell = b.target_cells[0]
    for human, data in (("typical", DATA), ("ideal", DATA.with_name("demos_ideal"))):
        ds, cells, names = generate_demos(ws, b.seed, cells=[cell], per_cell=1,
                                          log=lambda *_: None, human=human)
        d = ds[0]
        assert demos.csv_text(d.time, d.positions, d.orientations).encode() == \
            (data / f"{b.names[0]}.csv").read_bytes(), human


def test_corrupt_row_is_named_by_its_file_line_even_after_blank_lines(tmp_path):
    from gco.demos import load_csv

    path = tmp_path / "d.csv"
    rows = ["t,x,y,z,qx,qy,qz,qw", "0,0,0,0,0,0,0,1", "", "", "1,0,0,0,0,0,0,1",
            "2,nan,0,0,0,0,0,1"]
    path.write_text("\n".join(rows) + "\n")
    with pytest.raises(ValueError, match="row 6: column 'x'"):
        load_csv(path)
