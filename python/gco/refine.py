"""Human-in-the-loop refinement (paper Figs. 17-18).

:func:`refine` plans with GCOT; when the FCL validation reports a collision it asks a
:class:`gco.demonstrators.Demonstrator` for one new demonstration from the same start to the
target cell, adds it to the raw demonstrations, preprocesses (RDP, resampling, DTW) and
re-plans with
``PlannerOptions.guide`` set to the new demonstration's index and ``PlannerOptions.shift_ratio``
= rho; this repeats until the plan is collision free or ``max_rounds`` demonstrations have been
asked for. Every round is recorded in :class:`RefinementRound`.

Our reading of Eq. 10. The paper writes rho = n / |Gamma(1) D''(1)| and then says "the first
waypoint is determined by the demonstration data D''(1) and the shift ratio rho" so that "the new
robot trajectory will stay close to the new demonstration". Taken literally, rho would be a
number of samples over a length (not dimensionless) and would exceed 1 for any sub-metre
distance. We read it as what Fig. 17 draws: the first waypoint lies on the segment from the
centre axis Gamma(1) to the new demonstration's sample D''(1), a fraction rho of the way,

    p_1 = Gamma(1) + rho * (D''(1) - Gamma(1)),      0 <= rho <= 1,

(rho = 0 the axis, rho = 1 the demonstration itself), and the rest of the trajectory follows by
the similarity ratio of Eq. 3-5 from that waypoint. This is exactly what the C++ planner does
with ``guide`` and ``shift_ratio`` (cpp/include/gco/planner.hpp); when the start is inside the
cylinder or coplanar with section 0 the same shift is applied at the start section and the start
is connected to it. Python never re-implements the planning.

Our extension, the default here (``follow_guide=True``; ``False`` is the paper's literal
reading). Eq. 3-5 keep the first waypoint's angle in the section frames, so the trajectory
drifts away from a corrective demonstration that turns about the axis, and the critical
orientations stay the average of all demonstrations, of which the correction is one in five.
An obstacle the others pass through (a duct low over the cell) then stays in the way: measured
0/10 refined on the duct scene with the literal reading, 10/10 with the extension, with
corrective demonstrations found in every case (``gco experiment hitl [--no-follow-guide]``). With
``PlannerOptions.follow_guide`` the planner applies the shift at every section, to positions
(Gamma(s) + rho (D''(s) - Gamma(s))) and to the critical orientations (slerp from the average
toward D''(s)'s orientation by rho): the plan stays close to the new demonstration, as the paper
says it should, while rho < 1 still pulls it toward the consensus of the others.

The corrective demonstration is recorded at the target cell; the stored demonstrations belong to
the skill's own demonstration cell. Before it joins the set it is translated by the difference of
the two cell centres, so every demonstration of the set is expressed at the skill's cell (the
planner translates them all to the target again; translation is exactly invertible).

Refinement that uses what it learnt (ours). Every refused plan becomes a :class:`Refusal`: the
obstacle, the body that hit it, the waypoint and tool pose, and whether the tile met a
building-services obstacle, the grid or the robot itself. The demonstrator is told the latest
(a person sees its one line) with the whole history, so a demonstrator that learns (the
scripted expert, :meth:`gco.expert.ObstacleAwareExpert.learn`) gives a next correction that
differs where the last one's plan failed. After each correction rho is searched: the given
shift ratio first, then :data:`SHIFT_RATIOS`, the first plan that validates kept and reported
(``RefinementRound.shift_ratio``); every refused rho teaches the next round too. The paper's
reading (``follow_guide=False``) keeps rho fixed unless asked (``search_shift_ratio``).

Plans are validated in the worksite's FCL scene with the building-services obstacles grown by a
clearance (:meth:`gco.worksite.Worksite.fcl_scene`, :data:`gco.worksite.DEFAULT_CLEARANCE`);
the planner given to :func:`refine` carries that scene. Previewing and approving a plan is
:mod:`gco.approval`; the plan files are the block at the end of this module.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Callable, Sequence

import numpy as np

from . import _core
from .demonstrators import Demonstrator, NoDemonstration
from .skill import planner_options
from .worksite import Worksite

#: rho of Eq. 10 (see the module docstring)
DEFAULT_SHIFT_RATIO = 0.9
#: the shift ratios tried after a correction (the given one first, then these in order), the
#: first whose plan validates kept: near 1 the plan keeps to the verified correction, lower
#: it leans on the consensus of the other demonstrations
SHIFT_RATIOS = (1.0, 0.8, 0.7, 0.6)


# ------------------------------------------------------------------------------- feedback
@dataclass
class Refusal:
    """Where a plan was refused, for the next correction: what was hit and by what, at which
    waypoint and tool pose, and the kind: "obstacle" (a building-services obstacle), "grid"
    (the grid or the slab), "robot" (the tile against a robot link), "self" (a link against
    another), "ik" (no IK solution there) or "rejected" (by the approver). ``str()`` is the
    one line shown to a person; `history` holds every refusal of the refinement so far, this
    one last (a demonstrator that learns reads it)."""

    kind: str
    text: str
    obstacle: str = ""
    body: str = ""
    waypoint: int = -1
    pose: np.ndarray | None = None
    shift_ratio: float | None = None
    round: int = 0                   # the refinement round whose plan was refused
    history: tuple = ()

    def __str__(self) -> str:
        return self.text

    def __bool__(self) -> bool:
        return bool(self.text)

    def as_dict(self) -> dict:
        return dict(kind=self.kind, obstacle=self.obstacle, body=self.body,
                    waypoint=self.waypoint, shift_ratio=self.shift_ratio, round=self.round)


def refusal(plan, shift_ratio: float | None = None, round: int = 0) -> Refusal | None:
    """The Refusal of a plan validation refused, None for a plan that validated."""
    from .worksite import is_structure

    if plan.status == _core.PlanStatus.Ok:
        return None
    if plan.status == _core.PlanStatus.IkFailed:
        k = int(plan.first_ik_failure)
        return Refusal("ik", f"IK failed at waypoint {k}", waypoint=k,
                       pose=np.asarray(plan.poses[k], float) if 0 <= k < len(plan.poses) else None,
                       shift_ratio=shift_ratio, round=round)
    c = plan.collision.first
    kind = c.kind if c.kind in ("robot", "self") else "grid" if is_structure(c.obstacle) else "obstacle"
    k = int(c.waypoint)
    return Refusal(kind, describe_collision(plan), c.obstacle, c.body, k,
                   np.asarray(plan.poses[k], float) if 0 <= k < len(plan.poses) else None,
                   shift_ratio, round)


# ------------------------------------------------------------------------------- refinement
@dataclass
class RefinementRound:
    """One round: the plan that was validated and, if it collided, what was demonstrated."""

    round: int
    plan_status: str                 # status of the plan validated in this round
    collision: str = ""              # "body hit obstacle at waypoint k" ("" when none)
    demonstrated: str = ""           # what the demonstrator gave ("" when not asked)
    demonstration_samples: int = 0
    guide: int = -1                  # index of the guiding demonstration used by this plan
    plan_ms: float = 0.0
    demonstrate_s: float = 0.0
    shift_ratio: float | None = None  # rho of the plan kept (None: no guide yet)
    shift_ratios_tried: list = field(default_factory=list)
    refusals: list = field(default_factory=list)  # Refusal.as_dict() of every plan refused

    def as_dict(self) -> dict:
        return dict(self.__dict__)


@dataclass
class RefinementResult:
    """The final plan, the demonstrations it was planned from and every round."""

    plan: "_core.Plan"
    aligned: "_core.AlignedSet"
    demonstrations: list
    rounds: list[RefinementRound] = field(default_factory=list)
    guide: int = -1
    follow_guide: bool = True        # Eq. 10 at every section (ours) or the first waypoint only
    #: seconds from the first refusal to the validated plan (None: none refused, or none validated)
    refusal_to_plan_s: float | None = None
    blocked_by: str = ""             # the obstacle named when the demonstrator found no way

    @property
    def collision_free(self) -> bool:
        return self.plan.status == _core.PlanStatus.Ok

    @property
    def demonstrations_added(self) -> int:
        return sum(1 for r in self.rounds if r.demonstrated)

    def as_dict(self) -> dict:
        return dict(status=self.plan.status.name, guide=self.guide,
                    follow_guide=self.follow_guide, refusal_to_plan_s=self.refusal_to_plan_s,
                    blocked_by=self.blocked_by,
                    demonstrations_added=self.demonstrations_added,
                    rounds=[r.as_dict() for r in self.rounds])


def describe_collision(plan) -> str:
    if plan.status != _core.PlanStatus.Collision:
        return ""
    c = plan.collision.first
    return f"{c.body} hits {c.obstacle} at waypoint {c.waypoint}"


def _translated(demo, offset: np.ndarray):
    from .demos import _demonstration

    return _demonstration(np.asarray(demo.time, float),
                          np.asarray(demo.positions, float) + np.asarray(offset, float)[None, :],
                          np.asarray(demo.orientations, float))


def refine(planner, worksite: Worksite, demos_raw: Sequence, cell: tuple[int, int],
           start: np.ndarray, demonstrator: Demonstrator | None, max_rounds: int = 3,
           options=None, skill_cell: tuple[int, int] | None = None,
           shift_ratio: float = DEFAULT_SHIFT_RATIO, follow_guide: bool = True,
           seed: int = 0, preprocess_options=None, approve: Callable | None = None,
           search_shift_ratio: bool | None = None) -> RefinementResult:
    """Plan (GCOT), and on a refusal (a collision, an IK failure, or a rejection by `approve`)
    ask `demonstrator` for one new demonstration from `start` to `cell`, add it, re-preprocess,
    re-plan guided by it (Eq. 10, see the module docstring), re-validate; at most `max_rounds`
    new demonstrations.

    Parameters
    ----------
    planner : gco.Planner (robot and FCL scene of the obstacle worksite)
    demos_raw : the skill's raw demonstrations (gco.Demonstration), recorded at `skill_cell`
    cell : target cell; start : start tool pose (7,)
    demonstrator : a Demonstrator, or None to plan once without refinement. Its `collision`
        argument is a :class:`Refusal` (its str() the one line for a person; its `history`
        every refusal so far, for a demonstrator that learns where plans failed)
    options : gco.PlannerOptions (default: gco.skill.planner_options("GCOT", ...))
    skill_cell : the cell the raw demonstrations were recorded at (default: the worksite's
        demonstration cell for `cell`); corrective demonstrations are translated to it
    shift_ratio : rho of Eq. 10, the first tried after each correction
    follow_guide : sets ``options.follow_guide`` for every round: keep the whole re-planned
        trajectory rho of the way toward the corrective demonstration, positions and critical
        orientations (our extension, see the module docstring; the default here, while the
        C++ PlannerOptions default is the paper's reading); False shifts only the first
        waypoint, as the paper
    search_shift_ratio : after `shift_ratio`, try SHIFT_RATIOS in order and keep the first
        plan that validates (default: with follow_guide; the paper's reading keeps rho fixed)
    approve : optional callback(plan) -> bool, asked about each collision-free plan; a False
        answer counts as a rejection and leads to a corrective demonstration as a collision does

    Returns
    -------
    RefinementResult (never executes anything)
    """
    if max_rounds < 0:
        raise ValueError(f"max_rounds must be >= 0, got {max_rounds}")
    if not (0.0 <= shift_ratio <= 1.0):
        raise ValueError(f"shift_ratio must be in [0, 1], got {shift_ratio}")
    search = bool(follow_guide) if search_shift_ratio is None else bool(search_shift_ratio)
    ratios = [float(shift_ratio)] + ([r for r in SHIFT_RATIOS if r != shift_ratio] if search else [])
    cell = tuple(int(v) for v in cell)
    skill_cell = tuple(skill_cell) if skill_cell is not None else worksite.demonstration_cell_for(*cell)
    start = np.asarray(start, float)
    _, target = worksite.cell_target(*cell)
    offset = worksite.cell_center(*skill_cell) - worksite.cell_center(*cell)
    demos = list(demos_raw)
    pre_opt = preprocess_options or _core.PreprocessOptions()
    aligned = _core.preprocess(demos, pre_opt).aligned
    guide = -1
    rounds: list[RefinementRound] = []
    history: list[Refusal] = []
    first_refusal = None
    blocked = ""
    for k in range(max_rounds + 1):
        o = options if options is not None else planner_options("GCOT", worksite, seed)
        o.guide = guide
        o.follow_guide = bool(follow_guide)
        tried, refused, plans = [], [], []
        # rho means nothing without a guide: one plan
        for rho in (ratios if guide >= 0 else [ratios[0]]):
            o.shift_ratio = rho
            plans.append(planner.plan(aligned, start, target, o))
            tried.append(rho)
            r = refusal(plans[-1], rho if guide >= 0 else None, k)
            if r is None:
                break
            refused.append(r)
        # the one that validated, or (none did) the first rho's, which a person is told about
        plan = plans[-1] if len(refused) < len(plans) else plans[0]
        kept = tried[plans.index(plan)]
        rnd = RefinementRound(k, plan.status.name, describe_collision(plan), guide=guide,
                              plan_ms=float(sum(p.times.plan_ms for p in plans)),
                              shift_ratio=kept if guide >= 0 else None,
                              shift_ratios_tried=tried if guide >= 0 else [],
                              refusals=[r.as_dict() for r in refused])
        if plan.status == _core.PlanStatus.IkFailed:
            rnd.collision = f"IK failed at waypoint {int(plan.first_ik_failure)}"
        rounds.append(rnd)
        need = plan.status != _core.PlanStatus.Ok
        if not need and approve is not None and not approve(plan):
            rnd.collision = "rejected by the approver"
            refused.append(Refusal("rejected", rnd.collision, round=k))
            need = True
        if need and first_refusal is None:
            first_refusal = time.perf_counter()
        if not need or demonstrator is None or k == max_rounds:
            break
        # the first rho's refusal is the one a person is told; all of them teach
        history.extend(refused)
        told = replace(refused[0], history=tuple(history))
        t0 = time.perf_counter()
        try:
            new = demonstrator.demonstrate(worksite, cell, start, told)
        except NoDemonstration as exc:
            rnd.demonstrated = ""
            rnd.collision += f" (no demonstration: {exc})"
            blocked = getattr(exc, "obstacle", "")
            break
        rnd.demonstrate_s = time.perf_counter() - t0
        rnd.demonstrated = f"{type(demonstrator).__name__}: {len(new)} samples, {float(np.asarray(new.time)[-1]):.1f} s"
        rnd.demonstration_samples = len(new)
        demos.append(_translated(new, offset))
        # The correction differs from the others on purpose: never dropped as an outlier; its
        # index in the aligned set is its place among the kept demonstrations.
        pre_opt.trusted = [len(demos) - 1]
        pre = _core.preprocess(demos, pre_opt)
        aligned = pre.aligned
        guide = [int(k) for k in pre.report.kept].index(len(demos) - 1)
    res = RefinementResult(plan, aligned, demos, rounds, guide, bool(follow_guide))
    res.blocked_by = blocked
    if first_refusal is not None and not need:
        res.refusal_to_plan_s = time.perf_counter() - first_refusal
    return res
