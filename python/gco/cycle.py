"""The cycle a cell runs for one tile, around the learnt skill: approach the feed, grip, lift the
tile off the feed's rails, transfer to the skill's start, the skill, release and settle, retract
down the seat's normal, transfer back under the feed. It starts and ends under the feed, so
cycles repeat.

The feed (``[feed]`` in a scene) is a presenter on the robot's platform: three rails hold one
tile face down at a fixed pose in the robot's base frame (:meth:`Feed.frame`), open toward the
robot, and a magazine refills them while the arm is at the grid. The tool takes the tile from below as it holds it at the grid. Why it
stands where the bundled scene puts it: this arm cannot hold a level tile lower than 0.70 m
under the grid in the posture it installs in (``tools/lowest_hold.py``), and from the feed's
posture (the same elbow-up family, the wrist straight up) the installing posture is one short
joint-space transfer away, with no configuration change for the controller to pass through.

The tool (``[tool]``) declares what a controller needs beyond the URDF: the tool's mass, centre
of mass and inertia (for KRL's ``$LOAD``, with the tile's), the vacuum output and the vacuum
switch input, the switch's timeout, and the cycle's stated waits and distances.

Python orchestrates, the core computes: IK paths (gco.Robot), OMPL transfers validated by the
FCL scene (gco.plan_transfer), the continuous sweeps (gco.Scene.sweep_joints) and the timing
(gco.timed_trajectory). Each motion part is timed from rest to rest; a stop between two parts is
a stretch of the trajectory where the joints hold still (the grip and the release are such
stops, of their stated durations).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ._pose import compose, inverse, pose, quat_axis_angle

#: the parts of a cycle, in order; GRIP and RELEASE are stops, the others motions
PARTS = ("approach", "grip", "lift", "transfer_in", "skill", "release", "retract", "transfer_out")
STOPS = ("grip", "release")
MOTIONS = tuple(p for p in PARTS if p not in STOPS)
#: the trajectory parts a plan without a cycle has
SKILL_ONLY = ("skill",)


@dataclass(frozen=True)
class Feed:
    """Where the tile is taken: the tcp pose that grips it, in the robot's base frame."""

    position: np.ndarray        # m, the tcp (the tile's underside centre) at the grip
    yaw: float = 0.0            # rad about the base's z
    lift: float = 0.05          # m straight up with the tile, off the rails
    approach: float = 0.05      # m straight up into contact, from under the tile
    slide: float = 0.40         # m out of the presenter's open side (toward the robot) and in
    rail: float = 0.03          # m, the rails' square section (the post's is twice it)


    def grip_pose(self, base_pose) -> np.ndarray:
        """The tcp's world pose at the grip (tile level, face down, the tool under it)."""
        return compose(np.asarray(base_pose, float),
                       pose(self.position, quat_axis_angle((0.0, 0.0, 1.0), self.yaw)))

    def frame(self, base_pose, tile_size) -> list:
        """The presenter as (name, size, pose) boxes, open toward the robot so that the arm
        reaches under the tile from its side: a post just beyond the tile's far edge (away from
        the robot's a1 axis) from the platform's deck up, and three rails at the tile's underside,
        along its far edge and along its two side edges for 60 % of the tile's depth. The rails'
        tops touch the tile at the grip. `rail` is the rails' and half the post's section."""
        grip = self.grip_pose(base_pose)
        hx, hy = (float(v) / 2 for v in np.asarray(tile_size, float)[:2])
        w = self.rail
        depth = 1.2 * hx  # 60 % of the tile's x side
        post_h = float(grip[2]) - float(np.asarray(base_pose, float)[2])
        parts = [("feed_post", [2 * w, 2 * w, post_h], [hx + w, 0.0, -post_h / 2]),
                 ("feed_rail_far", [w, 2 * hy, w], [hx - w / 2, 0.0, -w / 2]),
                 ("feed_rail_left", [depth, w, w], [hx - depth / 2, hy - w / 2, -w / 2]),
                 ("feed_rail_right", [depth, w, w], [hx - depth / 2, -hy + w / 2, -w / 2])]
        return [(name, np.array(size, float), compose(grip, pose(at))) for name, size, at in parts]


@dataclass(frozen=True)
class Tool:
    """What the controller needs of the tool beyond the URDF, and the cycle's stated times."""

    mass: float = 8.0                                   # kg, the tool alone
    com: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 0.10]))   # m, flange
    inertia: np.ndarray = field(default_factory=lambda: np.array([0.06, 0.06, 0.03]))  # kg m^2 at com
    vacuum_output: int = 1                              # $OUT[n]
    vacuum_switch: int = 1                              # $IN[n]
    switch_timeout: float = 2.0                         # s
    grip: float = 0.5                                   # s after the switch, before lifting
    settle: float = 1.0                                 # s after the release
    retract: float = 0.10                               # m down the seat's normal
    stop: float = 0.1                                   # s, the exact stop between other parts



def payload(tool: Tool, tile_size, tile_mass: float, tcp_in_flange: np.ndarray,
            with_tile: bool = True) -> tuple[float, np.ndarray, np.ndarray]:
    """KRL's $LOAD of the tool (and the held tile): mass (kg), centre of mass (m) and the
    principal moments of inertia about it (kg m^2), in the flange frame (tool0), the tile a
    uniform box whose underside centre is at the tcp, its axes the tcp's."""
    if not with_tile:
        return tool.mass, tool.com.copy(), tool.inertia.copy()
    a, b, c = (float(v) for v in tile_size)
    tile_com = compose(np.asarray(tcp_in_flange, float), pose([0.0, 0.0, c / 2]))[:3]
    m = tool.mass + tile_mass
    com = (tool.mass * tool.com + tile_mass * tile_com) / m
    tile_j = tile_mass / 12.0 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
    J = np.zeros(3)
    for mass, centre, own in ((tool.mass, tool.com, tool.inertia), (tile_mass, tile_com, tile_j)):
        d = centre - com
        J += own + mass * (d @ d - d * d)  # parallel axes, the diagonal
    return m, com, J


# ------------------------------------------------------------------------------- the cycle
@dataclass
class CyclePlan:
    """The motion parts of one cycle (joint paths), the stops between them, and what was found
    on the way (transfer results, for the figures)."""

    parts: dict                      # motion name -> (N_k, dof) joint path
    stops: dict                      # junction after a motion part -> stop (s)
    transfers: dict                  # transfer_in / transfer_out -> gco.TransferResult
    ok: bool = True
    reason: str = ""


class CycleFailed(RuntimeError):
    """A cycle that cannot be completed (a part without a clear path): which part, and why."""


def _line(robot, scene, start_q, poses, what: str):
    """The IK path through `poses` from `start_q` (a straight tool motion), proven by the
    scene's continuous sweep; CycleFailed names what stops it."""
    ik = robot.inverse_kinematics_path(np.asarray(poses, float), np.asarray(start_q, float))
    if not ik.ok():
        raise CycleFailed(f"{what}: IK fails at waypoint {ik.first_failure}")
    q = np.asarray(ik.q, float)
    sweep = scene.sweep_joints(q, True, False)
    if not sweep.collision_free:
        f = sweep.first
        raise CycleFailed(f"{what}: {f.body} hits {f.obstacle} at waypoint {f.waypoint}")
    return q


def _straight(p0: np.ndarray, direction: np.ndarray, length: float, step: float = 0.005) -> np.ndarray:
    n = max(2, int(math.ceil(length / step)) + 1)
    s = np.linspace(0.0, length, n)
    out = np.tile(np.asarray(p0, float), (n, 1))
    out[:, :3] += s[:, None] * np.asarray(direction, float)[None, :]
    return out


def cycle_scene(worksite, robot, carry: bool, seated=None, feed_tile: bool = False, installed=()):
    """The FCL scene of one part of a cycle: the worksite's (grid, obstacles, the feed's frame)
    with the robot, the tile carried or not, and as obstacles the tiles `installed` (poses), the
    one just `seated` (a pose) and the next one waiting on the feed."""
    from . import _core

    s = worksite.fcl_scene(robot, carry_tile=carry)
    boxes = [(f"installed_{i}", p) for i, p in enumerate(installed)]
    if seated is not None:
        boxes.append(("seated_tile", seated))
    if feed_tile:
        boxes.append(("feed_tile", compose(worksite.feed.grip_pose(worksite.base_pose),
                                           worksite.tile_in_tool)))
    for name, p in boxes:
        s.add_obstacle(_core.OrientedBox(name, np.asarray(worksite.tile_size, float),
                                         np.asarray(p, float)))
    return s


def plan_cycle(worksite, robot, skill_q: np.ndarray, cell, seed: int = 0, installed=(),
               options=None) -> CyclePlan:
    """The cycle around the skill's joint path `skill_q` for target `cell`. `installed`: tile
    poses already seated (obstacles, as the tile just seated is for the retract and the way
    back). `options`: gco.TransferOptions (seeded from `seed`). CycleFailed names the part
    that has no clear path."""
    from . import _core

    feed, tool = worksite.feed, worksite.tool
    if feed is None:
        raise ValueError(f"{worksite.path}: the scene declares no [feed]: a cycle starts there")
    skill_q = np.asarray(skill_q, float)
    opts = options if options is not None else _core.TransferOptions()
    opts.seed = int(seed)
    seat_tile, seat_tool = worksite.cell_target(*cell)
    holding = cycle_scene(worksite, robot, True, installed=installed)
    # the tile seated, the next one on the rails
    empty_out = cycle_scene(worksite, robot, False, seated=seat_tile, feed_tile=True,
                            installed=installed)
    approach, lift = feed_lines(worksite, robot, skill_q[0], installed, holding)

    parts, transfers = {"approach": approach, "lift": lift}, {}
    t_in = _core.plan_transfer(holding, robot, lift[-1], skill_q[0], opts)
    transfers["transfer_in"] = t_in
    if not t_in.ok():
        raise CycleFailed(f"transfer_in: {t_in.status.name} ({t_in.collision.body} at "
                          f"{t_in.collision.obstacle})")
    parts["transfer_in"] = np.asarray(t_in.path, float)
    parts["skill"] = skill_q
    # retract: down the seat's normal (the seated tool pose's -z), the tile left on the flanges
    normal = compose(seat_tool, pose([0, 0, 1.0]))[:3] - seat_tool[:3]
    parts["retract"] = _line(robot, empty_out, skill_q[-1],
                             _straight(robot.forward_kinematics(skill_q[-1]), -normal,
                                       tool.retract), "retract")
    t_out = _core.plan_transfer(empty_out, robot, parts["retract"][-1], approach[0], opts)
    transfers["transfer_out"] = t_out
    if not t_out.ok():
        raise CycleFailed(f"transfer_out: {t_out.status.name} ({t_out.collision.body} at "
                          f"{t_out.collision.obstacle})")
    parts["transfer_out"] = np.asarray(t_out.path, float)
    stops = {"approach": tool.grip, "lift": tool.stop, "transfer_in": tool.stop,
             "skill": tool.settle, "retract": tool.stop}
    return CyclePlan({k: parts[k] for k in MOTIONS}, stops, transfers)


def feed_lines(worksite, robot, like: np.ndarray, installed=(), holding=None):
    """The cycle's two straight lines at the feed, (approach, lift) joint paths, in the
    configuration of `like` (the skill's start): the tool into contact from under the tile,
    and the tile lifted off the rails, each also slid out of the presenter's open side.
    CycleFailed names what stops them (a wall or a column by the feed, in a room)."""
    feed = worksite.feed
    grip = feed.grip_pose(worksite.base_pose)
    up = compose(grip, pose([0, 0, 1.0]))[:3] - grip[:3]
    if holding is None:
        holding = cycle_scene(worksite, robot, True, installed=installed)
    empty_in = cycle_scene(worksite, robot, False, feed_tile=True, installed=installed)
    # the grip, in the skill's configuration (the signs of a3 and a5, as KUKA's Status): then
    # the transfers need no configuration change (a wrist flip through a5 = 0)
    q_grip = grip_configuration(robot, grip, np.asarray(like, float))
    # approach: from `approach` below the grip straight up into contact (no tile on the tool)
    # in and out through the presenter's open side: up (down) by lift (approach), then
    # horizontally toward the robot by slide, so that no transfer starts or ends by its rails
    inward = compose(grip, pose([-1.0, 0, 0]))[:3] - grip[:3]
    down = _straight(grip, -up, feed.approach)
    down = np.vstack([down, _straight(down[-1], inward, feed.slide)[1:]])
    approach = _line(robot, empty_in, q_grip, down, "approach")[::-1]
    rise = _straight(grip, up, feed.lift)
    rise = np.vstack([rise, _straight(rise[-1], inward, feed.slide)[1:]])
    lift = _line(robot, holding, q_grip, rise, "lift")
    return approach, lift


def same_configuration(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two joint vectors of a 6-axis arm are in one configuration: the elbow (a3) and
    the wrist (a5) bent the same way (KUKA's Status bits 1 and 2)."""
    return bool(np.sign(a[2]) == np.sign(b[2]) and np.sign(a[4]) == np.sign(b[4]))


def grip_configuration(robot, grip_pose: np.ndarray, like: np.ndarray) -> np.ndarray:
    """IK at `grip_pose` in the configuration of `like` (the skill's start): seeded from `like`
    with a1 turned to the grip's bearing, then with the wrist's last joint swept; CycleFailed
    when no solution in that configuration exists."""
    local = compose(inverse(np.asarray(robot.base_pose, float)), np.asarray(grip_pose, float))
    bearing = math.atan2(local[1], local[0])  # in the base frame: a1 turns from the base's x
    lo, hi = np.asarray(robot.lower_limits, float), np.asarray(robot.upper_limits, float)
    a1 = min((a for a in (-bearing, -bearing + 2 * math.pi, -bearing - 2 * math.pi)
              if lo[0] <= a <= hi[0]), key=lambda a: abs(a - like[0]), default=like[0])
    for a6 in (like[5], 0.0, math.pi / 2, -math.pi / 2, math.pi, -math.pi):
        seed = np.asarray(like, float).copy()
        seed[0], seed[5] = a1, np.clip(a6, lo[5], hi[5])
        ik = robot.inverse_kinematics(grip_pose, seed)
        if ik.ok() and same_configuration(np.asarray(ik.q), like):
            return np.asarray(ik.q, float)
    raise CycleFailed("the feed's grip is out of reach in the skill's configuration (elbow and "
                      "wrist as at its start)")


def cycle_trajectory(cycle: CyclePlan, limits):
    """One timed trajectory of the whole cycle: each motion part timed from rest to rest
    (gco.timing.trajectory), the stops between them as the joints holding still. Returns the
    TimedTrajectory (its ``parts``: [{name, first, last}]) and the durations by part name, the
    stops included."""
    from .timing import TimedTrajectory, distinct, trajectory

    rows_t, rows_q, rows_v, rows_a, parts, durations = [], [], [], [], [], {}
    t0, first = 0.0, 0
    names = list(cycle.parts)
    for k, name in enumerate(names):
        tr = trajectory(distinct(cycle.parts[name]), limits)
        n = len(tr.time)
        rows_t.append(tr.time + t0)
        rows_q.append(tr.positions)
        rows_v.append(tr.velocities)
        rows_a.append(tr.accelerations)
        parts.append(dict(name=name, first=first, last=first + n - 1))
        durations[name] = float(tr.duration)
        t0 += float(tr.duration)
        first += n
        if k + 1 < len(names):
            stop = float(cycle.stops.get(name, 0.0))
            if stop <= 0:
                raise ValueError(f"the stop after {name} must be > 0 s")
            t0 += stop
            stop_name = {"approach": "grip", "skill": "release"}.get(name)
            if stop_name:
                durations[stop_name] = stop
            else:
                durations[f"stop_after_{name}"] = stop
    out = TimedTrajectory(np.concatenate(rows_t), np.vstack(rows_q), np.vstack(rows_v),
                          np.vstack(rows_a), limits, parts=parts)
    return out, durations


def execution_events(worksite, trajectory) -> dict:
    """What gco.sim.World.execute needs to play a whole cycle: when the tool grips (the end of
    the approach) and releases (the end of the skill), and where the tile waits on the feed;
    {} for a trajectory of the skill alone."""
    parts = {p["name"]: p for p in trajectory.part_list}
    if "approach" not in parts:
        return {}
    t = np.asarray(trajectory.time, float)
    grip = worksite.feed.grip_pose(worksite.base_pose)
    return dict(grasp_at=float(t[parts["approach"]["last"]]),
                release_at=float(t[parts["skill"]["last"]]),
                feed_tile=compose(grip, worksite.tile_in_tool))


def retimed(trajectory, limits, scale: float = 1.0, prepend=None, stop: float = 0.1):
    """`trajectory` timed again part by part at `scale` of the limits (velocities x scale,
    accelerations x scale^2, every stop / scale: the whole takes 1/scale of the time), with
    `prepend` ((N, dof) joint path to its first sample) as a first part, ``move_to_start``,
    followed by a stop of `stop` s."""
    from .timing import JointLimits

    if not (0.0 < scale <= 1.0 and math.isfinite(scale)):
        raise ValueError(f"the speed scale must be in (0, 1], got {scale}")
    t, q = np.asarray(trajectory.time, float), np.asarray(trajectory.positions, float)
    parts, stops = {}, {}
    if prepend is not None:
        parts["move_to_start"] = np.asarray(prepend, float)
        stops["move_to_start"] = stop / scale
    listed = trajectory.part_list
    for k, p in enumerate(listed):
        parts[p["name"]] = q[p["first"]:p["last"] + 1]
        if k + 1 < len(listed):
            stops[p["name"]] = float(t[listed[k + 1]["first"]] - t[p["last"]]) / scale
    scaled = JointLimits(list(limits.joint_names), np.asarray(limits.velocity, float),
                         np.asarray(limits.acceleration, float),
                         float(limits.velocity_scale) * scale, limits.source)
    return cycle_trajectory(CyclePlan(parts, stops, {}), scaled)[0]
