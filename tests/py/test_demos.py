"""Demonstration files: round trips, validation naming the row, atomic writes, the bundled set."""

from __future__ import annotations

import os
import re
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
    """No frame line: read as the tcp; tool0 (fixed to the tcp): converted, 0.2 m along the
    tool's z; rows keep their file lines."""
    t, p, q = _random_demo(np.random.default_rng(3))
    text = demos.csv_text(t, p, q)
    bare = tmp_path / "bare.csv"
    bare.write_text(text.split("\n", 1)[1])
    assert np.array_equal(demos.load_csv(bare).positions, p)
    flange = tmp_path / "flange.csv"
    flange.write_text(text.replace("# frame: tcp", "# frame: tool0"))
    d = demos.load_csv(flange)
    z = np.stack([2 * (q[:, 0] * q[:, 2] + q[:, 1] * q[:, 3]), 2 * (q[:, 1] * q[:, 2] - q[:, 0] * q[:, 3]),
                  1 - 2 * (q[:, 0] ** 2 + q[:, 1] ** 2)], 1) / np.linalg.norm(q, axis=1, keepdims=True) ** 2
    np.testing.assert_allclose(d.positions, p + 0.2 * z, atol=1e-9)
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
    with pytest.raises(ValueError, match="not a readable NPZ bundle"):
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


# --- issue 26: demonstrations read exactly, bounded resources ---------------------------------
def _two_rows(x: str) -> str:
    return HEADER + "0.0,0,0,0,0,0,0,1\n" + f"0.1,{x},0,0,0,0,0,1\n"


@pytest.mark.parametrize("field,match", [
    ("1_0", "not a number .'1_0'"),          # float() reads 10.0
    ("0x1p3", "not a number .'0x1p3'; a decimal literal"),  # hex (the message says what is)
    ("inf", "not finite .'inf'"),
    ("nan", "not finite .'nan'"),
    ("-Infinity", "not finite"),
    ("", "is empty"),
    ("   ", "is empty"),
    ("\u0661", "not a number"),              # an Arabic-Indic digit: float() reads 1.0
    ("1\u00a0", "not a number"),             # a no-break space: float() strips it
    ("1e", "not a number"),
    ("1.2.3", "not a number"),
])
def test_a_number_is_a_decimal_literal(tmp_path, field, match):
    path = tmp_path / "d.csv"
    path.write_text(_two_rows(field), encoding="utf-8")
    with pytest.raises(ValueError, match=f"d.csv: row 3: column 'x' (is )?{match}"):
        demos.load_csv(path)


@pytest.mark.parametrize("field", [" 1.5 ", "\t-2\t", "+.5", "5.", "1e5", "1.E-3", "-0", "007"])
def test_decimal_literals_read_as_float_reads_them(tmp_path, field):
    path = tmp_path / "d.csv"
    path.write_text(_two_rows(field))
    got = demos.load_csv(path).positions[1][0]
    assert got == float(field.strip()) and np.signbit(got) == np.signbit(float(field.strip()))


def test_the_number_check_is_the_strict_grammar(tmp_path):
    """The core's reading of a field accepts exactly the documented decimal literals (a
    grammar stated here), and reads them as float() does."""
    grammar = re.compile(r"[ \t]*[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?[ \t]*")
    rng = np.random.default_rng(26)
    alphabet = list("0123456789eE+-. \t") + ["_", "x", "n", "i", "\u0661", "\u00a0"]
    path = tmp_path / "f.csv"
    for _ in range(3000):
        s = "".join(rng.choice(alphabet, size=rng.integers(0, 6)))
        path.write_text(f"{HEADER}0,0,0,{s},0,0,0,1\n1,0,0,0,0,0,0,1\n")
        ok = grammar.fullmatch(s) is not None and abs(float(s)) <= 1e12
        try:
            got = demos.load_csv(path).positions[0][2]
            assert ok and got == float(s), repr(s)
        except ValueError:
            assert not ok, repr(s)


@pytest.mark.parametrize("text,match", [
    (HEADER + "0,0,0,0,0,0,0,1\n1,0,0,0,0,0,0,1,5\n", "row 3: 9 fields, expected 8"),
    ("t,x,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0,0,1\n", "x appear more than once"),
    (HEADER + '0,0,0,0,0,0,0,1\n1,"1.0"5,0,0,0,0,0,1\n', "row 3: not CSV"),
    (HEADER + "0,0,0,0,0,0,0,1\n,,,,,,,\n", "row 3: column 't' is empty"),
    (HEADER + "0,0,0,0,0,0,0,1\n1,1e13,0,0,0,0,0,1\n", "row 3: column 'x' is out of range"),
])
def test_malformed_rows_are_refused(tmp_path, text, match):
    path = tmp_path / "d.csv"
    path.write_text(text)
    with pytest.raises(ValueError, match=match):
        demos.load_csv(path)


def test_encoding_bom_and_crlf(tmp_path):
    path = tmp_path / "d.csv"
    body = (HEADER + "0,0,0,0,0,0,0,1\n1,2.5,0,0,0,0,0,1\n").replace("\n", "\r\n")
    path.write_bytes(b"\xef\xbb\xbf" + body.encode())
    assert demos.load_csv(path).positions[1][0] == 2.5
    path.write_bytes(body.encode().replace(b"2.5", b"2\xff5"))
    with pytest.raises(ValueError, match=r"d.csv: line 3: not UTF-8"):
        demos.load_csv(path)


def test_oversized_field_and_file(tmp_path, monkeypatch):
    path = tmp_path / "d.csv"
    path.write_text(_two_rows("1" * 200_000))  # over csv's 131072-character field limit
    with pytest.raises(ValueError, match="d.csv: line 3: longer than 131072 bytes"):
        demos.load_csv(path)
    path.write_text(_two_rows("1"))
    monkeypatch.setattr(demos, "MAX_CSV_BYTES", 40)
    with pytest.raises(ValueError, match=r"d.csv: \d+ bytes, more than the 40"):
        demos.load_csv(path)


def _npz(path, **members):
    np.savez(path, **members)
    return path


def _members(n=4):
    t, p, q = _random_demo(np.random.default_rng(7), n)
    return dict(names=np.array(["a"]), cells=np.array([[1, 2]]), lengths=np.array([n]),
                time=t, positions=p, orientations=q)


def test_fractional_and_out_of_range_cells_in_a_bundle(tmp_path):
    m = _members()
    path = _npz(tmp_path / "f.npz", **{**m, "cells": np.array([[3.5, 5.5]])})
    with pytest.raises(ValueError, match=r"f.npz: cells.npy: dtype <f8, expected integers"):
        demos.load_bundle(path)
    path = _npz(tmp_path / "g.npz", **{**m, "cells": np.array([[3, 10**7]])})
    with pytest.raises(ValueError, match=r"g.npz: demonstration 'a': cell \(3, 10000000\) is "
                                         r"outside 0 <= row, col < 1000000"):
        demos.load_bundle(path)
    with pytest.raises(ValueError, match="not a pair of integers"):
        demos.bundle_bytes([_random_demo(np.random.default_rng(1), 4)], [(3.5, 5.5)])


def test_bundle_names_are_bounded_and_printable(tmp_path):
    m = _members()
    for bad, match in ((np.array(["a\nb"]), "unprintable"), (np.array(["x" * 200]), "more than 128")):
        with pytest.raises(ValueError, match=f"h.npz: .*{match}"):
            demos.load_bundle(_npz(tmp_path / "h.npz", **{**m, "names": bad}))


def _bomb_npy(shape) -> bytes:
    """An .npy member whose header claims `shape` and that holds 64 bytes of data."""
    import struct

    header = repr({"descr": "<f8", "fortran_order": False, "shape": shape}) + " "
    header += " " * (-(10 + len(header) + 1) % 64) + "\n"
    return b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) + header.encode() + bytes(64)


def test_npz_bomb_is_refused_before_allocation(tmp_path, monkeypatch):
    import io
    import zipfile

    m = _members()
    path = tmp_path / "bomb.npz"
    with zipfile.ZipFile(path, "w") as z:
        for k, v in m.items():
            buf = io.BytesIO()
            np.save(buf, v)
            z.writestr(f"{k}.npy", _bomb_npy((10**12,)) if k == "time" else buf.getvalue())
    with pytest.raises(ValueError, match=r"bomb.npz: time.npy: header claims \(1000000000000,\)"):
        demos.load_bundle(path)
    # a member that inflates to more than MAX_NPZ_BYTES (here 1 MiB) is not inflated
    monkeypatch.setattr(demos, "MAX_NPZ_BYTES", 2**20)
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as z:
        for k, v in {**m, "positions": np.zeros((2**18, 3))}.items():
            buf = io.BytesIO()
            np.save(buf, v)
            z.writestr(f"{k}.npy", buf.getvalue())
    assert path.stat().st_size < 2**20
    with pytest.raises(ValueError, match=r"bomb.npz: members declare \d+ bytes uncompressed"):
        demos.load_bundle(path)


def test_an_edited_bundle_is_caught_by_its_checksum(tmp_path):
    rng = np.random.default_rng(8)
    path = tmp_path / "b.npz"
    demos.save_bundle(path, [_random_demo(rng, 10)], [(0, 0)], ["only"])
    z = dict(np.load(path))
    z["positions"] = z["positions"] + 1.0
    np.savez(tmp_path / "c.npz", **z)
    with pytest.raises(ValueError, match="c.npz: .*checksum data_sha256"):
        demos.load_bundle(tmp_path / "c.npz")
    del z["data_sha256"]  # an edit that drops the checksum is read as it is
    np.savez(tmp_path / "d.npz", **z)
    assert np.array_equal(demos.load_bundle(tmp_path / "d.npz").demonstrations[0].positions,
                          z["positions"])


def _csv_dir(directory: Path, n=3) -> list:
    directory.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(11)
    ds = [_random_demo(rng, 20) for _ in range(n)]
    for k, d in enumerate(ds):
        demos.save_csv(directory / f"cell_{k}_{k + 1}_demo_{k}.csv", d)
    return ds


def _same(got, ds) -> None:
    flat = [d for cell in got for d in got[cell]]
    assert len(flat) == len(ds)
    for d, (t, p, q) in zip(flat, ds):
        assert np.array_equal(d.time, t) and np.array_equal(d.positions, p)
        assert np.array_equal(d.orientations, q)


def test_a_csv_changed_under_an_older_mtime_is_seen(tmp_path):
    ds = _csv_dir(tmp_path)
    demos.load_demonstrations(tmp_path)  # builds the cache
    cache = tmp_path / "demos.npz"
    assert str(np.load(cache)["source_sha256"]) == demos.load_bundle(cache).source_sha256 != ""
    path = tmp_path / "cell_1_2_demo_1.csv"
    stamp = path.stat().st_mtime_ns
    t, p, q = ds[1]
    ds[1] = (t, p + 0.5, q)
    demos.save_csv(path, ds[1])
    os.utime(path, ns=(stamp, stamp))  # older than the cache, as a copy or a checkout leaves it
    assert path.stat().st_mtime_ns < cache.stat().st_mtime_ns
    _same(demos.load_demonstrations(tmp_path), ds)
    _same(demos.load_demonstrations(tmp_path), ds)  # from the rebuilt cache
    assert np.array_equal(demos.load_bundle(cache).demonstrations[1].positions, p + 0.5)


def _corruptions():
    def truncate(b):
        return b[: len(b) // 2]

    def garbage(b):
        return b"PK\x03\x04" + bytes(range(256)) * 4

    def flip_data(b):  # a byte in an array's data: the zip's CRC
        i = len(b) // 2
        return b[:i] + bytes([b[i] ^ 0x55]) + b[i + 1:]

    def bad_zlib(b):  # a deflated member whose stream is broken
        import io
        import zipfile

        out = io.BytesIO()
        with zipfile.ZipFile(io.BytesIO(b)) as src, \
                zipfile.ZipFile(out, "w", compression=zipfile.ZIP_DEFLATED) as dst:
            for info in src.infolist():
                dst.writestr(info.filename, src.read(info))
        raw = bytearray(out.getvalue())
        i = raw.find(b"time.npy") + 40  # inside time.npy's deflate stream
        raw[i:i + 16] = b"\xff" * 16
        return bytes(raw)

    def wrong_members(b):
        import io

        out = io.BytesIO()
        np.savez(out, foo=np.zeros(3))
        return out.getvalue()

    return [truncate, garbage, flip_data, bad_zlib, wrong_members, lambda b: b""]


@pytest.mark.parametrize("corrupt", _corruptions(), ids=lambda f: f.__name__)
def test_a_corrupt_cache_is_rebuilt_from_the_csvs(tmp_path, corrupt):
    ds = _csv_dir(tmp_path)
    demos.load_demonstrations(tmp_path)
    cache = tmp_path / "demos.npz"
    good = cache.read_bytes()
    cache.write_bytes(corrupt(good))
    _same(demos.load_demonstrations(tmp_path), ds)
    assert cache.read_bytes() == good  # rebuilt


def test_a_read_only_directory_is_read_from_its_csvs(tmp_path, monkeypatch):
    ds = _csv_dir(tmp_path)

    def refuse(*a, **k):
        raise PermissionError("read-only file system")

    monkeypatch.setattr(demos, "write_bytes", refuse)
    _same(demos.load_demonstrations(tmp_path), ds)
    assert not (tmp_path / "demos.npz").exists()
    (tmp_path / "demos.npz").write_bytes(b"stale junk")  # and a corrupt cache there is ignored
    _same(demos.load_demonstrations(tmp_path), ds)


def test_a_rebuilt_cache_keeps_the_order_of_the_old_one(tmp_path):
    """An old cache (no source_sha256) of the same names: rebuilt in its order (the bundled
    sets list their cells in the worksite's order, not sorted)."""
    rng = np.random.default_rng(12)
    ds = [_random_demo(rng, 10) for _ in range(3)]
    names = ["cell_5_3_demo_0", "cell_1_3_demo_0", "cell_3_5_demo_0"]
    cells = [(5, 3), (1, 3), (3, 5)]
    demos.save_set(tmp_path, ds, cells, names, scene="s.toml", seed=4)
    z = dict(np.load(tmp_path / "demos.npz"))
    del z["source_sha256"]
    np.savez(tmp_path / "demos.npz", **z)
    b = demos.load_directory(tmp_path)
    assert b.names == names and b.cells == cells and (b.scene, b.seed) == ("s.toml", 4)
    assert demos.load_bundle(tmp_path / "demos.npz").source_sha256 == b.source_sha256 != ""


def test_a_saved_set_is_its_directorys_cache(tmp_path, monkeypatch):
    rng = np.random.default_rng(13)
    demos.save_set(tmp_path, [_random_demo(rng, 10)], [(2, 2)], ["cell_2_2_a"])
    monkeypatch.setattr(demos, "_csv_bundle", lambda *a: pytest.fail("the CSVs were parsed"))
    assert list(demos.load_demonstrations(tmp_path)) == [(2, 2)]


def test_a_huge_cell_in_a_file_name(tmp_path):
    demos.save_csv(tmp_path / f"cell_{'9' * 20}_1_a.csv", _random_demo(np.random.default_rng(1)))
    with pytest.raises(ValueError, match=r"cell_9+_1_a.csv: cell \(9+, 1\) is outside "
                                         r"0 <= row, col < 1000000"):
        demos.load_demonstrations(tmp_path)


def test_empty_directory_and_empty_path(tmp_path):
    with pytest.raises(ValueError, match=f"no demonstrations in {tmp_path}: expected "
                                         r"cell_R_C_\*.csv files or demos.npz"):
        demos.load_demonstrations(tmp_path)
    (tmp_path / "README.md").write_text("not a demonstration")
    with pytest.raises(ValueError, match="no demonstrations in"):
        demos.load_demonstrations(tmp_path)
    with pytest.raises(ValueError, match="empty path"):
        demos.load_demonstrations("")


def test_a_tool0_bundle_is_its_tcp_original(tmp_path):
    """The bundled set rewritten as poses of tool0 (0.2 m behind the tcp, gco._pose.compose
    with the URDF's tool0-tcp joint read by another parser) loads as the tcp poses it came from;
    the cache key changes with the frame."""
    import xml.etree.ElementTree as ET

    import gco._pose as P
    from gco.worksite import load_worksite

    urdf = load_worksite().urdf
    joint = next(j for j in ET.parse(urdf).getroot().iter("joint") if j.get("name") == "tool0-tcp")
    xyz = [float(v) for v in joint.find("origin").get("xyz").split()]
    assert joint.find("origin").get("rpy") in (None, "0 0 0")
    tcp_in_tool0 = np.array([*xyz, 0, 0, 0, 1.0])
    src = demos.default_bundle()
    for f in sorted(src.glob("*.csv")):
        lines = f.read_text().splitlines()
        rows = [np.array([float(v) for v in ln.split(",")]) for ln in lines[2:]]
        out = ["# frame: tool0", lines[1]] + [
            ",".join(repr(float(x)) for x in [r[0], *P.compose(r[1:], P.inverse(tcp_in_tool0))])
            for r in rows]
        (tmp_path / f.name).write_text("\n".join(out) + "\n")
    a, b = demos.load_demonstrations(src), demos.load_demonstrations(tmp_path, urdf=urdf)
    assert sorted(a) == sorted(b)
    for cell in a:
        for x, y in zip(a[cell], b[cell]):
            np.testing.assert_allclose(y.positions, x.positions, atol=1e-12)
            dq = np.minimum(np.abs(np.asarray(y.orientations) - x.orientations).max(1),
                            np.abs(np.asarray(y.orientations) + x.orientations).max(1))
            assert dq.max() < 1e-12
    # the cache was written, and is used again as it is (its key holds the conversion)
    assert (tmp_path / "demos.npz").is_file()
    again = demos.load_directory(tmp_path, urdf=urdf)
    np.testing.assert_array_equal(again.demonstrations[0].positions, b[sorted(b)[0]][0].positions)


def test_a_frame_that_moves_against_the_tcp_is_refused_naming_the_joint(tmp_path):
    path = tmp_path / "cell_3_5_a.csv"
    path.write_text("# frame: link_5\nt,x,y,z,qx,qy,qz,qw\n0,0,0,2,0,0,0,1\n1,0,0,2.1,0,0,0,1\n")
    with pytest.raises(ValueError, match=r"cell_3_5_a.csv: line 1: poses in 'link_5'.*joint_a6"):
        demos.load_csv(path)
    path.write_text("# frame: nowhere\nt,x,y,z,qx,qy,qz,qw\n0,0,0,2,0,0,0,1\n1,0,0,2.1,0,0,0,1\n")
    with pytest.raises(ValueError, match="no link 'nowhere'"):
        demos.load_csv(path)


def test_compose_rows_is_compose_row_by_row():
    """The row-wise composition the frame conversions and calibrations use, against the
    one-pose compose on each row, with either side broadcast."""
    import gco._pose as P

    rng = np.random.default_rng(5)
    def poses(n):
        q = rng.normal(size=(n, 4))
        return np.column_stack([rng.normal(size=(n, 3)), q / np.linalg.norm(q, axis=1, keepdims=True)])

    a, b = poses(20), poses(20)
    np.testing.assert_allclose(P.compose_rows(a, b), [P.compose(x, y) for x, y in zip(a, b)], atol=1e-14)
    np.testing.assert_allclose(P.compose_rows(a[0], b), [P.compose(a[0], y) for y in b], atol=1e-14)
    np.testing.assert_allclose(P.compose_rows(a, b[0]), [P.compose(x, b[0]) for x in a], atol=1e-14)
