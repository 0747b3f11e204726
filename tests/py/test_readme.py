"""The commands of the README and of every page under docs/ run as written, from outside the
repository.

The convention (docs/README.md states it for writers):

- A ```console block is run. A line starting with ``$ `` is a command (a line ending in ``\\``
  continues it); the lines under it are its output as printed once, not compared (they hold one
  run's timings). One page's commands run in order, in one scratch directory outside the
  repository, with this interpreter's ``bin`` first on PATH; each must exit 0. For the pages
  under docs/ the scratch directory holds a copy of the clone's assets/ and data/, so a command
  runs as from the clone's root without writing into it; the README's run in an empty one, with
  ``GCO`` set to the clone (its C++ quick start installs from ``$GCO/build/py``).
- A ```shell block is shown, not run. Each of its commands must match one of NOT_RUN, whose
  reasons are the only ones allowed: a person at the keyboard, a server that runs until Ctrl-C,
  a ROS 2 install, and the runs of minutes (the experiments behind the tables, a whole room, the
  benchmarks, regenerating a bundled set, the make targets this suite runs inside). Each but the
  benchmarks has a smaller runnable sibling in a console block or a test of its own, named in
  the reason.
- ``$ `` prompts appear only in console and shell blocks, and a fence without a kind (text)
  holds nothing that looks like a command.
- A command naming one of NEEDS runs once the file it needs exists
  (examples/cpp/03_from_files.cpp, which another change adds).
- The README's first ```python block (the Python quick start) runs as a script in an empty
  directory and must seat the tile.

The console blocks take about a minute on an idle two-core machine (the user guide's, the
README's with the C++ quick start's build, and a 10-case experiment in docs/results.md are most
of it), three under a load of 12; all of them are marked slow.
"""

from __future__ import annotations

import glob
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
KINDS = {"console", "shell", "python", "cpp", "cmake", "text", "toml", "yaml", "json", ""}
# What a command looks like, in a block that does not say what it holds.
COMMANDLIKE = re.compile(r"^\s*(\$ |\.venv/bin/|(gco|make|cmake|ros2|python3?) )", re.M)

NOT_RUN = {
    r"make (demo|test|bench|docs|install|setup|test-fast|sanitize|stubs)\b":
        "sets up the machine and runs whole suites; this test runs inside `make test`, and the "
        "user guide runs `gco demo`, which `make demo` runs",
    r"gco record\b": "a person at the keyboard in the PyBullet GUI (tests/py/test_teleop_gui.py "
                     "drives it under Xvfb)",
    r"gco plan (?!.*--approve (yes|no)\b)": "asks a person y/n (the same plan with --approve yes "
                                            "runs in the same page)",
    r"gco room\b": "plans and executes a whole room in one PyBullet world (minutes); "
                    "tests/py/test_room.py tests its parts",
    r"gco review\b": "serves the page until Ctrl-C (tests/py/test_review_browser.py drives it in "
                      "Chromium)",
    r"ros2 ": "needs a ROS 2 install (tests/py/test_export.py reads the bag back with rosbags)",
    r"gco experiment \w+(?!.*--starts 1 )": "minutes to tens of minutes (the tables); the harness "
                                            "runs in docs/results.md with --starts 1",
    r"python bench/": "benchmarks: minutes, and figures of the machine, never asserted (make bench "
                      "runs them all)",
    r"gco generate-demos --seed 2026 ": "regenerates a whole bundled set (8 or 12 verified "
                                        "demonstrations); tests/py/test_demos.py regenerates one "
                                        "and compares it byte for byte",
}

# Commands run only once the file they need exists (another change adds it).
NEEDS = {"examples-build/03_from_files": ROOT / "examples" / "cpp" / "03_from_files.cpp"}

FENCE = re.compile(r"^```([^\n`]*)\n(.*?)^```[ \t]*$", re.S | re.M)


def blocks(page: Path) -> list[tuple[str, str]]:
    """(kind, body) of every fenced block of a page."""
    return [(m.group(1).strip(), m.group(2)) for m in FENCE.finditer(page.read_text())]


def commands(body: str) -> list[str]:
    """The `$ ` commands of a console or shell block, continuations joined."""
    out: list[str] = []
    cont = False
    for line in body.splitlines():
        if cont:
            out[-1] += "\n" + line
        elif line.startswith("$ "):
            out.append(line[2:])
        else:
            continue
        cont = line.endswith("\\")
    return out


def scratch(page: Path, tmp: Path) -> Path:
    if page.parent == ROOT / "docs":
        for name in ("assets", "data"):
            shutil.copytree(ROOT / name, tmp / name, ignore=shutil.ignore_patterns("__pycache__"))
    return tmp


def run_page(page: Path, tmp: Path) -> list[str]:
    """Runs every console command of a page in order; returns them."""
    cwd = scratch(page, tmp)
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
               GCO=str(ROOT), MPLBACKEND="Agg")
    ran = []
    for kind, body in blocks(page):
        if kind != "console":
            continue
        for cmd in commands(body):
            if any(name in cmd and not need.exists() for name, need in NEEDS.items()):
                continue
            r = subprocess.run(["bash", "-c", cmd], cwd=cwd, env=env, capture_output=True, text=True,
                               stdin=subprocess.DEVNULL, timeout=900)
            assert r.returncode == 0, (f"{page.name}: `{cmd}` exited {r.returncode}\n"
                                       f"{r.stdout[-3000:]}\n{r.stderr[-3000:]}")
            ran.append(cmd)
    return ran


def _runnable(page: Path) -> bool:
    return any(kind == "console" and commands(body) for kind, body in blocks(page))


def test_every_block_is_run_or_says_why_not():
    unlabelled, stray, unexplained = [], [], []
    for page in PAGES:
        for kind, body in blocks(page):
            where = f"{page.relative_to(ROOT)}"
            if kind not in KINDS:
                unlabelled.append(f"{where}: ```{kind}")
            if kind not in ("console", "shell") and commands(body):
                stray.append(f"{where}: `$ ` in a ```{kind} block")
            if not kind and COMMANDLIKE.search(body):
                stray.append(f"{where}: a command in a block without a kind: "
                             f"{COMMANDLIKE.search(body).group(0).strip()}...")
            if kind == "shell":
                for cmd in commands(body):
                    if not any(re.match(p, cmd) for p in NOT_RUN):
                        unexplained.append(f"{where}: {cmd}")
    assert not unlabelled, f"fences without a known kind ({sorted(KINDS)}): {unlabelled}"
    assert not stray, stray
    assert not unexplained, f"shown but not run, for no reason in NOT_RUN: {unexplained}"


def test_every_link_between_the_pages_resolves():
    missing = []
    for page in PAGES:
        for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", page.read_text()):
            if re.match(r"[a-z]+:", target):
                continue
            path = (page.parent / target).resolve()
            if not path.exists():
                missing.append(f"{page.relative_to(ROOT)} -> {target}")
    assert not missing, missing


def test_the_convention_sees_what_it_should():
    body = ("$ gco plan --cell 2,5 \\\n    --out p.json\nwrote p.json\n"
            "$ gco execute p.json\noutcome: ok\n")
    assert commands(body) == ["gco plan --cell 2,5 \\\n    --out p.json", "gco execute p.json"]
    ask = next(p for p in NOT_RUN if p.startswith("gco plan"))
    assert re.match(ask, "gco plan --cell 2,5 --out a.json")
    assert not any(re.match(p, "gco plan --cell 2,5 --out a.json --approve yes") for p in NOT_RUN)
    assert not any(re.match(p, "gco experiment phase2 --starts 1 --methods GCOT") for p in NOT_RUN)
    assert all(_runnable(p) for p in (ROOT / "README.md", ROOT / "docs" / "user-guide.md"))
    assert COMMANDLIKE.search("output\n  .venv/bin/gco experiment phase1 --jobs 2\n")
    assert not COMMANDLIKE.search("plan (GCOT) -> validate (FCL)\ngcot: 100 %\n")


@pytest.mark.slow
@pytest.mark.parametrize("page", [p for p in PAGES[1:] if _runnable(p)],
                         ids=lambda p: p.name)
def test_docs_commands_run(page, tmp_path):
    assert run_page(page, tmp_path)


@pytest.mark.slow
def test_readme_commands_run_from_outside_the_repository(tmp_path):
    """The workflow and the C++ quick start: the install command, the examples built against
    the prefix with find_package(gco) and run with the installed URDF, and every path the
    README says the prefix holds."""
    readme = ROOT / "README.md"
    ran = run_page(readme, tmp_path)
    install = next(c for c in ran if c.startswith("cmake --install"))
    assert "--component cpp" in install
    prefix = tmp_path / re.search(r'--prefix "\$PWD/([^"]+)"', install).group(1)
    rows = [r for r in readme.read_text().split("## C++ quick start")[1].splitlines()
            if r.startswith("| `")]
    assert rows, "the README's table of the prefix"
    for row in rows:
        first, *more = re.findall(r"`([^`]+)`", row.split("|")[1])
        assert glob.glob(str(prefix / first)), f"prefix has no {first}"
        for name in more:
            assert (prefix / first).parent.joinpath(name).exists(), f"prefix has no {name}"
    assert any(re.search(r"examples-build/02_plan gco-prefix/share/gco/urdf/", c) for c in ran)


@pytest.mark.slow
def test_python_quick_start_runs_and_seats_the_tile(tmp_path):
    code = next(body for kind, body in blocks(ROOT / "README.md") if kind == "python")
    run = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                         text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    lines = run.stdout.strip().splitlines()
    assert lines[0].startswith("<gco.Plan GCOT ok"), run.stdout
    assert lines[-1] == "success", run.stdout


def test_data_path_finds_the_bundled_files_and_names_what_is_not():
    import gco

    assert (gco.data_path("demos") / "demos.npz").is_file()
    assert gco.data_path("scenes/ceiling_t24.toml").is_file()
    for bad in ("nope", "../etc", "/etc/passwd", ""):
        with pytest.raises(ValueError, match="data_path"):
            gco.data_path(bad)
