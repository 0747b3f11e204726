"""The one runner of every experiment: a per-process context, and the cases run in this process,
in local processes or on Ray.

Each process keeps one :class:`Context` per (scene, bundle, clearances): the worksite, its
robot, the planner on the worksite's FCL scene (building services grown by the validation
clearance), the learnt skills, a PyBullet world (fresh for every case) and, when a case asks
for refinement, the obstacle-aware expert demonstrator. :func:`run_cases` (gco.executors)
runs a case function over the cases in order, in this process, in `jobs` spawned ones or as
Ray tasks.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from .. import _core
from ..demos import default_bundle, load_demonstrations
from ..refine import DEFAULT_SHIFT_RATIO
from ..skill import learn
from ..worksite import DEFAULT_CLEARANCE
from ..executors import EXECUTORS, Progress, run_cases  # noqa: F401 (the experiments' executors)
from .records import Case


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
