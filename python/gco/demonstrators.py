"""Demonstrators: who gives a corrective demonstration when a plan is rejected.

- :class:`KeyboardDemonstrator`: a person at the keyboard (the PyBullet GUI recorder of
  :mod:`gco.teleop`); needs a display.
- :class:`FileDemonstrator`: pre-recorded CSV or NPZ demonstrations, handed out in order.
- :class:`ExpertDemonstrator`: the scripted expert made obstacle-aware
  (:class:`gco.expert.ObstacleAwareExpert`): it searches its routes in turn and gives the
  first that is collision free in the obstacle scene's FCL scene (tile and robot links,
  building services grown by the clearance, the tile the start clearance from the robot) and
  seats the tile in PyBullet; told where the plans of its earlier corrections failed, it
  passes there farther.
"""

from __future__ import annotations

from pathlib import Path
from typing import Protocol, Sequence, runtime_checkable

import numpy as np

from . import _core
from .expert import DemonstrationFailed, ObstacleAwareExpert, expert_rng
from .worksite import DEFAULT_CLEARANCE, Worksite


# ------------------------------------------------------------------------------- protocol
@runtime_checkable
class Demonstrator(Protocol):
    """Gives one new demonstration, from `start_pose` to the seated pose in `cell`."""

    def demonstrate(self, worksite: Worksite, cell: tuple[int, int], start_pose: np.ndarray,
                    collision: str) -> "_core.Demonstration":
        """`collision` describes what the rejected plan hit ("" on a rejection without one)."""
        ...


class NoDemonstration(RuntimeError):
    """A demonstrator could not provide a demonstration (none left, none recorded, ...);
    `obstacle` names what blocked every way it tried, when it knows."""

    def __init__(self, message: str, obstacle: str = ""):
        super().__init__(message)
        self.obstacle = obstacle


def _to_demo(T: np.ndarray, P: np.ndarray) -> "_core.Demonstration":
    from .demos import _demonstration

    return _demonstration(np.asarray(T, float), np.asarray(P[:, :3], float),
                          np.asarray(P[:, 3:], float))


# ------------------------------------------------------------------------------- keyboard
class KeyboardDemonstrator:
    """A person demonstrates with the keyboard recorder (PyBullet GUI; needs a display).

    The recorder starts at the plan's start pose; the demonstration is saved to
    ``out_dir/correction_<k>.csv`` (atomically) and returned."""

    def __init__(self, out_dir: str | Path = "corrections", rate: float = 50.0):
        self.out_dir = Path(out_dir)
        self.rate = rate
        self.count = 0

    def demonstrate(self, worksite, cell, start_pose, collision):
        from . import teleop
        from .demos import load_csv

        if not teleop.has_display():
            raise NoDemonstration("the keyboard demonstrator needs a display (DISPLAY / "
                                  "WAYLAND_DISPLAY unset); use --demonstrator file or expert")
        if collision:
            print(f"the plan would collide: {collision}. Demonstrate a way around it.", flush=True)
        path = self.out_dir / f"correction_{self.count}.csv"
        self.count += 1
        # A file left by an earlier session must not pass for this recording.
        path.unlink(missing_ok=True)
        status = teleop.run(worksite, tuple(cell), path, rate=self.rate,
                            start_pose=np.asarray(start_pose, float))
        if status not in (0, 130) or not path.is_file():
            raise NoDemonstration(f"nothing recorded (recorder exit status {status})")
        return load_csv(path)


# ------------------------------------------------------------------------------- files
class FileDemonstrator:
    """Pre-recorded demonstrations (CSV files, or every demonstration of NPZ bundles), handed
    out in the order given; :class:`NoDemonstration` when they run out."""

    def __init__(self, paths: Sequence[str | Path]):
        from .demos import load_bundle, load_csv

        self.demos = []
        for p in paths:
            p = Path(p)
            if p.suffix.lower() == ".npz":
                self.demos.extend(load_bundle(p).demonstrations)
            elif p.suffix.lower() == ".csv":
                self.demos.append(load_csv(p))
            else:
                raise ValueError(f"{p}: expected a .csv demonstration or an .npz bundle")
        if not self.demos:
            raise ValueError("FileDemonstrator: no demonstrations given")
        self.next = 0

    def demonstrate(self, worksite, cell, start_pose, collision):
        if self.next >= len(self.demos):
            raise NoDemonstration(f"all {len(self.demos)} recorded demonstrations used")
        d = self.demos[self.next]
        self.next += 1
        return d


# ------------------------------------------------------------------------------- expert
class ExpertDemonstrator:
    """The obstacle-aware scripted expert as a demonstrator (deterministic from `seed`).

    Parameters
    ----------
    seed : int
        Seed of its random stream (combined with the cell and a call counter).
    clearance : float
        Margin (m) it keeps from the building-services obstacles (see gco.worksite.Worksite.fcl_scene).
    max_attempts : int, optional
        Routes tried per demonstration before :class:`NoDemonstration` (default: every route
        of :meth:`gco.expert.ObstacleAwareExpert.routes`).
    """

    def __init__(self, seed: int = 0, max_attempts: int | None = None,
                 clearance: float = DEFAULT_CLEARANCE):
        self.seed = int(seed)
        self.clearance = float(clearance)
        self.max_attempts = None if max_attempts is None else int(max_attempts)
        self.calls = 0
        self._experts: dict[str, ObstacleAwareExpert] = {}
        self._given: dict = {}   # the corrections given per refinement (scene, cell, start)
        self.last_attempts = 0

    def _expert(self, worksite: Worksite) -> ObstacleAwareExpert:
        key = str(worksite.path)
        if key not in self._experts:
            self._experts[key] = ObstacleAwareExpert(worksite, clearance=self.clearance)
        return self._experts[key]

    def close(self) -> None:
        for e in self._experts.values():
            e.world.close()
        self._experts.clear()

    def demonstrate(self, worksite, cell, start_pose, collision):
        """`collision` a gco.refine.Refusal (or a plain description): the expert learns from
        its history where the plans guided by its earlier corrections of this start failed
        (:meth:`gco.expert.ObstacleAwareExpert.learn`)."""
        expert = self._expert(worksite)
        rng = expert_rng(self.seed * 7919 + self.calls, tuple(cell))
        self.calls += 1
        history = tuple(getattr(collision, "history", ()))
        key = (str(worksite.path), tuple(cell), np.asarray(start_pose, float).round(6).tobytes())
        if len(history) <= 1 or key not in self._given:  # a new refinement
            self._given[key] = []
        try:
            T, P, _out, tried = expert.demonstrate_from(cell, start_pose, rng, self.max_attempts,
                                                        history, self._given[key])
        except DemonstrationFailed as exc:
            raise NoDemonstration(str(exc), exc.obstacle) from None
        self._given[key].append(expert.last)
        self.last_attempts = tried
        return _to_demo(T, P)
