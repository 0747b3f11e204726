"""The README's Python quick start must really run (and seat the tile), from a directory
outside the repository."""

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_python_quick_start_runs_and_seats_the_tile(tmp_path):
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "README has no python block"
    run = subprocess.run([sys.executable, "-c", blocks[0]], cwd=tmp_path, capture_output=True,
                         text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    lines = run.stdout.strip().splitlines()
    assert lines[0].startswith("<gco.Plan GCOT ok"), run.stdout
    assert lines[-1] == "success", run.stdout


def test_data_path_finds_the_bundled_files_and_names_what_is_not():
    import pytest

    import gco

    assert (gco.data_path("demos") / "demos.npz").is_file()
    assert gco.data_path("scenes/ceiling_t24.toml").is_file()
    for bad in ("nope", "../etc", "/etc/passwd", ""):
        with pytest.raises(ValueError, match="data_path"):
            gco.data_path(bad)
