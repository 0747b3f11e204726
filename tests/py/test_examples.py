"""The Python examples run (headless) and say what they should."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow  # subprocesses that plan and execute
ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples" / "python"
ENV = dict(os.environ, PYTHONPATH=str(ROOT / "python"))


def run(name, *args, cwd=None):
    return subprocess.run([sys.executable, str(EXAMPLES / name), *map(str, args)], env=ENV,
                          capture_output=True, text=True, timeout=300, cwd=cwd)


def test_learn_plan_approve_execute(tmp_path):
    r = run("01_learn.py", tmp_path)
    assert r.returncode == 0, r.stderr
    assert "1500 sections" in r.stdout and (tmp_path / "axis.npy").is_file()
    r = run("02_plan.py", tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("plan: Ok") and (tmp_path / "plan.json").is_file()
    # without --yes the terminal prompt defaults to no: not approved, then not executed
    r = subprocess.run([sys.executable, str(EXAMPLES / "03_approve.py"), str(tmp_path)], env=ENV,
                       capture_output=True, text=True, input="\n", timeout=300)
    assert r.returncode == 1 and "approved: no" in r.stdout
    assert (tmp_path / "preview_strip.png").stat().st_size > 1000
    r = run("04_execute.py", tmp_path)
    assert r.returncode == 1 and "nothing executed" in r.stdout
    r = run("03_approve.py", tmp_path, "--yes")
    assert r.returncode == 0 and "approved: yes" in r.stdout
    r = run("04_execute.py", tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.startswith("outcome: success")


def test_refine_example(tmp_path):
    r = run("05_refine.py", cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    lines = r.stdout.splitlines()
    assert lines[0].startswith("round 0: Collision") and "cable_tray" in lines[0]
    assert "demonstrated" in lines[0]
    assert lines[-2].endswith(": Ok")
    assert lines[-1] == "refined plan executed: success"
