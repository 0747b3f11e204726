"""A scripted expert that installs a tile the way the paper's human operator does.

The motion, in the frame of the target cell (grid plane z0, tees along x and y):

1. start: the tile level under the grid (its top 0.26-0.34 m below the grid plane), somewhere
   near the target cell on the robot's side;
2. approach under the cell, twisting the tile by psi (36-44 degrees, in the operator's one
   habitual direction: ``Expert.twist_sign``; demonstrations that a cylinder averages must
   agree on the strategy, the average of a +40 and a -40 degree twist is a tee-parallel tilt
   that never passes) so that its
   tilt axis u runs psi off the tees. (Installers twist by ~25 degrees; with this robot's
   tool, normal to the tile under its centre, a 25 degree twist leaves under 5 mm between the
   tile or the tool and the tees at the tightest moment, 36-44 degrees leaves 8-18 mm.);
3. tilt by theta0 (42-50 degrees) about u, the edge on the robot's side up: the upper edge
   is just under the opening;
4. insert: slide the tile up its own plane, so its slice through the grid plane (the "band")
   stays in one place in the opening, then, once the tool has crossed the grid plane, pivot
   about that band while still sliding, the tilt easing to theta1 (21-24 degrees) by the time
   the lower edge leaves the flanges. (A rigid 45 degree slide cannot finish: the tool, normal
   to the tile, would have to cross the grid plane 297.5 / cos(theta) from the lower edge,
   outside the opening; easing the tilt keeps it inside.)
5. raise the lower edge above the webs while levelling the tile;
6. over the cell, undo the twist and lower the tile onto the flanges.

Human-like variation, all from one seed: start position and yaw, twist, tilt magnitudes,
where the band sits in the opening, segment durations with minimum-jerk speed profiles and a
random speed factor, idle pauses at some keyframes, low-pass filtered hand jitter (fading out
during the final seating, as a person slows down there) and small orientation recording noise.

Start distribution (kept away from the experiments' test starts): the expert draws from its
own numpy Generator seeded with ``(seed, cell)`` through ``SeedSequence(..., spawn_key=EXPERT)``,
so no experiment seed stream can reproduce it; its starts lie 0.10-0.30 m horizontally from the
cell centre on the robot's side with the tile top 0.26-0.34 m under the grid. Phase 1 starts are
sampled on the first cross-section of the learned cylinder and phase 2 starts outside it, by the
experiments' own seeded samplers.

Every demonstration the expert keeps is (1) collision-free in the FCL scene (tile and robot
links, through IK) and (2) executed in PyBullet to a seated success; otherwise the next random
draw is tried.

:class:`ObstacleAwareExpert` is the expert made obstacle-aware, for corrective demonstrations
(:class:`gco.demonstrators.ExpertDemonstrator`): from a given start it searches its routes in
turn (:class:`Route`: lower or higher passes, either side, a later or earlier rise, the other
twist sign), each with a draw of its other choices, and gives the first that is collision free
in the obstacle scene grown by a clearance, keeps the tile the start clearance from the robot
and seats the tile in PyBullet; told where the plans of its earlier corrections were refused,
it passes there farther; when no route clears, it names the obstacle that blocks them and how
close the best came.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from ._pose import pose, quat_axis_angle, quat_mul, slerp
from .worksite import DEFAULT_CLEARANCE, Worksite

EXPERT_STREAM = 0x6578_7065  # "expe": spawn key that separates the expert's random stream
#: Where the expert starts (tcp): horizontal distance from the target cell centre toward the
#: robot (m), angle off that direction (rad), and depth of the tile top under the grid plane (m).
#: Experiment samplers should stay out of it (or at least use their own seed streams).
START_REGION = {"radius": (0.10, 0.30), "angle": (-0.6, 0.6), "depth": (0.26, 0.34)}
RATE = 50.0                  # Hz, recording rate


class _Middle:
    """Stands in for a numpy Generator and draws the middle of every range (random(): 0.5)."""

    def uniform(self, low=0.0, high=1.0, size=None):
        mid = (np.asarray(low, float) + np.asarray(high, float)) / 2
        return float(mid) if size is None else np.full(size, mid)

    def random(self, size=None):
        return 0.5 if size is None else np.full(size, 0.5)


@dataclass
class ExpertParams:
    """One random draw of the expert's free choices."""

    psi: float            # twist of the tile (rad), signed
    theta0: float         # tilt during the insertion (rad)
    theta1: float         # tilt when the lower edge leaves the flanges (rad)
    band: np.ndarray      # band point from the cell centre: (toward the robot, along the tees) m
    start: np.ndarray     # start tcp position (world)
    start_yaw: float      # start yaw of the tile (rad)
    hover: float          # gap between the tile underside and the web top while levelled (m)
    speed: float          # speed factor (1 = nominal)
    pauses: np.ndarray    # idle seconds after each keyframe
    jitter: float         # hand jitter amplitude (m)
    orientation_noise: float  # recording noise (rad)
    roll: float = 0.0     # roll about the tile's length (rad): rectangular tiles slid lengthwise
    route: "Route | None" = None  # a correction's way from its start (ObstacleAwareExpert)


def expert_rng(seed: int, cell: tuple[int, int]) -> np.random.Generator:
    """The expert's own random stream for (seed, cell)."""
    ss = np.random.SeedSequence(entropy=[int(seed), int(cell[0]), int(cell[1])],
                                spawn_key=(EXPERT_STREAM,))
    return np.random.Generator(np.random.PCG64(ss))


class Expert:
    """The scripted demonstrator for one worksite."""

    def __init__(self, worksite: Worksite, robot=None, scene=None, twist_sign: float = 1.0):
        self.ws = worksite
        self.robot = robot
        self.scene = scene
        # One installer twists the tile the same way every time. Demos twisted both ways would
        # average (Markley) to no twist at all: a tilt about a tee, which never passes the grid.
        if twist_sign not in (1.0, -1.0):
            raise ValueError(f"twist_sign must be +1 or -1, got {twist_sign}")
        self.twist_sign = float(twist_sign)

    # --- geometry of the cell frame ---------------------------------------------------------
    def cell_axes(self, cell: tuple[int, int], psi: float) -> tuple[np.ndarray, np.ndarray, float]:
        """(u, n, beta_t): n points (horizontally) toward the robot, psi off the nearest tee
        normal; u = n turned -90 degrees is the tilt axis."""
        c = self.ws.cell_center(*cell)
        b = self.ws.base_pose[:2] - c[:2]
        beta = math.atan2(b[1], b[0])
        beta_t = round(beta / (math.pi / 2)) * (math.pi / 2)
        a = beta_t + psi
        n = np.array([math.cos(a), math.sin(a), 0.0])
        u = np.array([math.sin(a), -math.cos(a), 0.0])
        return u, n, beta_t

    def sides(self, beta_t: float) -> tuple[float, float, float, float]:
        """(chord, length, opening along the chord, opening across it) for the robot's side
        beta_t: the tile's edges lie along u and n (its yaw is the twist), so the side along n
        (the way it slides) is its x side when the robot is along x of the cell, else its y side.
        Square tiles in square cells give chord == length."""
        k = int(round(beta_t / (math.pi / 2))) % 2  # 0: n along x, 1: n along y
        size, opening = self.ws.tile_size, self.ws.opening
        return (float(size[1 - k]), float(size[k]), float(opening[1 - k]), float(opening[k]))

    def rolls(self, cell: tuple[int, int]) -> bool:
        """True when the tile slides toward the robot along its longer side. Twisted, such a
        tile drifts sideways as it slides, (length / 2) / cos(theta1) sin(psi) by the end of the
        pivot: for a 2 x 4 ft tile more than half the 2 ft opening, so the arm would meet the
        long tees. The expert then rolls it about its length instead (psi = 0): it crosses with
        its long edges, spanning chord cos(roll) + thickness sin(roll) across (gco.minimum_roll),
        and slides straight toward the robot."""
        _, _, beta_t = self.cell_axes(cell, 0.0)
        chord, length, _, _ = self.sides(beta_t)
        return length > chord

    def check_passage(self, cell: tuple[int, int]) -> None:
        """ValueError when the expert's habit cannot pass this cell's opening: twisted (TWIST at
        TILT), the tile's slice through the tees (gco.slice_fits) would not fit at either end
        of the habit's twist at its least tilt (the slice only narrows as the tilt grows);
        rolled, not even on edge."""
        from . import _core

        _, _, beta_t = self.cell_axes(cell, 0.0)
        chord, _, o_u, o_n = self.sides(beta_t)
        if self.rolls(cell):
            try:
                _core.minimum_roll(chord, float(self.ws.tile_size[2]), o_u)
            except RuntimeError as exc:
                raise ValueError(f"cell {tuple(cell)}: {exc}") from None
            return
        width = _core.slice_width(float(self.ws.tile_size[2]), math.radians(self.TILT[0]),
                                  self.ws.tee_depth)
        for twist in self.TWIST:
            if not _core.slice_fits(chord, width, math.radians(twist), [o_u, o_n]):
                raise ValueError(
                    f"cell {tuple(cell)}: the tile's {chord:.4f} m side across the robot's "
                    f"direction cannot pass the {o_u:.4f} x {o_n:.4f} m opening twisted "
                    f"{twist:g} degrees at a {self.TILT[0]:g} degree tilt (the expert twists "
                    f"{self.TWIST[0]:g}-{self.TWIST[1]:g} degrees); use cells whose direction "
                    "from the robot runs along the tile's long side")

    def band_shift(self, beta_t: float, theta1: float, psi: float) -> float:
        """Offset (m, toward the robot) of the band of a twisted rectangular tile. At the end of
        the pivot the arm crosses the grid plane (length / 2 + 4 mm / sin(theta1)) / cos(theta1)
        past the band, along n (psi off the robot's direction); this keeps that crossing as far
        inside the near flange as for a tile whose length is its chord (exactly 0 for a square
        tile in a square cell)."""
        chord, length, o_u, o_n = self.sides(beta_t)
        return (o_n - o_u) / 2.0 - (length - chord) / 2.0 / math.cos(theta1) * math.cos(psi)

    #: a rolled tile: degrees of roll beyond the least that fits, and how far (m) inside the
    #: near flange the arm crosses the grid plane at the end of the pivot (a twisted square
    #: tile's 70-86 mm)
    ROLL_MARGIN = (4.0, 8.0)
    #: ... and its tilt (degrees) when its lower edge leaves the flanges: the tool, at the
    #: tile's centre, is then (length / 2) sin(theta1) above the grid plane and the arm under
    #: it leans sideways with the roll, so a long tile eases further than a twisted one; not
    #: below 12: the rolled long edge, (chord / 2) sin(roll) under the middle of the tile, would
    #: dip into the near tee's web (seen at 10)
    ROLL_EASE = (12.0, 15.0)
    ARM_INSIDE = (0.19, 0.21)

    def tool_orientation(self, u: np.ndarray, yaw: float, theta: float) -> np.ndarray:
        """Tile yawed by `yaw`, then tilted by theta about u (the robot's side up)."""
        return quat_mul(quat_axis_angle(u, theta), quat_axis_angle((0, 0, 1), yaw))

    def nominal_draw(self, cell: tuple[int, int]) -> ExpertParams:
        """The draw at the middle of every range of :meth:`draw` (no pauses): the expert's
        typical demonstration of `cell`, e.g. for checking a scene before drawing at all."""
        return self.draw(_Middle(), cell)

    #: the habit: twist and insertion tilt (degrees)
    TWIST = (36.0, 44.0)
    TILT = (42.0, 50.0)

    # --- random draw ------------------------------------------------------------------------
    def draw(self, rng: np.random.Generator, cell: tuple[int, int]) -> ExpertParams:
        self.check_passage(cell)
        rng.random()  # (was the twist's sign; kept so the other draws stay as they were)
        psi = self.twist_sign * math.radians(rng.uniform(*Expert.TWIST))
        theta0 = math.radians(rng.uniform(*Expert.TILT))
        theta1 = math.radians(rng.uniform(21.0, 24.0))
        band = np.array([rng.uniform(-0.053, -0.037), rng.uniform(-0.024, -0.012)])
        u, n, beta_t = self.cell_axes(cell, psi)
        band[0] += self.band_shift(beta_t, theta1, psi)
        c = self.ws.cell_center(*cell)
        r = rng.uniform(*START_REGION["radius"])
        ang = rng.uniform(*START_REGION["angle"])
        dirn = n * math.cos(ang) + u * math.sin(ang)
        depth = rng.uniform(*START_REGION["depth"])
        start = c + r * dirn
        start[2] = self.ws.plane_height - depth - float(self.ws.tile_size[2])
        prm = ExpertParams(
            psi=psi, theta0=theta0, theta1=theta1, band=band, start=start,
            start_yaw=math.radians(rng.uniform(-8.0, 8.0)), hover=rng.uniform(0.012, 0.025),
            speed=rng.uniform(0.8, 1.25), pauses=rng.uniform(0, 1, 9) * (rng.random(9) < 0.35),
            jitter=rng.uniform(0.0005, 0.0015), orientation_noise=math.radians(rng.uniform(0.05, 0.2)))
        if self.rolls(cell):
            self._roll(prm, rng, beta_t)
        return prm

    def _roll(self, prm: ExpertParams, rng: np.random.Generator, beta_t: float) -> None:
        """Turns a draw into the rolled insertion (see rolls): no twist, a roll in the habit's
        direction, and the band on the cell's centre line, placed so the arm crosses the grid
        plane ARM_INSIDE inside the near flange at the end of the pivot."""
        from . import _core

        chord, length, o_u, o_n = self.sides(beta_t)
        least = _core.minimum_roll(chord, float(self.ws.tile_size[2]), o_u)
        prm.psi = 0.0
        prm.roll = self.twist_sign * (least + math.radians(rng.uniform(*self.ROLL_MARGIN)))
        prm.theta1 = math.radians(rng.uniform(*self.ROLL_EASE))
        reach = (length / 2 + 0.004 / math.sin(prm.theta1)) / math.cos(prm.theta1)
        prm.band = np.array([o_n / 2 - reach - rng.uniform(*self.ARM_INSIDE),
                             rng.uniform(-0.002, 0.002)])

    # --- the motion -------------------------------------------------------------------------
    def keyframes(self, cell: tuple[int, int], prm: ExpertParams) -> list[tuple[np.ndarray, float]]:
        """Tool0 keyframes (pose, duration of the segment that ends there, s)."""
        ws = self.ws
        t_tile = float(ws.tile_size[2])
        z0 = ws.plane_height
        c = ws.cell_center(*cell)
        u, n, beta_t = self.cell_axes(cell, prm.psi)
        half = self.sides(beta_t)[1] / 2  # half the tile's side along n, the way it slides
        yaw = prm.psi  # the tile's edges along u and n
        z = np.array([0.0, 0.0, 1.0])
        # the band point, in grid-aligned axes: e0 toward the robot, e_par along the tees
        # across it (mirrored with the sign of the twist)
        e0 = np.array([math.cos(beta_t), math.sin(beta_t), 0.0])
        e_par = np.array([-math.sin(beta_t), math.cos(beta_t), 0.0])
        B = (np.array([c[0], c[1], z0]) + prm.band[0] * e0
             + math.copysign(1.0, prm.psi) * prm.band[1] * e_par)

        def d(theta):
            return math.cos(theta) * n + math.sin(theta) * z

        if prm.roll == 0.0:
            def orient(theta):
                return self.tool_orientation(u, yaw, theta)
            corner = 0.0
        else:  # rolled about its length (n), then tilted about u
            def orient(theta):
                return quat_mul(quat_axis_angle(u, theta), quat_axis_angle(n, prm.roll))
            # how far a corner lies beyond the middle of its edge, up or down
            corner = self.sides(beta_t)[0] / 2 * abs(math.sin(prm.roll))

        def at_band(w, theta):
            return pose(B - w * d(theta), orient(theta))

        th0, th1 = prm.theta0, prm.theta1
        gap = 0.03
        w_start = (half * math.sin(th0) + t_tile * math.cos(th0) + gap + corner) / math.sin(th0)
        p_tilted = at_band(w_start, th0)
        # level directly under the tilted pose, deep enough to tilt in place
        p_level = pose(p_tilted[:3], orient(0.0))
        frames = [(pose(prm.start, quat_axis_angle(z, prm.start_yaw)), 0.0),
                  (p_level, 2.5), (p_tilted, 2.0)]
        # insertion: slide at theta0 until the tool is at the grid plane ...
        frames.append((at_band(0.0, th0), 2.5))
        # ... then pivot about the band while sliding until the lower edge is out
        w_end = -(half + 0.004 / math.sin(th1))
        for k in range(1, 5):
            s = k / 4
            frames.append((at_band(s * w_end, th0 + (th1 - th0) * s), 0.8))
        # raise the lower edge above the webs, easing the tilt (the lower edge stays put)
        L0 = B - w_end * d(th1) + (-half) * d(th1)  # lower edge point now
        e_top = ws.web_top + prm.hover + corner - L0[2]
        th_r = th1 * 0.6
        for k in range(1, 3):
            s = k / 2
            th = th1 + (th_r - th1) * s
            L = L0 + np.array([0, 0, e_top * s])
            frames.append((pose(L + half * d(th), orient(th)), 0.8))
        # level while moving over the cell (the tile is above the webs now), then untwist; a
        # rolled tile levels and unrolls at once (rolled at hover its corner is in the webs)
        hover_z = ws.web_top + prm.hover
        level = orient(0.0) if prm.roll == 0.0 else np.array([0.0, 0.0, 0.0, 1.0])
        frames.append((pose([c[0], c[1], hover_z], level), 2.0))
        frames.append((pose([c[0], c[1], hover_z], [0, 0, 0, 1]), 1.2))
        _, tool_target = ws.cell_target(*cell)
        frames.append((pose([c[0], c[1], tool_target[2] + 0.004], [0, 0, 0, 1]), 1.5))
        frames.append((tool_target, 0.8))
        return frames

    def nominal_path(self, cell, prm: ExpertParams, rate: float = RATE, rng=None,
                     noise: bool = True, frames=None) -> tuple[np.ndarray, np.ndarray]:
        """Samples the keyframe motion at `rate`: times (N,) and tcp poses (N, 7).

        Minimum-jerk timing per segment, idle pauses, hand jitter and orientation noise (when
        `noise`). The last sample is exactly the seated tool pose. `frames` replaces
        keyframes(cell, prm) (a route with extra via points)."""
        frames = self.keyframes(cell, prm) if frames is None else frames
        poses, times = [frames[0][0]], [0.0]
        t = 0.0
        dt = 1.0 / rate
        for i in range(1, len(frames)):
            a, _ = frames[i - 1]
            b, dur = frames[i]
            dur = dur / prm.speed
            steps = max(2, int(round(dur * rate)))
            for k in range(1, steps + 1):
                s = k / steps
                s = 10 * s**3 - 15 * s**4 + 6 * s**5  # minimum jerk
                poses.append(pose(a[:3] + s * (b[:3] - a[:3]), slerp(a[3:], b[3:], s)))
                t += dur / steps
                times.append(t)
            idle = float(prm.pauses[(i - 1) % len(prm.pauses)]) if i < len(frames) - 2 else 0.0
            for _ in range(int(idle * rate)):
                t += dt
                times.append(t)
                poses.append(poses[-1].copy())
        P = np.array(poses)
        T = np.array(times)
        if noise and rng is not None:
            n = len(P)
            # fade the hand out over the final seating (the last ~3 s) and at the start
            fade = np.clip((T[-1] - T) / 3.0, 0.0, 1.0)
            raw = rng.normal(0.0, 1.0, (n, 3))
            kernel = np.exp(-np.linspace(-2, 2, 25) ** 2)
            kernel /= np.sqrt(np.sum(kernel**2))
            smooth = np.stack([np.convolve(raw[:, j], kernel, mode="same") for j in range(3)], 1)
            P[:, :3] += prm.jitter * smooth * fade[:, None] * 0.5
            for i in range(n):
                if fade[i] <= 0:
                    continue
                axis = rng.normal(size=3)
                ang = abs(rng.normal(0.0, prm.orientation_noise)) * fade[i]
                P[i, 3:] = quat_mul(quat_axis_angle(axis, ang), P[i, 3:])
        P[:, 3:] /= np.linalg.norm(P[:, 3:], axis=1, keepdims=True)
        # quaternions continuous in sign, for readers that interpolate naively
        for i in range(1, len(P)):
            if np.dot(P[i, 3:], P[i - 1, 3:]) < 0:
                P[i, 3:] *= -1
        return T, P


@dataclass
class Attempt:
    """What happened to one random draw (kept for the report of generate_demos)."""

    params: ExpertParams
    stage: str        # "fcl_tile", "ik", "fcl_robot", "clearance", "keep_out", "pybullet", "kept"
    detail: str = ""
    obstacle: str = ""                 # what it hit, when something did
    body: str = ""
    poses: np.ndarray | None = None    # the refused path (tool poses), for how close it came
    joints: np.ndarray | None = None   # ... and its joint path when IK had solved it


class DemonstrationFailed(RuntimeError):
    """A demonstration refused by a check; `obstacle` and `body` name what collided, when
    something did."""

    def __init__(self, message: str, obstacle: str = "", body: str = "", joints=None):
        super().__init__(message)
        self.obstacle = obstacle
        self.body = body
        self.joints = joints


_AT_WAYPOINT = re.compile(r" at waypoint (\d+)$")


def rejection_summary(attempts: "list[Attempt]", most: int = 3) -> str:
    """What rejected the draws, the most frequent first: each distinct reason (the check's
    detail without its waypoint) with the waypoints it happened at and how many of the draws,
    e.g. "link_3 hits cross_tee_4_flange at waypoint 0 in 25 of 25 draws"."""
    rejected = [a for a in attempts if a.stage != "kept"]
    if not rejected:
        return "no draw was tried"
    groups: dict[str, list[int]] = {}
    for a in rejected:
        detail = a.detail or a.stage
        m = _AT_WAYPOINT.search(detail)
        key = detail[:m.start()] if m else detail
        groups.setdefault(key, []).append(int(m.group(1)) if m else -1)
    parts = []
    for key, wps in sorted(groups.items(), key=lambda kv: -len(kv[1]))[:most]:
        at = sorted({w for w in wps if w >= 0})
        where = ("" if not at else f" at waypoint {at[0]}" if len(at) == 1
                 else f" at waypoints {at[0]}-{at[-1]}")
        parts.append(f"{key}{where} in {len(wps)} of {len(rejected)} draws")
    if len(groups) > most:
        n = len(groups) - most
        parts.append(f"{n} other reason{'s' if n > 1 else ''}")
    return "; ".join(parts)


def _ik_options(seed: int):
    from . import _core

    return _core.IkOptions(rng_seed=int(seed) % (2**63))


class VerifiedExpert(Expert):
    """The expert with its checks: FCL (tile and robot links) and a PyBullet execution.

    Parameters
    ----------
    worksite : Worksite
    world : gco.sim.World, optional
        A PyBullet world to execute in (one is created, headless, when omitted).
    """

    def __init__(self, worksite: Worksite, world=None, twist_sign: float = 1.0):
        from . import _core as core
        from .sim import World

        robot = worksite.robot()
        super().__init__(worksite, robot, worksite.fcl_scene(robot), twist_sign)
        self.core = core
        self.tile_scene = worksite.fcl_scene()
        self.world = world if world is not None else World(worksite)
        self.attempts: list[Attempt] = []

    def seed_configuration(self, tool_pose: np.ndarray, seed: int = 0) -> np.ndarray:
        """An elbow-up configuration reaching `tool_pose`, found from the nominal pose turned
        toward the target (a1) so every demonstration starts in the same arm posture."""
        from .sim import seed_configuration

        try:
            return seed_configuration(self.robot, self.ws, tool_pose, seed)
        except RuntimeError as exc:
            raise DemonstrationFailed(f"ik: {exc}") from None

    def check(self, cell, T: np.ndarray, P: np.ndarray, seed: int = 0):
        """Runs every check; returns (joint path, outcome) or raises DemonstrationFailed with
        the stage that rejected it."""
        rep = self.tile_scene.sweep_poses(P, True, False)
        if not rep.collision_free:
            f = rep.first
            raise DemonstrationFailed(f"fcl_tile: tile hits {f.obstacle} at waypoint {f.waypoint}",
                                      f.obstacle, f.body)
        q_seed = self.seed_configuration(P[0], seed)
        ik = self.robot.inverse_kinematics_path(P, q_seed, options=_ik_options(seed))
        if not ik.ok():
            status = ik.status[ik.first_failure]
            raise DemonstrationFailed(f"ik: IK {getattr(status, 'name', status)} "
                                      f"at waypoint {ik.first_failure}")
        q = np.asarray(ik.q)
        rep = self.scene.sweep_joints(q, True, False)
        if not rep.collision_free:
            f = rep.first
            raise DemonstrationFailed(f"fcl_robot: {f.body} hits {f.obstacle} at waypoint {f.waypoint}",
                                      f.obstacle, f.body, q)
        self.check_joints(q, P)
        out = self.world.execute(q, cell, robot=self.robot)
        if not out.success:
            raise DemonstrationFailed(f"pybullet: {out.status}: {out.message}")
        return q, out

    def check_joints(self, q: np.ndarray, P: np.ndarray) -> None:
        """Checks of the joint path beyond the sweep, before PyBullet (none here; see
        ObstacleAwareExpert): raises DemonstrationFailed."""

    def demonstrate(self, cell: tuple[int, int], rng: np.random.Generator, max_attempts: int = 25,
                    human=None):
        """One verified demonstration for `cell`: (times, poses, outcome). Each rejected draw is
        recorded in self.attempts and replaced by the next draw from `rng`. `human` (a
        gco.human.HumanModel other than ideal) moves the hand as that person: the trembling path
        is what is verified, and the tracker's noise is added to the recording only."""
        from . import human as hm

        people = {}

        def candidates():
            for _ in range(max_attempts):
                prm = self.draw(rng, cell)
                if human is None or human.ideal:
                    yield (prm, *self.nominal_path(cell, prm, rng=rng))
                    continue
                hd = hm.draw(human, rng)
                prm.speed = rng.uniform(*human.speed)
                frames = hm.human_frames(self.keyframes(cell, prm), human, hd, rng)
                prm.pauses = hm.pause_schedule(human, hd, len(frames), rng)
                T, P = self.nominal_path(cell, prm, noise=False, frames=frames)
                P = hm.tremble(T, P, hd, rng, self.ws, self.ws.cell_target(*cell)[1], RATE)
                people[id(prm)] = hd
                yield prm, T, P

        before = len(self.attempts)
        found = self.first_verified(cell, candidates(), rng)
        if found is None:
            raise DemonstrationFailed(f"no verified demonstration for cell {tuple(cell)} in "
                                      f"{max_attempts} draws: "
                                      + rejection_summary(self.attempts[before:]))
        prm, T, P, out, _ = found
        self.attempts.append(Attempt(prm, "kept", f"vd {out.volumetric_difference * 1e6:.2f} cm^3"))
        if id(prm) in people:  # what the tracker records of the verified motion
            hd = people[id(prm)]
            P = hm.tracker_noise(P, hd.tracker, hd.tracker_angle, rng)
        return T, P, out

    def first_verified(self, cell, candidates, rng: np.random.Generator):
        """(params, times, poses, outcome, tried) of the first candidate (params, times, poses)
        that passes check(), or None; every rejection is recorded in self.attempts."""
        for tried, (prm, T, P) in enumerate(candidates, start=1):
            try:
                q, out = self.check(cell, T, P, seed=int(rng.integers(0, 2**31)))
            except DemonstrationFailed as exc:
                stage, _, detail = str(exc).partition(": ")
                self.attempts.append(Attempt(prm, stage, detail, exc.obstacle, exc.body,
                                             P if exc.obstacle else None, exc.joints))
                continue
            self.last_joints = q
            return prm, T, P, out, tried
        return None


def generate_demos(worksite: Worksite, seed: int, cells=None, per_cell: int = 4, out_dir=None,
                   log=print, human: str = "ideal", verified: list | None = None):
    """The bundled set: `per_cell` verified demonstrations for each demonstration cell, by the
    human model `human` (gco.human: ideal, typical, poor).

    Returns (demos, cells, names). With out_dir, writes one CSV per demonstration and
    demos.npz (atomically). Reproducible byte for byte from `seed`. `verified`, a list, gets
    each demonstration's verified joint path: the motion the checks passed, which the
    recording (with the tracker's noise) only approximates."""
    from .human import human_model

    model = human_model(human)
    from .demos import _demonstration, replace_set

    cells = list(cells) if cells is not None else list(worksite.demonstration_cells)
    expert = VerifiedExpert(worksite)
    demos, cell_list, names = [], [], []
    try:
        for cell in cells:
            rng = expert_rng(seed, cell)
            for i in range(per_cell):
                before = len(expert.attempts)
                T, P, out = expert.demonstrate(cell, rng, human=model)
                if verified is not None:
                    verified.append(expert.last_joints)
                rejected = [a for a in expert.attempts[before:] if a.stage != "kept"]
                name = f"cell_{cell[0]}_{cell[1]}_demo_{i}"
                log(f"{name}: {len(P)} samples, {T[-1]:.1f} s, volumetric difference "
                    f"{out.volumetric_difference * 1e6:.2f} cm^3"
                    + (f" ({len(rejected)} draws rejected: "
                       + ", ".join(a.stage for a in rejected) + ")" if rejected else ""))
                demos.append(_demonstration(T, P[:, :3], P[:, 3:]))
                cell_list.append(tuple(cell))
                names.append(name)
    finally:
        expert.world.close()
    if out_dir is not None:
        replace_set(out_dir, demos, cell_list, names, scene=worksite.path.name, seed=seed)
    return demos, cell_list, names


# ------------------------------------------------------------------------------- obstacles
@dataclass(frozen=True)
class Route:
    """One way from a correction's start to the cell, as a worker tries them in turn.

    altitude: "straight" (no change of height on the way), "low" (down first, across under
    everything) or "high" (up first, across just under the grid); side: 0 the direct line,
    +1 / -1 a detour to its left / right (seen from above, looking from the start to the
    cell); twist: +1 the habit's twist sign, -1 the other; rise: "late" (across at the
    route's height, then up under the cell) or "early" (up on the way).

    Routes made for one obstacle (`clear_of`, an obstacle name) take their heights and sides
    from its box: altitude "under" (the tile's top under its bottom), "over" (the tile's
    underside over its top) or "around" (level, round its end on `side`, the tile's half
    diagonal clear of it); "insert" (an obstacle in the plenum) the direct line. Each takes
    the insertion (twist, tilt, band) that passes the obstacle farthest."""

    altitude: str = "straight"
    side: int = 0
    twist: int = 1
    rise: str = "late"
    clear_of: str = ""

    def __str__(self) -> str:
        parts = [f"{self.altitude} {self.clear_of}" if self.clear_of else self.altitude]
        if self.side:
            parts.append("detour " + ("left" if self.side > 0 else "right"))
        parts.append(f"rise {self.rise}")
        if self.twist < 0:
            parts.append("other twist")
        return ", ".join(parts)


@dataclass
class Given:
    """A correction the expert gave: its route and its verified joint path."""

    route: Route
    joints: np.ndarray
    poses: np.ndarray


class ObstacleAwareExpert(VerifiedExpert):
    """The scripted expert, checked in an obstacle scene, starting from a given pose.

    A correction is searched route by route (:meth:`routes`), not redrawn at random: lower or
    higher passes, the other side of an obstacle, a later or earlier rise, and last the other
    twist sign (it disagrees with the other demonstrations, whose average it then pulls toward
    no twist at all); each route with its own draw of the expert's free choices, widened
    (twist, insertion tilt, band). Every candidate is checked with the honest model before it
    is given: the FCL scene with the building services grown by the clearance (tile, robot
    links, the tile inside a link, self-collision), the tile kept the start clearance
    (PlannerOptions.start_clearance) from every link but the holding ones along the whole path
    (Scene.check_robot_clearance, the start check's own rule), then PyBullet.

    Refusals of the plans guided by earlier corrections (:meth:`demonstrate_from`'s
    `refusals`) make the next one differ where the plan failed: an obstacle the plan hit must
    be passed farther than the refused correction passed it where the plan failed (by
    KEEP_OUT_STEP, over the samples within NEAR of the plan's failing tool position, measured
    with FCL's distance to that obstacle alone), the tile kept ROBOT_STEP farther from the robot
    per refusal against a link, and the routes already given are tried last. When no route
    keeps all that room, the search is repeated with new draws asking for half of it (RELAX),
    then none (a new route still comes first): a worker gives the best correction there is
    rather than none."""

    #: depth (m) of the tool under the lower end of the approach when it goes low, and how far
    #: under the grid plane (m) the tile's top stays when it goes high
    TRANSIT_DEPTH = (0.0, 0.08)
    HIGH_GAP = (0.06, 0.12)
    #: sideways offset (m) of a detour's middle
    DETOUR = 0.35
    #: twist and insertion tilt (degrees) of a correction: wider than the expert's habit
    TWIST = (36.0, 50.0)
    TILT = (30.0, 66.0)
    #: how much farther (m) than the refused correction the next one keeps from what the plan
    #: hit: a building-services obstacle, a tee of the grid (the tile passes those with about
    #: 1 cm to spare), and the robot's own links (added to the start clearance per refusal)
    KEEP_OUT_STEP = {"obstacle": 0.015, "grid": 0.002}
    #: ... there: within this distance (m) of the refused plan's tool where it failed
    NEAR = 0.20
    ROBOT_STEP = 0.008
    #: the fractions of the learnt room asked for, in turn
    RELAX = (1.0, 0.5, 0.0)
    #: the heights in the order tried. Low first where something hangs below the grid: a
    #: person told the plan hits something there goes under it on purpose (measured with the
    #: paper's first-waypoint shift, seeds 0-2: sprinkler 25/30 refined straight first, 30/30
    #: low first). Straight first with everything in the plenum: a detour below the grid
    #: avoids nothing there and adds path the other demonstrations lack, which DTW compresses
    #: into jumps of the aligned correction (duct_over_cell.toml: 28/30 low first, 30/30
    #: straight first).
    ALTITUDES = ("low", "straight", "high")
    ALTITUDES_PLENUM = ("straight", "low", "high")

    def __init__(self, worksite: Worksite, world=None, clearance: float = DEFAULT_CLEARANCE):
        from . import _core

        super().__init__(worksite, world)
        # a person keeps some distance from pipes and ducts: check with them grown
        self.clearance = float(clearance)
        self.scene = worksite.fcl_scene(self.robot, clearance=clearance)
        self.tile_scene = worksite.fcl_scene(clearance=clearance)
        self.below = any(_lowest_z(size, at) < worksite.plane_height
                         for _, size, at in worksite.obstacles)
        self.altitudes = self.ALTITUDES if self.below else self.ALTITUDES_PLENUM
        self.start_clearance = float(_core.PlannerOptions().start_clearance)
        self.robot_clearance = self.start_clearance
        #: (obstacle, tool position or None, least distance (m)): where refused plans hit
        #: something, the room the next correction keeps there (see learn)
        self.keep_out: list[tuple[str, np.ndarray | None, float]] = []
        self._alone: dict[str, object] = {}
        self.last: Given | None = None

    # --- the routes -------------------------------------------------------------------------
    def routes(self, away: int = 1, given=()) -> list[Route]:
        """Every route in the order tried: the habit's twist over the heights (ALTITUDES or
        ALTITUDES_PLENUM), the direct line then a detour to the `away` side then the other,
        rise late then early; the same again with new draws; then the other twist. Routes in
        `given` (corrections refused already) go last."""
        habit = [Route(a, side, 1, rise) for a in self.altitudes for side in (0, away, -away)
                 for rise in ("late", "early")]
        order = habit + habit + [Route(r.altitude, r.side, -1, r.rise) for r in habit]
        given = set(given)
        return [r for r in order if r not in given] + [r for r in order if r in given]

    def routes_clear_of(self, names, away: int = 1) -> list[Route]:
        """Routes made for each obstacle in `names` (the latest named first): below the grid,
        under it, round either end (the `away` side first), over it, rising late then early,
        then all that with the other twist; in the plenum, the direct line (rise late, early,
        and the other twist). Each takes the insertion that passes the obstacle farthest (see
        draw_from)."""
        out: list[Route] = []
        mine = {n: _lowest_z(size, at) < self.ws.plane_height for n, size, at in self.ws.obstacles}
        for name in dict.fromkeys(reversed(list(names))):
            if name not in mine:
                continue
            if not mine[name]:  # in the plenum: only the insertion meets it
                out += [Route("insert", 0, 1, "late", name), Route("insert", 0, 1, "early", name),
                        Route("insert", 0, -1, "late", name)]
                continue
            below = [Route(alt, side, 1, rise, name)
                     for alt, side in (("under", 0), ("around", away), ("around", -away), ("over", 0))
                     for rise in ("late", "early")]
            # the other twist swings the tile's low corner to the other side under the cell
            out += below + [Route(r.altitude, r.side, -1, r.rise, name) for r in below]
        return out

    def _box(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """(lowest, highest) corner of obstacle `name`'s axis-aligned bounds."""
        from itertools import product

        from ._pose import quat_rotate

        size, at = next((s, a) for n, s, a in self.ws.obstacles if n == name)
        half = np.asarray(size, float) / 2
        pts = np.array([at[:3] + quat_rotate(at[3:], half * np.array(c, float))
                        for c in product((-1, 1), repeat=3)])
        return pts.min(axis=0), pts.max(axis=0)

    def _vias_clear_of(self, route: Route, a: np.ndarray, b: np.ndarray, rng) -> list[np.ndarray]:
        """Via points of a route made for one obstacle (see Route)."""
        lo, hi = self._box(route.clear_of)
        t = float(self.ws.tile_size[2])
        room = self.clearance + rng.uniform(0.02, 0.06)
        d = b - a
        d[2] = 0.0
        length = max(float(np.linalg.norm(d)), 1e-9)
        u = d / length
        left = np.array([-u[1], u[0], 0.0])
        corners = np.array([[x, y] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])]) - a[:2]
        along = corners @ u[:2]
        # past the obstacle along the way: its far side plus the tile's half diagonal
        reach = float(np.linalg.norm(self.ws.tile_size[:2])) / 2 + room
        f_past = float(np.clip((along.max() + reach) / length, 0.0, 1.0))
        if route.altitude in ("under", "over"):
            h = lo[2] - t - room if route.altitude == "under" else hi[2] + room
            vias = [np.array([a[0], a[1], h])]
            if route.rise == "early" and f_past < 1.0:
                p = a + f_past * (b - a)
                vias.append(np.array([p[0], p[1], h]))
            else:
                vias.append(np.array([b[0], b[1], h]))
            return vias
        # around: level, beside the obstacle's extreme on that side, the tile clear of it
        across = corners @ left[:2]
        off = (across.max() if route.side > 0 else -across.min()) + reach
        f_mid = float(np.clip(along.mean() / length, 0.0, 1.0))
        mid = a + f_mid * (b - a) + route.side * off * left
        mid[2] = a[2] if route.rise == "late" else b[2]
        vias = [mid]
        if route.rise == "late":
            vias.append(np.array([b[0], b[1], a[2]]))
        return vias

    #: draws of the insertion compared for a route made for one obstacle
    INSERTION_DRAWS = 6

    def insertion_room(self, cell, prm: ExpertParams, name: str) -> float:
        """FCL distance (m) from obstacle `name` to the tile along the insertion of `prm`:
        from the level pose under the cell to the level tile over it (no approach, no noise)."""
        frames = self.keyframes(cell, prm)[1:-3]
        _, P = self.nominal_path(cell, prm, noise=False, frames=frames)
        return float(self.alone(name).sweep_poses(P[::2], False, True).min_distance)

    def draw_from(self, rng: np.random.Generator, cell, start_pose: np.ndarray,
                  route: Route) -> tuple[ExpertParams, list[np.ndarray]]:
        """A draw of the expert's choices from `start_pose` along `route`, and the via points
        of its approach. For a route made for one obstacle, the best of INSERTION_DRAWS draws:
        the one whose insertion passes the obstacle farthest (as a worker looks at it first)."""
        if not route.clear_of:
            return self._draw_one(rng, cell, start_pose, route)
        draws = [self._draw_one(rng, cell, start_pose, route) for _ in range(self.INSERTION_DRAWS)]
        return max(draws, key=lambda d: self.insertion_room(cell, d[0], route.clear_of))

    def _draw_one(self, rng, cell, start_pose, route: Route):
        prm = self.draw(rng, cell)
        prm.route = route
        prm.start = np.asarray(start_pose[:3], float).copy()
        # More twist and a flatter tilt keep the tile lower over the robot's side of the cell
        # (under a duct); the checks decide whether a draw still passes the opening.
        if not self.rolls(cell):  # (a rolled tile keeps its draw: see Expert.rolls)
            prm.psi = self.twist_sign * math.radians(rng.uniform(*self.TWIST))
            prm.theta0 = math.radians(rng.uniform(*self.TILT))
            prm.band = np.array([rng.uniform(-0.055, -0.035), rng.uniform(-0.026, -0.010)])
        if route.twist < 0:  # mirrored: band and rise follow the sign (see keyframes)
            prm.psi, prm.roll = -prm.psi, -prm.roll
        prm.hover = rng.uniform(0.012, 0.028)
        frames = self.keyframes(cell, prm)
        a = np.asarray(start_pose[:3], float)
        b = np.asarray(frames[1][0][:3], float)  # the level pose under the tilted one
        if route.clear_of and route.altitude != "insert":
            return prm, self._vias_clear_of(route, a, b, rng)
        if route.altitude == "low":
            h = min(a[2], b[2]) - rng.uniform(*self.TRANSIT_DEPTH)
        elif route.altitude == "high":
            top = self.ws.plane_height - float(self.ws.tile_size[2]) - rng.uniform(*self.HIGH_GAP)
            h = max(a[2], b[2], top)
        else:
            h = None
        early = route.rise == "early"
        if h is None:  # straight: the direct line (late), or up first and then across (early)
            vias = [np.array([a[0], a[1], b[2]])] if early else []
            h_mid = b[2] if early else (a[2] + b[2]) / 2
        else:  # to the route's height, across, then up under the cell (late) or on the way
            vias = [np.array([a[0], a[1], h])]
            h_mid = h
        if route.side:
            d = b - a
            left = np.array([-d[1], d[0], 0.0])
            left /= max(np.linalg.norm(left), 1e-9)
            mid = (a + b) / 2 + left * route.side * rng.uniform(0.5, 1.0) * self.DETOUR
            mid[2] = h_mid
            vias.append(mid)
        if h is not None and not early:
            vias.append(np.array([b[0], b[1], h]))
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

    # --- the checks -------------------------------------------------------------------------
    def alone(self, name: str):
        """The FCL scene of obstacle `name` alone (obstacle_scene), the tile and the robot:
        distances to that one obstacle."""
        if name not in self._alone:
            self._alone[name] = obstacle_scene(self.ws, name, self.robot)
        return self._alone[name]

    def distance_to(self, name: str, joints: np.ndarray | None, poses: np.ndarray,
                    near: np.ndarray | None = None) -> float:
        """Least distance (m, negative: penetration) of the path to obstacle `name`: robot and
        tile along `joints` when given, else the tile along `poses`; for the grid, before the
        tile is lowered into its seat (it rests on the flanges at the end). With `near` (a tool
        position), over the samples whose tool is within NEAR of it only (inf when none is)."""
        from .worksite import is_structure

        poses = np.asarray(poses)
        keep = np.ones(len(poses), bool)
        if is_structure(name):
            z = poses[:, 2]
            keep[max(2, int(np.argmax(z >= z.max() - 1e-3))):] = False
        if near is not None:
            keep &= np.linalg.norm(poses[:, :3] - np.asarray(near)[:3], axis=1) < self.NEAR
        if not keep.any():
            return math.inf
        sc = self.alone(name)
        if joints is not None:
            return float(sc.sweep_joints(np.asarray(joints)[keep], False, True).min_distance)
        return float(sc.sweep_poses(poses[keep], False, True).min_distance)

    def check_joints(self, q: np.ndarray, P: np.ndarray) -> None:
        """The tile the start clearance (more after refusals) from the robot at every sample,
        and farther than the keep-outs from the obstacles refused plans hit."""
        for i in range(len(q)):
            c = self.scene.check_robot_clearance(q[i], self.robot_clearance)
            if c is not None:
                raise DemonstrationFailed(
                    f"clearance: {c.body} within {self.robot_clearance * 1e3:.0f} mm of "
                    f"{c.obstacle} at waypoint {i}", c.obstacle, c.body, q)
        for name, near, least in self.keep_out:
            d = self.distance_to(name, q, P, near)
            if d < least:
                raise DemonstrationFailed(
                    f"keep_out: {d * 1e3:.0f} mm from {name} where a refused plan hit it, "
                    f"{least * 1e3:.0f} mm needed", name, "", q)

    def learn(self, refusals=(), given: "list[Given]" = (), share: float = 1.0) -> None:
        """Sets the checks from what validation refused: `refusals` (gco.refine.Refusal, in
        order) and `given`, the corrections given so far; a refusal of round k >= 1 is of a
        plan guided by given[k - 1]. `share` scales the room learnt (RELAX)."""
        from .worksite import is_structure

        self.robot_clearance = self.start_clearance
        self.keep_out = []
        for r in refusals if share > 0 else ():
            # the unrefined plan's refusal (round 0) asks for a correction, not for more room:
            # the corrections' own plans teach that
            if r.round < 1 or r.round > len(given):
                continue
            if r.kind in ("robot", "self"):
                self.robot_clearance += share * self.ROBOT_STEP
                continue
            if r.kind not in ("obstacle", "grid") or not r.obstacle:
                continue
            g = given[r.round - 1]
            step = self.KEEP_OUT_STEP["grid" if is_structure(r.obstacle) else "obstacle"]
            near = None if r.pose is None else np.asarray(r.pose, float)[:3]
            d = self.distance_to(r.obstacle, g.joints, g.poses, near)
            if math.isfinite(d):  # (the correction was not there at all: nothing to move)
                self.keep_out.append((r.obstacle, near, d + share * step))

    def away_side(self, cell, start_pose, refusals=()) -> int:
        """+1 or -1: the detour side away from the last obstacle a plan hit (left first when
        none is known)."""
        names = [r.obstacle for r in refusals if getattr(r, "obstacle", "")]
        boxes = {n: p for n, _, p in self.ws.boxes()}
        if not names or names[-1] not in boxes:
            return 1
        a = np.asarray(start_pose[:3], float)
        d = self.ws.cell_center(*cell)[:2] - a[:2]
        o = np.asarray(boxes[names[-1]][:2], float) - a[:2]
        return -1 if d[0] * o[1] - d[1] * o[0] > 0 else 1

    # --- the search -------------------------------------------------------------------------
    def demonstrate_from(self, cell, start_pose, rng: np.random.Generator,
                         max_attempts: int | None = None, refusals=(), given=()):
        """(times, poses, outcome, attempts) of the first route (:meth:`routes`) whose draw
        passes every check, after learning from `refusals` and `given` (:meth:`learn`);
        self.last is then the correction given. DemonstrationFailed when none does, naming
        what blocks the routes and how close the best came."""
        start_pose = np.asarray(start_pose, float)
        given = list(given)
        away = self.away_side(cell, start_pose, refusals)
        named = [r.obstacle for r in refusals if getattr(r, "obstacle", "")]
        order = self.routes_clear_of(named, away) + self.routes(away)
        done = {g.route for g in given}  # corrections refused already: tried last
        order = [r for r in order if r not in done] + [r for r in order if r in done]
        if max_attempts is not None:
            order = order[:max_attempts]

        def candidates():
            for route in order:
                prm, vp = self.draw_from(rng, cell, start_pose, route)
                yield (prm, *self.path_from(cell, prm, start_pose, vp, rng))

        before = len(self.attempts)
        count = 0
        for share in self.RELAX:
            self.learn(refusals, given, share)
            found = self.first_verified(cell, candidates(), rng)
            if found is not None:
                prm, T, P, out, tried = found
                self.last = Given(prm.route, self.last_joints, P)
                return T, P, out, count + tried
            count += len(order)  # (nothing learnt to relax: the routes again, new draws)
        tried = self.attempts[before:]
        raise DemonstrationFailed(f"no collision-free demonstration for cell {tuple(cell)} from "
                                  f"{np.round(start_pose[:3], 3).tolist()} in {len(tried)} draws "
                                  f"over {len({a.params.route for a in tried})} routes: "
                                  f"{self.blocking(tried)}" + rejection_summary(tried),
                                  *self.blocker(tried))

    def blocker(self, attempts) -> tuple[str, str]:
        """(obstacle, body) refusing the most routes ("", "" when none hit anything)."""
        hits: dict[str, set] = {}
        for a in attempts:
            if a.obstacle:
                hits.setdefault(a.obstacle, set()).add(a.params.route)
        if not hits:
            return "", ""
        name = max(hits, key=lambda n: len(hits[n]))
        body = next(a.body for a in attempts if a.obstacle == name)
        return name, body

    def blocking(self, attempts) -> str:
        """Which obstacle blocks every route (or the most), and how close the best of those
        came to it (FCL distance to that obstacle alone, its real shape): "" when no route hit
        anything."""
        from .worksite import is_structure

        name, _ = self.blocker(attempts)
        if not name:
            return ""
        routes = {a.params.route for a in attempts}
        mine = [a for a in attempts if a.obstacle == name]
        blocked = {a.params.route for a in mine}
        best, how = -math.inf, None
        for a in mine:
            d = self.distance_to(name, a.joints, a.poses)
            if d > best:
                best, how = d, a.params.route
        near = (f"comes within {best * 1e3:.1f} mm of it" if best >= 0
                else f"reaches {-best * 1e3:.1f} mm into it")
        which = "every route" if blocked == routes else f"{len(blocked)} of {len(routes)} routes"
        keep = max([least for n, _, least in self.keep_out if n == name],
                   default=0.0 if is_structure(name) else self.clearance)
        return (f"{name} blocks {which}; the closest ({how}) {near}"
                f"{'' if best < 0 else f' (the expert keeps {keep * 1e3:.0f} mm)'}; ")


def obstacle_scene(ws: Worksite, name: str, robot=None):
    """An FCL scene of the worksite's box `name` alone (its real shape), with the carried tile
    and, given, the robot: distances to that one obstacle. ValueError for an unknown name."""
    from . import _core

    boxes = [b for b in ws.boxes() if b[0] == name]
    if not boxes:
        raise ValueError(f"no obstacle '{name}' in {ws.path.name}")
    one = _core.Scene()
    one.add_obstacle(_core.OrientedBox(name, np.asarray(boxes[0][1], float),
                                       np.asarray(boxes[0][2], float)))
    one.set_carried(ws.fcl_scene().carried)
    if robot is not None:
        one.set_robot(robot)
    return one


def _lowest_z(size, at) -> float:
    """The lowest point of a box of full `size` at pose `at` (7,)."""
    from itertools import product

    from ._pose import quat_rotate

    half = np.asarray(size, float) / 2
    return float(at[2] + min(quat_rotate(at[3:], half * np.array(c, float))[2]
                             for c in product((-1, 1), repeat=3)))
