"""Human-in-the-loop refinement (paper Figs. 17-18) and plan approval.

Refinement
----------
:func:`refine` plans with GCOT; when the FCL validation reports a collision it asks a
:class:`Demonstrator` for one new demonstration from the same start to the target cell, adds it
to the raw demonstrations, preprocesses (RDP, resampling, DTW) and re-plans with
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

Demonstrators
-------------
- :class:`KeyboardDemonstrator`: a person at the keyboard (the PyBullet GUI recorder of
  :mod:`gco.teleop`); needs a display.
- :class:`FileDemonstrator`: pre-recorded CSV or NPZ demonstrations, handed out in order.
- :class:`ExpertDemonstrator`: the scripted expert (:mod:`gco.expert`) made obstacle-aware: it
  varies its free choices (via points of the approach, band, twist, tilt, hover, timing) from a
  seed and keeps the first draw that is collision free in the obstacle scene's FCL scene (tile
  and robot links) and seats the tile in PyBullet.

Validation margin
-----------------
:func:`validation_scene` builds the FCL scene plans are validated in, with the building-services
obstacles (not the grid) grown by a clearance, 5 mm by default (:data:`DEFAULT_CLEARANCE`); the
obstacle-aware expert keeps the same margin. At 0 (FCL's own 0.5 mm contact tolerance only) an
accepted refined plan can graze the duct drop in PyBullet, which sees contacts about 1 mm
sooner: seen in one of 30 cases while the drop was being placed and in the test suite's seed
11; with the final scenes ``gco experiment hitl`` (seed 0) refines 30/30 at both 0 and 5 mm.

Approval
--------
:func:`preview` writes a rendered strip of the planned execution (PyBullet TinyRenderer,
headless) and the cylinder plot, and plays the plan in the PyBullet GUI when asked and a
display exists. :func:`approve_and_execute` calls an approval callback before anything is
executed: a callback that returns False prevents execution; one that raises propagates and
nothing is executed (all files written by this module are written atomically).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Protocol, Sequence, runtime_checkable

import numpy as np

from . import _core
from ._pose import pose
from .expert import DemonstrationFailed, ExpertParams, VerifiedExpert, expert_rng
from .worksite import Worksite

DEFAULT_SHIFT_RATIO = 0.9
#: Margin (m) around building-services obstacles, for validation and for the expert alike:
#: FCL's exact boxes against PyBullet's contacts (which see ~1 mm further) need a few mm.
DEFAULT_CLEARANCE = 0.005


# ------------------------------------------------------------------------------- protocol
@runtime_checkable
class Demonstrator(Protocol):
    """Gives one new demonstration, from `start_pose` to the seated pose in `cell`."""

    def demonstrate(self, worksite: Worksite, cell: tuple[int, int], start_pose: np.ndarray,
                    collision: str) -> "_core.Demonstration":
        """`collision` describes what the rejected plan hit ("" on a rejection without one)."""
        ...


class NoDemonstration(RuntimeError):
    """A demonstrator could not provide a demonstration (none left, none recorded, ...)."""


def _to_demo(T: np.ndarray, P: np.ndarray) -> "_core.Demonstration":
    from .demos import _demonstration

    return _demonstration(np.asarray(T, float), np.asarray(P[:, :3], float),
                          np.asarray(P[:, 3:], float))


def _poses(demo) -> np.ndarray:
    return np.hstack([np.asarray(demo.positions, float), np.asarray(demo.orientations, float)])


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
class ObstacleAwareExpert(VerifiedExpert):
    """The scripted expert, checked in an obstacle scene, starting from a given pose.

    On top of the expert's own variation it may route the approach through up to two via
    points (below the grid, the tile level), and it widens the twist, the insertion tilt and
    where the band sits in the opening."""

    #: depth (m) of the tool under the grid plane when the approach goes low, and the
    #: sideways offset (m) of a detour
    TRANSIT_DEPTH = (0.0, 0.08)
    DETOUR = 0.35
    #: twist and insertion tilt (degrees) of a correction: wider than the expert's habit
    TWIST = (36.0, 50.0)
    TILT = (38.0, 50.0)
    #: the order the draws cycle through the routes (0 straight, 1 low, 2 low with a detour),
    #: for a scene with building services below the grid. Low first: a person told that the
    #: plan hits something below the grid goes under it on purpose. A straight route that
    #: happens to pass (in sprinkler_pipe.toml it scrapes under the pipe by millimetres) is a
    #: poor guide: the re-planned trajectory loses that margin (measured with the paper's
    #: first-waypoint shift, seeds 0-2: sprinkler 25/30 refined straight first, 30/30 low first).
    ROUTES = (1, 1, 2, 0)
    #: ... and with everything in the plenum: a detour below the grid avoids nothing there and
    #: adds path the other demonstrations lack, which DTW compresses into jumps of the aligned
    #: correction (duct_over_cell.toml, seeds 0-2: 28/30 refined low first, 30/30 straight first).
    ROUTES_PLENUM = (0, 1, 1, 2)

    def __init__(self, worksite: Worksite, world=None, clearance: float = DEFAULT_CLEARANCE):
        super().__init__(worksite, world)
        # a person keeps some distance from pipes and ducts: check with them grown
        self.scene = validation_scene(worksite, self.robot, clearance)
        self.tile_scene = validation_scene(worksite, None, clearance)
        below = any(_lowest_z(size, at) < worksite.plane_height
                    for _, size, at in worksite.obstacles)
        self.routes = self.ROUTES if below else self.ROUTES_PLENUM

    def draw_from(self, rng: np.random.Generator, cell, start_pose: np.ndarray,
                  route: int) -> tuple[ExpertParams, list[np.ndarray]]:
        """A draw of the expert's choices from `start_pose`, and the via points of its approach:
        route 0 straight to the cell, 1 low (down first, across under everything, then up under
        the cell), 2 low with a sideways detour."""
        prm = self.draw(rng, cell)
        prm.start = np.asarray(start_pose[:3], float).copy()
        # More twist and a flatter tilt keep the tile lower over the robot's side of the cell
        # (under a duct); the check below decides whether a draw still passes the opening.
        prm.psi = self.twist_sign * math.radians(rng.uniform(*self.TWIST))
        prm.theta0 = math.radians(rng.uniform(*self.TILT))
        prm.band = np.array([rng.uniform(-0.055, -0.035), rng.uniform(-0.026, -0.010)])
        prm.hover = rng.uniform(0.012, 0.028)
        if route == 0:
            return prm, []
        frames = self.keyframes(cell, prm)
        a = np.asarray(start_pose[:3], float)
        b = np.asarray(frames[1][0][:3], float)  # the level pose under the tilted one
        low = min(a[2], b[2]) - rng.uniform(*self.TRANSIT_DEPTH)
        vias = [np.array([a[0], a[1], low])]
        if route == 2:
            d = b - a
            side = np.array([-d[1], d[0], 0.0])
            side /= max(np.linalg.norm(side), 1e-9)
            mid = (a + b) / 2 + side * rng.choice([-1.0, 1.0]) * rng.uniform(0.5, 1.0) * self.DETOUR
            vias.append(np.array([mid[0], mid[1], low]))
        vias.append(np.array([b[0], b[1], low]))
        return prm, vias

    def path_from(self, cell, prm: ExpertParams, start_pose: np.ndarray, vias, rng):
        """Keyframes with the start pose and via points, sampled as the expert does."""
        frames = self.keyframes(cell, prm)
        q0 = np.asarray(start_pose[3:], float)
        frames[0] = (pose(start_pose[:3], q0), 0.0)
        extra = []
        for v in vias:
            extra.append((pose(v, q0), 1.2))
        frames = frames[:1] + extra + frames[1:]
        T, P = self.nominal_path(cell, prm, rng=rng, frames=frames)
        P[0] = np.asarray(start_pose, float)
        return T, P

    def demonstrate_from(self, cell, start_pose, rng: np.random.Generator,
                         max_attempts: int = 40):
        """(times, poses, outcome, attempts) of the first draw that passes every check. Draws
        cycle through the routes in ROUTES or ROUTES_PLENUM order (see there)."""
        start_pose = np.asarray(start_pose, float)

        def candidates():
            for k in range(max_attempts):
                prm, vp = self.draw_from(rng, cell, start_pose, self.routes[k % len(self.routes)])
                yield (prm, *self.path_from(cell, prm, start_pose, vp, rng))

        found = self.first_verified(cell, candidates(), rng)
        if found is not None:
            _, T, P, out, tried = found
            return T, P, out, tried
        raise DemonstrationFailed(f"no collision-free demonstration for cell {tuple(cell)} from "
                                  f"{np.round(start_pose[:3], 3).tolist()} in {max_attempts} draws")


def _lowest_z(size, at) -> float:
    """The lowest point of a box of full `size` at pose `at` (7,)."""
    from itertools import product

    from ._pose import quat_rotate

    half = np.asarray(size, float) / 2
    return float(at[2] + min(quat_rotate(at[3:], half * np.array(c, float))[2]
                             for c in product((-1, 1), repeat=3)))


class ExpertDemonstrator:
    """The obstacle-aware scripted expert as a demonstrator (deterministic from `seed`).

    Parameters
    ----------
    seed : int
        Seed of its random stream (combined with the cell and a call counter).
    clearance : float
        Margin (m) it keeps from the building-services obstacles (see validation_scene).
    max_attempts : int
        Draws tried per demonstration before :class:`NoDemonstration`.
    """

    def __init__(self, seed: int = 0, max_attempts: int = 40,
                 clearance: float = DEFAULT_CLEARANCE):
        self.seed = int(seed)
        self.clearance = float(clearance)
        self.max_attempts = int(max_attempts)
        self.calls = 0
        self._experts: dict[str, ObstacleAwareExpert] = {}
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
        expert = self._expert(worksite)
        rng = expert_rng(self.seed * 7919 + self.calls, tuple(cell))
        self.calls += 1
        try:
            T, P, _out, tried = expert.demonstrate_from(cell, start_pose, rng, self.max_attempts)
        except DemonstrationFailed as exc:
            raise NoDemonstration(str(exc)) from None
        self.last_attempts = tried
        return _to_demo(T, P)


# ------------------------------------------------------------------------------- validation
GRID_PREFIXES = ("main_tee_", "cross_tee_", "slab")


def validation_scene(worksite: Worksite, robot=None, clearance: float = DEFAULT_CLEARANCE):
    """The FCL scene a plan is validated in before approval: the worksite's boxes with every
    building-services obstacle (not the grid, not the slab) grown by `clearance` (m) on each
    side, so an accepted plan passes them with at least that margin. The grid is not grown:
    the tile passes the opening with only ~1 cm to spare by design."""
    if not (clearance >= 0.0 and math.isfinite(clearance)):
        raise ValueError(f"clearance must be a finite number >= 0, got {clearance}")
    scene = _core.Scene()
    for name, size, p in worksite.boxes():
        if not name.startswith(GRID_PREFIXES):
            size = np.asarray(size, float) + 2.0 * clearance
        scene.add_obstacle(_core.OrientedBox(name, np.asarray(size, float), np.asarray(p, float)))
    scene.set_carried(_core.OrientedBox("tile", np.asarray(worksite.tile_size, float),
                                        worksite.tile_in_tool))
    if robot is not None:
        scene.set_robot(robot)
    return scene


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

    @property
    def collision_free(self) -> bool:
        return self.plan.status == _core.PlanStatus.Ok

    @property
    def demonstrations_added(self) -> int:
        return sum(1 for r in self.rounds if r.demonstrated)

    def as_dict(self) -> dict:
        return dict(status=self.plan.status.name, guide=self.guide,
                    follow_guide=self.follow_guide,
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
           seed: int = 0,
           preprocess_options=None, approve: Callable | None = None) -> RefinementResult:
    """Plan (GCOT), and on a collision (or a rejection by `approve`) ask `demonstrator` for one
    new demonstration from `start` to `cell`, add it, re-preprocess, re-plan guided by it
    (Eq. 10, see the module docstring), re-validate; at most `max_rounds` new demonstrations.

    Parameters
    ----------
    planner : gco.Planner (robot and FCL scene of the obstacle worksite)
    demos_raw : the skill's raw demonstrations (gco.Demonstration), recorded at `skill_cell`
    cell : target cell; start : start tool pose (7,)
    demonstrator : a Demonstrator, or None to plan once without refinement
    options : gco.PlannerOptions (default: experiments.planner_options("GCOT", ...))
    skill_cell : the cell the raw demonstrations were recorded at (default: the worksite's
        demonstration cell for `cell`); corrective demonstrations are translated to it
    follow_guide : sets ``options.follow_guide`` for every round: keep the whole re-planned
        trajectory rho of the way toward the corrective demonstration, positions and critical
        orientations (our extension, see the module docstring; the default here, while the
        C++ PlannerOptions default is the paper's reading); False shifts only the first
        waypoint, as the paper
    approve : optional callback(plan) -> bool, asked about each collision-free plan; a False
        answer counts as a rejection and leads to a corrective demonstration as a collision does

    Returns
    -------
    RefinementResult (never executes anything)
    """
    from .experiments import planner_options

    if max_rounds < 0:
        raise ValueError(f"max_rounds must be >= 0, got {max_rounds}")
    if not (0.0 <= shift_ratio <= 1.0):
        raise ValueError(f"shift_ratio must be in [0, 1], got {shift_ratio}")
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
    for k in range(max_rounds + 1):
        o = options if options is not None else planner_options("GCOT", worksite, seed)
        o.guide = guide
        o.shift_ratio = shift_ratio
        o.follow_guide = bool(follow_guide)
        plan = planner.plan(aligned, start, target, o)
        rnd = RefinementRound(k, plan.status.name, describe_collision(plan), guide=guide,
                              plan_ms=float(plan.times.plan_ms))
        rounds.append(rnd)
        need = plan.status != _core.PlanStatus.Ok
        if not need and approve is not None and not approve(plan):
            rnd.collision = "rejected by the approver"
            need = True
        if not need or demonstrator is None or k == max_rounds:
            break
        t0 = time.perf_counter()
        try:
            new = demonstrator.demonstrate(worksite, cell, start, rnd.collision)
        except NoDemonstration as exc:
            rnd.demonstrated = ""
            rnd.collision += f" (no demonstration: {exc})"
            break
        rnd.demonstrate_s = time.perf_counter() - t0
        rnd.demonstrated = f"{type(demonstrator).__name__}: {len(new)} samples, {float(np.asarray(new.time)[-1]):.1f} s"
        rnd.demonstration_samples = len(new)
        demos.append(_translated(new, offset))
        guide = len(demos) - 1  # preprocess keeps the input order
        aligned = _core.preprocess(demos, pre_opt).aligned
    return RefinementResult(plan, aligned, demos, rounds, guide, bool(follow_guide))


# ------------------------------------------------------------------------------- plan files
PLAN_FORMAT = "gco-plan-1"


#: Arrays of a plan record (stored as arrays in NPZ files, nested lists in JSON).
_PLAN_ARRAYS = ("joints", "poses", "cylinder_positions")


def plan_record(plan, worksite: Worksite, cell, start, extra: dict | None = None) -> dict:
    """What a plan file holds: the joint path and tool poses, the target cell, the scene,
    the status and the validation result, and the aligned demonstration positions the plan's
    cylinder was encoded from (``cylinder_positions``, with ``cylinder_minimum_radius``), so
    a preview of the file draws the very cylinder (:func:`cylinder_of`)."""
    cyl = plan.cylinder
    rec = dict(format=PLAN_FORMAT, scene=str(worksite.path), cell=[int(cell[0]), int(cell[1])],
               start=[float(v) for v in np.asarray(start, float)], method=plan.method.name,
               status=plan.status.name, start_case=plan.start_case.name,
               collision=describe_collision(plan), insertion=int(plan.insertion),
               critical_orientations=int(len(plan.critical_indices)),
               critical_indices=[int(i) for i in plan.critical_indices],
               times=plan.times.as_dict(),
               joints=np.asarray(plan.joints, float).tolist(),
               poses=np.asarray(plan.poses, float).tolist(),
               cylinder_positions=np.asarray(cyl.positions, float).tolist(),
               cylinder_minimum_radius=float(cyl.minimum_radius))
    if extra:
        rec.update(extra)
    return rec


def cylinder_of(record: dict):
    """The GeneralizedCylinder of a plan record, re-encoded (in C++, deterministically) from
    the positions it was encoded from, with its minimum radius and the other encoding settings
    at their defaults (the only ones Python plans with); positions only, no orientations (what
    the preview draws). None for a record without them."""
    P = record.get("cylinder_positions")
    if P is None:
        return None
    return _core.GeneralizedCylinder.encode(
        np.asarray(P, float), minimum_radius=float(record["cylinder_minimum_radius"]))


def save_plan(path: str | Path, record: dict) -> Path:
    """Writes a plan record atomically: JSON for .json, NPZ for .npz."""
    import io

    from .atomic import json_text, write_bytes

    path = Path(path)
    ext = path.suffix.lower()
    if ext == ".json":
        data = json_text(record, indent=1).encode()
    elif ext == ".npz":
        buf = io.BytesIO()
        meta = {k: v for k, v in record.items() if k not in _PLAN_ARRAYS}
        arrays = {k: np.asarray(record[k], float) for k in _PLAN_ARRAYS
                  if record.get(k) is not None}
        np.savez_compressed(buf, meta=np.array(json_text(meta, indent=0)), **arrays)
        data = buf.getvalue()
    else:
        raise ValueError(f"{path}: plan files end in .json or .npz")
    write_bytes(path, data)
    return path


def load_plan(path: str | Path) -> dict:
    """Reads a plan file (JSON or NPZ); ValueError for a missing, foreign or malformed file."""
    import json

    path = Path(path)
    if not path.is_file():
        raise ValueError(f"plan file not found: {path}")
    ext = path.suffix.lower()
    try:
        if ext == ".json":
            rec = json.loads(path.read_text())
        elif ext == ".npz":
            with np.load(path, allow_pickle=False) as z:
                rec = json.loads(str(z["meta"]))
                for k in _PLAN_ARRAYS:
                    if k in z.files:
                        rec[k] = z[k]
        else:
            raise ValueError(f"{path}: plan files end in .json or .npz")
    except (OSError, KeyError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: not a readable plan file ({exc})") from None
    if not isinstance(rec, dict) or rec.get("format") != PLAN_FORMAT:
        raise ValueError(f"{path}: not a gco plan file (format {PLAN_FORMAT!r} expected)")
    q = np.asarray(rec.get("joints"), float)
    if q.ndim != 2 or len(q) < 2 or not np.all(np.isfinite(q)):
        raise ValueError(f"{path}: 'joints' must be a finite (N >= 2, dof) array")
    rec["joints"] = q
    try:
        poses = np.asarray(rec.get("poses"), float)
    except (TypeError, ValueError):
        poses = np.empty(0)
    if poses.shape != (len(q), 7) or not np.all(np.isfinite(poses)):
        raise ValueError(f"{path}: 'poses' must be a finite ({len(q)}, 7) array, one tool pose "
                         "per row of 'joints'")
    rec["poses"] = poses
    cell = rec.get("cell")
    if not (isinstance(cell, (list, tuple, np.ndarray)) and len(cell) == 2
            and all(_is_int(v) for v in cell)):
        raise ValueError(f"{path}: 'cell' must be [row, col], got {cell!r}")
    rec["cell"] = tuple(int(v) for v in cell)
    if not isinstance(rec.get("scene"), str):
        raise ValueError(f"{path}: 'scene' must be the path of the plan's worksite")
    if not _is_int(rec.get("insertion", -1)) or not -1 <= int(rec.get("insertion", -1)) < len(q):
        raise ValueError(f"{path}: 'insertion' must be a waypoint index or -1")
    critical = rec.get("critical_indices", [])
    if not (isinstance(critical, (list, tuple, np.ndarray))
            and all(_is_int(i) and 0 <= int(i) < len(q) for i in critical)):
        raise ValueError(f"{path}: 'critical_indices' must be waypoint indices in [0, {len(q)})")
    if rec.get("cylinder_positions") is not None:
        try:
            P = np.asarray(rec["cylinder_positions"], float)
        except (TypeError, ValueError):
            P = np.empty(0)
        r = rec.get("cylinder_minimum_radius")
        if P.ndim != 3 or P.shape[0] < 3 or P.shape[1] < 2 or P.shape[2] != 3 \
                or not np.all(np.isfinite(P)) or isinstance(r, bool) \
                or not isinstance(r, (int, float)) or not 0 < r < 1:
            raise ValueError(f"{path}: 'cylinder_positions' must be a finite (m >= 3, n >= 2, 3) "
                             "array with 'cylinder_minimum_radius' in (0, 1) m")
        rec["cylinder_positions"] = P
    return rec


def _is_int(v) -> bool:
    return not isinstance(v, bool) and isinstance(v, (int, float, np.integer, np.floating)) \
        and float(v).is_integer()


# ------------------------------------------------------------------------------- approval
def preview(plan_or_record, worksite: Worksite, out_dir: str | Path, cell=None, robot=None,
            gui: bool = False, frames: int = 6) -> dict:
    """Writes ``preview_strip.png`` (the planned execution rendered headless by TinyRenderer)
    and ``preview_cylinder.png`` (for a record: its cylinder, re-encoded by :func:`cylinder_of`;
    records written before they kept it get the strip only); with `gui` and a display
    also plays the plan in the PyBullet GUI. Nothing is executed for real: the strip is a
    simulated run. Returns the paths written and the simulated outcome."""
    from .plots import cylinder_figure
    from .sim import render_execution

    out_dir = Path(out_dir)
    if isinstance(plan_or_record, dict):
        q = np.asarray(plan_or_record["joints"], float)
        poses = np.asarray(plan_or_record["poses"], float)
        cell = cell or plan_or_record["cell"]
        cylinder = cylinder_of(plan_or_record)
        insertion = int(plan_or_record.get("insertion", -1))
        critical = np.asarray(plan_or_record.get("critical_indices", []), int)
    else:
        q = np.asarray(plan_or_record.joints, float)
        poses = np.asarray(plan_or_record.poses, float)
        cylinder = plan_or_record.cylinder
        insertion = int(plan_or_record.insertion)
        critical = np.asarray(plan_or_record.critical_indices, int)
    if cell is None:
        raise ValueError("preview: the target cell is needed")
    robot = robot or worksite.robot()
    written = {}
    strip_path = out_dir / "preview_strip.png"
    outcome = render_execution(worksite, q, tuple(cell), strip_path, frames=frames, robot=robot)
    written["strip"] = str(strip_path)
    if cylinder is not None:
        demo_xyz = np.asarray(cylinder.positions)
        p = cylinder_figure(cylinder, demo_xyz, poses[:, :3], out_dir / "preview_cylinder.png",
                            insertion=insertion, critical=critical, start=poses[0, :3],
                            target=poses[-1, :3], title="plan preview: cylinder and trajectory")
        written["cylinder"] = str(p)
    if gui:
        from .teleop import has_display

        if has_display():
            from .sim import World

            with World(worksite, gui=True) as w:
                played = w.execute(q, tuple(cell), robot=robot)
            written["gui"] = f"played ({played.status})"
        else:
            written["gui"] = "no display"
    return dict(files=written, simulated=outcome.status)


def ask_terminal(prompt: str = "Execute this plan? [y/N] ", stream_in=None, stream_out=None) -> bool:
    """y/n in the terminal, defaulting to no (also on end of input)."""
    import sys

    stream_in = stream_in or sys.stdin
    stream_out = stream_out or sys.stdout
    stream_out.write(prompt)
    stream_out.flush()
    line = stream_in.readline()
    return line.strip().lower() in ("y", "yes")


@dataclass
class ApprovalResult:
    approved: bool
    outcome: object = None   # gco.sim.Outcome when executed


def approve_and_execute(q_path: np.ndarray, worksite: Worksite, cell, approve: Callable[[], bool],
                        world=None, robot=None) -> ApprovalResult:
    """Calls `approve()` first; executes in PyBullet only on True. An exception from `approve`
    propagates before anything runs."""
    if not approve():
        return ApprovalResult(False)
    from .sim import World

    robot = robot or worksite.robot()
    own = world is None
    world = world or World(worksite)
    try:
        out = world.execute(np.asarray(q_path, float), tuple(cell), robot=robot)
    finally:
        if own:
            world.close()
    return ApprovalResult(True, out)
