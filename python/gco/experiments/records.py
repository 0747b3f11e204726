"""The one case record and the one result record of every experiment."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np


@dataclass
class Case:
    """One planning + execution case: a method, a target cell, a start and its seed.

    `scene` is the worksite file of the case (None: the experiment's own scene); the skill of
    `skill_cell` is adapted to `target_cell`, chosen as `skill_choice` says
    (:meth:`gco.worksite.SkillChoice.as_dict`; None when the case uses its own cell's skill)."""

    index: int
    method: str
    skill_cell: tuple[int, int]
    target_cell: tuple[int, int]
    start: np.ndarray          # tcp pose (7,)
    seed: int
    scene: str | None = None
    skill_choice: dict | None = None

    def as_dict(self) -> dict:
        d = asdict(self)
        if self.skill_choice is None:
            del d["skill_choice"]
        d["skill_cell"] = list(self.skill_cell)
        d["target_cell"] = list(self.target_cell)
        d["start"] = [float(v) for v in self.start]
        if self.scene is None:
            del d["scene"]
        else:
            d["scene"] = Path(self.scene).name
        return d


@dataclass
class Result:
    """What one case gave: the outcome class (Table 1's, or ``planned`` when not executed),
    the plan's status and timings, and for a refined plan what the refinement took."""

    case: Case
    status: str
    plan_status: str
    plan_ms: float
    times: dict
    volumetric_difference: float = float("nan")
    message: str = ""
    predicted_collision: str = ""   # what the FCL validation predicted ("" when nothing)
    # Refined plans only (None / 0 otherwise, and left out of as_dict()): each round's
    # RefinementRound.as_dict(), the corrective demonstrations used, the demonstrator's time.
    refinement: list | None = None
    rounds: int = 0
    demonstrate_s: float = 0.0
    # Measured cells only (None otherwise, and left out of as_dict()): the estimate's error
    # against the real cell (gco.sensing.CellEstimate.error) and the measurement itself.
    sensing: dict | None = None

    @property
    def predicted(self) -> bool:
        return bool(self.predicted_collision)

    def as_dict(self) -> dict:
        d = {k: v for k, v in asdict(self).items() if k != "case"}
        if self.refinement is None:
            for k in ("refinement", "rounds", "demonstrate_s"):
                del d[k]
        if self.sensing is None:
            del d["sensing"]
        d["case"] = self.case.as_dict()
        return d
