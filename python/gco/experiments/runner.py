"""The one runner of every experiment: a per-process context and a pool of cases.

Each process keeps one :class:`Context` per (scene, bundle, clearances): the worksite, its
robot, the planner on the worksite's FCL scene (building services grown by the validation
clearance), the learnt skills, one PyBullet world reused across cases and, when a case asks for
refinement, the obstacle-aware expert demonstrator. :func:`run_cases` runs a case function over
the cases in order, in this process or in `jobs` spawned ones.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

from .. import _core
from ..demos import default_bundle, load_demonstrations
from ..refine import DEFAULT_SHIFT_RATIO
from ..skill import learn
from ..worksite import DEFAULT_CLEARANCE
from .records import Case, Result


@dataclass(frozen=True)
class Settings:
    """What every case of one experiment shares (picklable, sent to every process)."""

    scene_path: str | None = None
    bundle_dir: str | None = None
    clearance: float = 0.0                     # validation margin of the planner's scene, m
    expert_clearance: float = DEFAULT_CLEARANCE
    max_rounds: int = 3
    shift_ratio: float = DEFAULT_SHIFT_RATIO
    follow_guide: bool = True
    execute: bool = True

    def bundle(self) -> Path:
        return Path(self.bundle_dir) if self.bundle_dir else default_bundle()


class Context:
    """Per-process state of one scene (see the module docstring)."""

    def __init__(self, scene_path, bundle_dir, clearance: float = 0.0,
                 expert_clearance: float = DEFAULT_CLEARANCE):
        from ..sim import World
        from ..worksite import load_worksite

        self.worksite = load_worksite(scene_path)
        self.robot = self.worksite.robot()
        self.planner = _core.Planner(self.robot,
                                     self.worksite.fcl_scene(self.robot, clearance=clearance))
        self.demonstrations = load_demonstrations(bundle_dir)
        self.skills = {c: learn(d, c) for c, d in sorted(self.demonstrations.items())}
        self.world = World(self.worksite)
        self.expert_clearance = float(expert_clearance)
        self._demonstrator = None

    @property
    def demonstrator(self):
        """The obstacle-aware expert demonstrator (made on first use)."""
        if self._demonstrator is None:
            from ..demonstrators import ExpertDemonstrator

            self._demonstrator = ExpertDemonstrator(clearance=self.expert_clearance)
        return self._demonstrator


_CONTEXTS: dict = {}


def context(case: Case, settings: Settings) -> Context:
    """This process's context for a case (its own scene, else the experiment's)."""
    scene = case.scene if case.scene is not None else settings.scene_path
    key = (str(scene), str(settings.bundle()), float(settings.clearance),
           float(settings.expert_clearance))
    if key not in _CONTEXTS:
        _CONTEXTS[key] = Context(scene, settings.bundle(), settings.clearance,
                                 settings.expert_clearance)
    return _CONTEXTS[key]


CaseFunction = Callable[[Case, Settings], "list[Result]"]


def _call(args) -> list[Result]:
    fn, case, settings = args
    return fn(case, settings)


def run_cases(fn: CaseFunction, cases: Sequence[Case], settings: Settings, jobs: int = 1,
              progress: Callable[[int, int], None] | None = None,
              chunksize: int = 2) -> list[Result]:
    """The results of `fn(case, settings)` for every case, in the cases' order, in `jobs`
    spawned processes when > 1 (each with its own contexts); `fn` must be a module-level
    function (it is pickled)."""
    args = [(fn, c, settings) for c in cases]
    results: list[Result] = []
    if jobs <= 1:
        for i, a in enumerate(args):
            results.extend(_call(a))
            if progress:
                progress(i + 1, len(args))
        return results
    import multiprocessing as mp

    with mp.get_context("spawn").Pool(jobs) as pool:
        for i, r in enumerate(pool.imap(_call, args, chunksize=chunksize)):
            results.extend(r)
            if progress:
                progress(i + 1, len(args))
    return results


class Progress:
    """Progress of a run on stderr (tqdm): a live bar on a terminal; elsewhere (a log file, a
    pipe, CI) one plain line per tenth of the cases, never carriage-return updates."""

    def __init__(self, label: str, stream=None, lines: int = 10):
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.lines = max(1, int(lines))
        self.t0 = time.perf_counter()
        self.bar = None
        self.said = 0
        isatty = getattr(self.stream, "isatty", None)
        self.live = bool(isatty and isatty())

    def __call__(self, done: int, total: int) -> None:
        from tqdm import tqdm

        if self.live:
            if self.bar is None:
                self.bar = tqdm(total=total, desc=self.label, file=self.stream, unit="case",
                                dynamic_ncols=True)
            self.bar.update(done - self.bar.n)
            if done >= total:
                self.bar.close()
            return
        step = max(1, -(-total // self.lines))  # ceil: at most `lines` lines
        if done >= total or done - self.said >= step:
            self.said = done
            text = tqdm.format_meter(done, total, time.perf_counter() - self.t0,
                                     prefix=self.label, unit="case", ncols=80, ascii=True)
            self.stream.write(text.strip() + "\n")
            self.stream.flush()
