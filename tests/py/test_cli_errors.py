"""Bad input to every gco subcommand: one line on stderr, exit 2, no traceback, and nothing
written; output paths and counts are checked before any work starts."""

import json
import re
import zipfile

import numpy as np
import pytest

from gco.cli import main
from gco.cliargs import MAX_JOBS, MAX_PER_CELL, MAX_STARTS

HUGE = "99999999999999999999999"


@pytest.fixture
def files(tmp_path):
    """Paths the table refers to by name: a directory, a regular file, broken plan files and a
    scene with an absurd grid."""
    (tmp_path / "dir").mkdir()
    (tmp_path / "dir.json").mkdir()
    (tmp_path / "file").write_text("x")
    # An NPZ cut in half is a BadZipFile for numpy.
    np.savez(tmp_path / "whole.npz", meta=np.array(json.dumps({"format": "x"})))
    data = (tmp_path / "whole.npz").read_bytes()
    (tmp_path / "truncated.npz").write_bytes(data[: len(data) // 2])
    with zipfile.ZipFile(tmp_path / "empty.npz", "w"):
        pass
    from gco.planfile import FORMAT as PLAN_FORMAT
    np.savez(tmp_path / "strings.npz", meta=np.array(json.dumps({"format": PLAN_FORMAT})),
             joints=np.array([["a"] * 6] * 3))
    from gco.worksite import DEFAULT_SCENE
    toml = DEFAULT_SCENE.read_text()
    (tmp_path / "huge.toml").write_text(toml.replace("rows = ", "rows = 100000 #", 1))
    return tmp_path


CASES = [
    # generate-demos
    (["generate-demos", "--seed", "0", "--out", "/dev/null"], "not a directory"),
    (["generate-demos", "--seed", "0", "--out", "{file}"], "not a directory"),
    (["generate-demos", "--seed", "0", "--out", "/proc/gco-out"], "cannot write"),
    (["generate-demos", "--seed", "0", "--out", "{dir}", "--strip", "{dir}"], "regular file"),
    (["generate-demos", "--seed", HUGE, "--out", "{dir}/d"], "--seed"),
    (["generate-demos", "--seed", "-1", "--out", "{dir}/d"], "--seed"),
    (["generate-demos", "--seed", "0", "--out", "{dir}/d", "--per-cell", "1e23"], "--per-cell"),
    (["generate-demos", "--seed", "0", "--out", "{dir}/d", "--per-cell", str(MAX_PER_CELL + 1)],
     "--per-cell"),
    (["generate-demos", "--seed", "0", "--out", "{dir}/d", "--scene", "/proc/self/mem"], "cannot read"),
    # record
    (["record", "--cell", "2,5", "--out", "{dir}"], "regular file"),
    (["record", "--cell", "2,5", "--out", "{dir}/r.csv", "--rate", "nan"], "--rate"),
    # plan
    (["plan", "--cell", "2,5", "--out", "{dir.json}"], "regular file"),
    (["plan", "--cell", "2,5", "--out", "/proc/gco.json"], "cannot write"),
    (["plan", "--cell", "2,5", "--out", "{dir}/p.json", "--seed", HUGE], "--seed"),
    (["plan", "--cell", "2,5", "--out", "{dir}/p.json", "--max-rounds", HUGE], "--max-rounds"),
    (["plan", "--cell", "2,5", "--out", "{dir}/p.json", "--clearance", "inf"], "--clearance"),
    (["plan", "--cell", "2,5", "--out", "{dir}/p.json", "--scene", "/proc/self/mem"], "cannot read"),
    (["plan", "--cell", "2,5", "--out", "{dir}/p.json", "--scene", "{huge.toml}"], "grid.rows"),
    (["plan", "--cell", "2,5", "--out", "{dir}/p.json", "--approve", "yes", "--start",
      "100,100,100"], "reach"),
    (["plan", "--cell", "2,5", "--out", "{dir}/p.json", "--preview-dir", "{file}"],
     "not a directory"),
    # preview
    (["preview", "{truncated.npz}"], "not a readable plan file"),
    (["preview", "{empty.npz}"], "missing member(s) meta"),
    (["preview", "{strings.npz}", "--out", "{dir}"], "joints"),
    (["preview", "{strings.npz}", "--out", "/dev/null"], "not a directory"),
    # execute
    (["execute", "{truncated.npz}"], "not a readable plan file"),
    (["execute", "{strings.npz}"], "joints"),
    # experiment
    (["experiment", "phase2", "--jobs", HUGE], "--jobs"),
    (["experiment", "phase2", "--jobs", str(MAX_JOBS + 1)], "--jobs"),
    (["experiment", "phase2", "--starts", HUGE], "--starts"),
    (["experiment", "phase2", "--starts", str(MAX_STARTS + 1)], "--starts"),
    (["experiment", "phase2", "--seed", HUGE], "--seed"),
    (["experiment", "phase2", "--starts", "1", "--out", "{dir.json}"], "regular file"),
    (["experiment", "hitl", "--starts", "1", "--expert-clearance", "nan"], "--expert-clearance"),
    # demo
    (["demo", "--out", "/dev/null"], "not a directory"),
    (["demo", "--out", "{dir}/o", "--seed", HUGE], "--seed"),
]


@pytest.mark.parametrize("argv, message", CASES, ids=[" ".join(c[0][:2]) + f" #{i}"
                                                      for i, c in enumerate(CASES)])
def test_bad_input_is_one_line_and_exit_2(files, capsys, argv, message):
    names = {p.name: str(p) for p in files.iterdir()}
    argv = [re.sub(r"\{([\w.]+)\}", lambda m: names[m.group(1)], a) for a in argv]
    before = sorted(p.name for p in files.rglob("*"))
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse rejects before main's handler
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2, err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert "Traceback" not in err
    assert lines and message in lines[-1], err
    assert len(lines) == 1, err
    assert sorted(p.name for p in files.rglob("*")) == before


def test_an_unexpected_exception_is_one_line_and_exit_1(capsys, monkeypatch):
    import gco.cli

    def boom(args):
        raise KeyError("surprise")

    monkeypatch.setattr(gco.cli, "_demo", boom)
    monkeypatch.delenv("GCO_TRACEBACK", raising=False)
    # The parser binds the handler when it is built, so build it after the patch.
    assert main(["demo", "--out", "x"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "internal error (KeyError" in err


def test_the_grammar_a_newcomer_meets(capsys, monkeypatch):
    """--version, the workflow in --help, a description per subcommand, a negative cell named
    by the cell's own check, an unknown option named by its subcommand, a bad cell refused
    before any learning."""
    import gco.demo

    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0 and capsys.readouterr().out.startswith("gco ")
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    assert out.index("check-scene") < out.index("gco plan") < out.index("gco execute") \
        < out.index("gco export") and "Exit codes" in out
    for cmd in ("plan", "export", "check-scene", "execute"):
        with pytest.raises(SystemExit):
            main([cmd, "--help"])
        text = capsys.readouterr().out
        assert text.split("\n\n")[1].strip()[0].isupper()  # a description, not just usage
    assert main(["plan", "--cell", "-1,3", "--out", "x.json"]) == 2
    assert "cell (-1, 3) outside" in capsys.readouterr().err
    assert main(["export", "x.json", "--format", "csv", "--out", "y.csv", "--bogus"]) == 2
    assert capsys.readouterr().err.startswith("gco export: unrecognized arguments: --bogus")
    def no_learning(*a, **k):
        raise AssertionError("learnt before the cell was checked")

    monkeypatch.setattr(gco.demo, "learn", no_learning)
    assert main(["demo", "--cell", "9,9"]) == 2
    assert "outside" in capsys.readouterr().err
