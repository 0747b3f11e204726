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
(:class:`gco.demonstrators.ExpertDemonstrator`): from a given start it varies its free choices
(via points of the approach, band, twist, tilt, hover, timing) and keeps the first draw that is
collision free in the obstacle scene grown by a clearance and seats the tile in PyBullet.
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
    stage: str        # "fcl_tile", "ik", "fcl_robot", "pybullet", "kept"
    detail: str = ""


class DemonstrationFailed(RuntimeError):
    pass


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
            raise DemonstrationFailed(f"fcl_tile: tile hits {f.obstacle} at waypoint {f.waypoint}")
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
            raise DemonstrationFailed(f"fcl_robot: {f.body} hits {f.obstacle} at waypoint {f.waypoint}")
        out = self.world.execute(q, cell, robot=self.robot)
        if not out.success:
            raise DemonstrationFailed(f"pybullet: {out.status}: {out.message}")
        return q, out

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
                _, out = self.check(cell, T, P, seed=int(rng.integers(0, 2**31)))
            except DemonstrationFailed as exc:
                stage, _, detail = str(exc).partition(": ")
                self.attempts.append(Attempt(prm, stage, detail))
                continue
            return prm, T, P, out, tried
        return None


def generate_demos(worksite: Worksite, seed: int, cells=None, per_cell: int = 4, out_dir=None,
                   log=print, human: str = "ideal"):
    """The bundled set: `per_cell` verified demonstrations for each demonstration cell, by the
    human model `human` (gco.human: ideal, typical, poor).

    Returns (demos, cells, names). With out_dir, writes one CSV per demonstration and
    demos.npz (atomically). Reproducible byte for byte from `seed`."""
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
        self.scene = worksite.fcl_scene(self.robot, clearance=clearance)
        self.tile_scene = worksite.fcl_scene(clearance=clearance)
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
        if not self.rolls(cell):  # (a rolled tile keeps its draw: see Expert.rolls)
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

        before = len(self.attempts)
        found = self.first_verified(cell, candidates(), rng)
        if found is not None:
            _, T, P, out, tried = found
            return T, P, out, tried
        raise DemonstrationFailed(f"no collision-free demonstration for cell {tuple(cell)} from "
                                  f"{np.round(start_pose[:3], 3).tolist()} in {max_attempts} draws: "
                                  + rejection_summary(self.attempts[before:]))


def _lowest_z(size, at) -> float:
    """The lowest point of a box of full `size` at pose `at` (7,)."""
    from itertools import product

    from ._pose import quat_rotate

    half = np.asarray(size, float) / 2
    return float(at[2] + min(quat_rotate(at[3:], half * np.array(c, float))[2]
                             for c in product((-1, 1), repeat=3)))
