"""The one runner of every experiment: a per-process context, and the cases run in this process,
in local processes or on Ray.

Each process keeps one :class:`Context` per (scene, bundle, clearances): the worksite, its
robot, the planner on the worksite's FCL scene (building services grown by the validation
clearance), the learnt skills, a PyBullet world (fresh for every case) and, when a case asks
for refinement, the obstacle-aware expert demonstrator. :func:`run_cases` runs a case function over
the cases in order, in this process, in `jobs` spawned ones or as Ray tasks.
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
    cycle: bool = False                        # execute the whole cycle (gco.cycle) when the scene has a feed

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
        self.demonstrations = load_demonstrations(bundle_dir, urdf=self.worksite.urdf)
        self.skills = {c: learn(d, c) for c, d in sorted(self.demonstrations.items())}
        self.world = World(self.worksite)
        self.expert_clearance = float(expert_clearance)
        self._demonstrator = None
        self._fresh = True

    def start_case(self, as_built=None) -> None:
        """A fresh PyBullet world (and expert) for the next case: PyBullet carries state from
        one execution into the next (the contact cache), so a reused world made a case's
        outcome depend on the cases its process ran before (--jobs 1 and 2 differed in the
        volumetric differences and even the first contact). ~0.07 s a case. `as_built` (a
        gco.asbuilt.AsBuilt) is the case's own site; default the design."""
        if self._fresh and as_built is None:
            self._fresh = False
            return
        from ..sim import World

        self._fresh = False
        self.world.close()
        self.world = World(self.worksite, as_built=as_built)
        if self._demonstrator is not None:
            self._demonstrator.close()

    @property
    def demonstrator(self):
        """The obstacle-aware expert demonstrator (made on first use)."""
        if self._demonstrator is None:
            from ..demonstrators import ExpertDemonstrator

            self._demonstrator = ExpertDemonstrator(clearance=self.expert_clearance)
        return self._demonstrator


_CONTEXTS: dict = {}


def context(case: Case, settings: Settings, as_built=None) -> Context:
    """This process's context for a case (its own scene, else the experiment's), with a fresh
    world: a case's result depends on the case alone, not on where or after what it ran.
    `as_built(worksite)`, if given, is the case's as-built site (gco.asbuilt.AsBuilt) the world
    is built as."""
    scene = case.scene if case.scene is not None else settings.scene_path
    key = (str(scene), str(settings.bundle()), float(settings.clearance),
           float(settings.expert_clearance))
    if key not in _CONTEXTS:
        _CONTEXTS[key] = Context(scene, settings.bundle(), settings.clearance,
                                 settings.expert_clearance)
    ctx = _CONTEXTS[key]
    ctx.start_case(None if as_built is None else as_built(ctx.worksite))
    return ctx


CaseFunction = Callable[[Case, Settings], "list[Result]"]


def _call(args) -> list[Result]:
    fn, case, settings = args
    return fn(case, settings)


EXECUTORS = ("local", "ray")


def run_cases(fn: CaseFunction, cases: Sequence[Case], settings: Settings, jobs: int = 1,
              progress: Callable[[int, int], None] | None = None, chunksize: int = 2,
              executor: str = "local", address: str | None = None) -> list[Result]:
    """The results of `fn(case, settings)` for every case, in the cases' order; `fn` must be a
    module-level function (it is pickled).

    executor "local": in this process (jobs 1) or in `jobs` spawned processes, each with its
    own contexts. "ray": as Ray tasks, on a local Ray instance of `jobs` CPUs or on the cluster
    at `address` (``pip install gco[cluster]``); each Ray worker keeps its contexts as a local
    process does. Every case is seeded by itself, so the results do not depend on where it ran.
    """
    if executor not in EXECUTORS:
        raise ValueError(f"executor must be one of {EXECUTORS}, got {executor!r}")
    args = [(fn, c, settings) for c in cases]
    results: list[Result] = []

    def collect(i: int, r: list[Result]) -> None:
        results.extend(r)
        if progress:
            progress(i + 1, len(args))

    if executor == "ray":
        for i, r in enumerate(_ray_map(args, jobs, address)):
            collect(i, r)
    elif jobs <= 1:
        for i, a in enumerate(args):
            collect(i, _call(a))
    else:
        import multiprocessing as mp

        with mp.get_context("spawn").Pool(jobs) as pool:
            for i, r in enumerate(pool.imap(_call, args, chunksize=chunksize)):
                collect(i, r)
    return results


def _ray_map(args: list, jobs: int, address: str | None):
    """_call over args as Ray tasks, yielded in order as they finish in order."""
    try:
        import ray
    except ImportError:
        raise RuntimeError("--executor ray needs Ray: pip install 'gco[cluster]'") from None
    own = not ray.is_initialized()
    if own:
        if address:
            ray.init(address=address, log_to_driver=False)
        else:
            ray.init(num_cpus=max(1, int(jobs)), include_dashboard=False, log_to_driver=False)
    try:
        task = ray.remote(num_cpus=1)(_call)
        refs = [task.remote(a) for a in args]
        for ref in refs:
            yield ray.get(ref)
    finally:
        if own:
            ray.shutdown()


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
