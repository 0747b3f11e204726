"""The PyBullet worksite: execution of joint paths, contacts, release and settle, the outcome.

The world is built from :meth:`gco.worksite.Worksite.boxes` (the same list the FCL scene is built
from): every tee flange and web, the slab and the obstacles are static boxes; the robot URDF
stands at the worksite's base pose; the tile is a dynamic box held at the tcp by a fixed
constraint. :meth:`World.execute` plays a time-parameterized joint path with position control,
records tile and robot contacts with the static bodies, releases the tile, moves the tool away,
lets the tile settle under gravity and classifies the run (:class:`Outcome`).

The outcome classes (the paper's Table 1) are decided by :func:`gco.outcome.classify_outcome`
from what the run recorded. Contacts between the tile and the flanges of the target cell during
the final seating, when the tile is within ``seat_tolerance`` of its target, are the intended
contact and not counted.
"""

from __future__ import annotations

import math
import os
import struct
import sys
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from ._pose import compose, quat_angle
from .outcome import (COLLIDED, EXCEEDED_THRESHOLD, HIT_ROBOT, IK_FAILED, LEVEL_TILT, OUTCOMES,  # noqa: F401
                      SUCCESS, UNABLE_TO_PASS, Contact, Outcome, classify_outcome)
from .worksite import SLAB, Worksite, is_grid

def has_display() -> bool:
    """True when a GUI window can be opened (X11 / Wayland on Linux; always on macOS/Windows)."""
    if sys.platform.startswith("linux"):
        return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return True


def _core():
    from . import _core as core

    return core


def _lowest(pose7, corners) -> float:
    """min over the corners of pose7's z + quat_rotate(pose7's orientation, corner)'s z, with
    quat_rotate's own operations in its order on Python floats (bit for bit the same, without
    its arrays: this runs every physics step)."""
    z0 = float(pose7[2])
    qx, qy, qz, qw = (float(v) for v in pose7[3:])
    low = math.inf
    for vx, vy, vz in corners:
        # m = quat_mul(q, (v, 0)), then the z of quat_mul(m, quat_conj(q))
        mx = qw * vx + qx * 0.0 + qy * vz - qz * vy
        my = qw * vy - qx * vz + qy * 0.0 + qz * vx
        mz = qw * vz + qx * vy - qy * vx + qz * 0.0
        mw = qw * 0.0 - qx * vx - qy * vy - qz * vz
        low = min(low, z0 + (mw * -qz + mx * -qy - my * -qx + mz * qw))
    return low


def time_parameterize(q: np.ndarray, limits, velocity_scale: float = 1.0) -> np.ndarray:
    """Times per waypoint within `limits` (gco.planfile.JointLimits): the timing of a plan
    file's trajectory (gco.timing.trajectory), so a plan plays as it is exported."""
    from .timing import trajectory

    return trajectory(q, limits, velocity_scale).time


class World:
    """A PyBullet world built from a worksite.

    Parameters
    ----------
    worksite : Worksite
    gui : bool
        Open the PyBullet GUI (needs a display); DIRECT (headless) otherwise.
    time_step : float
        Physics step, s.
    as_built : gco.asbuilt.AsBuilt, optional
        The real site this world is (its grid, plane and tile, :meth:`Worksite.as_built`);
        outcomes are judged against its cells. Default: the design. A world is one site: a
        case with another draw builds its own world.
    """

    def __init__(self, worksite: Worksite, gui: bool = False, time_step: float = 1.0 / 240.0,
                 as_built=None):
        import pybullet as p

        self.p = p
        self.ws = worksite
        self.as_built = as_built
        self.tile_size = (np.asarray(worksite.tile_size, float) if as_built is None
                          else np.asarray(as_built.tile_size, float))
        self.plane_height = worksite.plane_height + (0.0 if as_built is None
                                                     else as_built.plane_offset)
        self.time_step = time_step
        if gui:
            if not has_display():  # PyBullet would end the whole process instead of failing
                raise RuntimeError("the PyBullet GUI needs a display (DISPLAY is not set)")
        self.cid = p.connect(p.GUI if gui else p.DIRECT)
        if self.cid < 0:
            raise RuntimeError("PyBullet could not connect (no display for the GUI?)")
        self._call(p.setGravity, 0, 0, -9.81)
        self._call(p.setTimeStep, time_step)
        self._call(p.setPhysicsEngineParameter, numSolverIterations=100)
        if gui:  # building with the GUI drawing each new body takes ~0.4 s a box
            self._call(p.configureDebugVisualizer, p.COV_ENABLE_RENDERING, 0)
        self.static: dict[int, str] = {}
        for name, size, pose7 in worksite.boxes(as_built):
            self.static[self._box(size, pose7, mass=0.0, rgba=self._colour(name))] = name
        if worksite.platform_size is not None:
            ps = worksite.platform_size
            bp = worksite.base_pose
            vis = self._call(p.createVisualShape, p.GEOM_BOX, halfExtents=list(ps / 2),
                             rgbaColor=[0.35, 0.35, 0.4, 1])
            self._call(p.createMultiBody, 0, -1, vis,
                       basePosition=[bp[0], bp[1], bp[2] - ps[2] / 2])
        bp = worksite.base_pose
        self.robot = self._call(p.loadURDF, str(worksite.urdf), list(bp[:3]), list(bp[3:]),
                                useFixedBase=True, flags=p.URDF_USE_SELF_COLLISION)
        self.joints: list[int] = []
        self.link_names: dict[int, str] = {-1: worksite.base_link}
        self.tool_link = -1
        self.velocity_limits = []
        self.effort_limits = []
        for j in range(self._call(p.getNumJoints, self.robot)):
            info = self._call(p.getJointInfo, self.robot, j)
            link = info[12].decode()
            self.link_names[j] = link
            if info[2] == p.JOINT_REVOLUTE or info[2] == p.JOINT_PRISMATIC:
                self.joints.append(j)
                self.velocity_limits.append(info[11])
                self.effort_limits.append(info[10])
            if link == worksite.tip_link:
                self.tool_link = j
        if self.tool_link < 0:
            raise ValueError(f"tip link {worksite.tip_link!r} not in {worksite.urdf}")
        self._robot_pairs(worksite)
        self.velocity_limits = np.array(self.velocity_limits)
        from .timing import limits_of

        self.limits = limits_of(worksite.urdf, worksite.robot())  # the robot description's
        self.tile = self._box(self.tile_size, self._tool_tile_pose(), mass=worksite.tile_mass,
                              rgba=[0.93, 0.92, 0.86, 1])
        self._call(p.changeDynamics, self.tile, -1, lateralFriction=0.6)
        self.constraint: int | None = None
        self.grasp()
        if gui:
            self._call(p.configureDebugVisualizer, p.COV_ENABLE_RENDERING, 1)

    def _robot_pairs(self, worksite: Worksite) -> None:
        """The FCL scene's rules in PyBullet: links joined by at most one movable joint touch
        by design (no self-collision between them), and the tile may touch the holding links."""
        p = self.p
        joints_from_base = {-1: 0}
        for j in range(self._call(p.getNumJoints, self.robot)):
            info = self._call(p.getJointInfo, self.robot, j)
            movable = info[2] in (p.JOINT_REVOLUTE, p.JOINT_PRISMATIC)
            joints_from_base[j] = joints_from_base[info[16]] + int(movable)
        for a in joints_from_base:
            for b in joints_from_base:
                if a < b and abs(joints_from_base[a] - joints_from_base[b]) <= 1:
                    self._call(p.setCollisionFilterPair, self.robot, self.robot, a, b, 0)
        names = set(worksite.fcl_scene(worksite.robot()).holding_links)
        self.holding = {j for j, name in self.link_names.items() if name in names}

    # --- plumbing ---------------------------------------------------------------------------
    def _call(self, fn, *args, **kwargs):
        return fn(*args, physicsClientId=self.cid, **kwargs)

    @staticmethod
    def _colour(name: str) -> list[float]:
        if is_grid(name):
            return [0.92, 0.92, 0.95, 1]
        if name == SLAB:
            return [0.55, 0.55, 0.55, 1]
        return [0.3, 0.5, 0.8, 1]

    def _box(self, size, pose7, mass: float, rgba) -> int:
        p = self.p
        half = [float(s) / 2 for s in size]
        col = self._call(p.createCollisionShape, p.GEOM_BOX, halfExtents=half)
        vis = self._call(p.createVisualShape, p.GEOM_BOX, halfExtents=half, rgbaColor=rgba)
        return self._call(p.createMultiBody, mass, col, vis, basePosition=list(pose7[:3]),
                          baseOrientation=list(pose7[3:]))

    def close(self) -> None:
        if self.cid >= 0:
            self.p.disconnect(self.cid)
            self.cid = -1

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def seat(self, cell: tuple[int, int]) -> np.ndarray:
        """The seated tile pose in `cell` of this world's site (the design's without a draw)."""
        if self.as_built is None:
            return self.ws.cell_target(*cell)[0]
        return self.as_built.cell_target(self.ws, *cell)

    # --- state ------------------------------------------------------------------------------
    def set_joints(self, q: Sequence[float]) -> None:
        """Teleports the robot (and the tile, if held) to configuration q."""
        for j, v in zip(self.joints, q):
            self._call(self.p.resetJointState, self.robot, j, float(v), 0.0)
        if self.constraint is not None:
            tp = self._tool_tile_pose()
            self._call(self.p.resetBasePositionAndOrientation, self.tile, list(tp[:3]), list(tp[3:]))
            self._call(self.p.resetBaseVelocity, self.tile, [0, 0, 0], [0, 0, 0])

    def joint_positions(self) -> np.ndarray:
        return np.array([s[0] for s in self._call(self.p.getJointStates, self.robot, self.joints)])

    def tool_pose(self) -> np.ndarray:
        st = self._call(self.p.getLinkState, self.robot, self.tool_link, computeForwardKinematics=True)
        return np.array(list(st[4]) + list(st[5]))

    def _tool_tile_pose(self) -> np.ndarray:
        if not hasattr(self, "robot"):
            return compose(self.ws.base_pose, self.ws.tile_in_tool)
        return compose(self.tool_pose(), self.ws.tile_in_tool)

    def tile_pose(self) -> np.ndarray:
        pos, orn = self._call(self.p.getBasePositionAndOrientation, self.tile)
        return np.array(list(pos) + list(orn))

    def grasp(self) -> None:
        """Puts the tile at the suction face and fixes it there."""
        p = self.p
        if self.constraint is not None:
            self._call(p.removeConstraint, self.constraint)
        tp = self._tool_tile_pose()
        self._call(p.resetBasePositionAndOrientation, self.tile, list(tp[:3]), list(tp[3:]))
        for link in list(self.link_names):  # undo a previous release without a retreat
            self._call(p.setCollisionFilterPair, self.robot, self.tile, link, -1, 1)
        t = self.ws.tile_in_tool
        self.constraint = self._call(
            p.createConstraint, self.robot, self.tool_link, self.tile, -1, p.JOINT_FIXED,
            [0, 0, 0], list(t[:3]), [0, 0, 0], list(t[3:]), [0, 0, 0, 1])
        self._call(p.changeConstraint, self.constraint, maxForce=5000.0)

    def release(self) -> None:
        if self.constraint is not None:
            self._call(self.p.removeConstraint, self.constraint)
            self.constraint = None

    # --- collision queries (PyBullet's own, used by tests and the benchmark) ----------------
    def place_probe(self, tile_pose: np.ndarray) -> None:
        """Puts the (released) tile at a pose without simulating."""
        self.release()
        self._call(self.p.resetBasePositionAndOrientation, self.tile, list(tile_pose[:3]),
                   list(tile_pose[3:]))

    def tile_contacts(self, tile_pose: np.ndarray, tolerance: float = 0.0) -> list[tuple[str, float]]:
        """Static bodies the tile at `tile_pose` is within `tolerance` of (negative distance =
        penetration), with the signed distance, using PyBullet's broadphase + getClosestPoints."""
        p = self.p
        self.place_probe(tile_pose)
        lo, hi = self._call(p.getAABB, self.tile)
        lo = [v - tolerance for v in lo]
        hi = [v + tolerance for v in hi]
        out = []
        for body, _link in self._call(p.getOverlappingObjects, lo, hi) or []:
            name = self.static.get(body)
            if name is None:
                continue
            pts = self._call(p.getClosestPoints, self.tile, body, distance=tolerance)
            if pts:
                out.append((name, min(pt[8] for pt in pts)))
        return out

    def ray_test(self, origin, ends: np.ndarray) -> list[tuple[int, float]]:
        """PyBullet's ``rayTestBatch`` from one origin to each of `ends` (N, 3): (body id, hit
        fraction) per ray, body -1 when it hits nothing (the simulated sensor's beams)."""
        hits = []
        ends = np.asarray(ends, float)
        for s in range(0, len(ends), 8192):  # well within PyBullet's batch limit
            chunk = ends[s:s + 8192]
            hits += [(h[0], h[2]) for h in self._call(self.p.rayTestBatch,
                                                      [list(origin)] * len(chunk), chunk.tolist())]
        return hits

    def tile_collides(self, tile_pose: np.ndarray, penetration: float = 0.0) -> bool:
        """True when the tile at `tile_pose` touches (penetration = 0) or penetrates deeper
        than `penetration` (m) any static body."""
        return any(d <= -penetration for _, d in self.tile_contacts(tile_pose))

    def _contacts_now(self, waypoint: int, t: float, tolerance: float,
                      tile_pose: np.ndarray | None = None) -> list[Contact]:
        p = self.p
        out = []
        link = self.link_names
        for body_a, part_of in ((self.tile, None), (self.robot, "robot")):
            for pt in self._call(p.getContactPoints, bodyA=body_a) or []:
                if pt[8] > -tolerance:
                    continue
                other = pt[2]
                part = "tile" if part_of is None else link.get(pt[3], str(pt[3]))
                name = self.static.get(other)
                if name is not None:
                    out.append(Contact(t, waypoint, name, part, -pt[8], tile_pose))
                elif other == self.robot and part_of is None and pt[4] not in self.holding:
                    out.append(Contact(t, waypoint, link.get(pt[4], str(pt[4])), part, -pt[8],
                                       tile_pose, "robot"))
                elif other == self.robot and part_of is not None and pt[3] < pt[4]:
                    # each self contact is listed from both links: keep one
                    out.append(Contact(t, waypoint, link.get(pt[4], str(pt[4])), part, -pt[8],
                                       tile_pose, "self"))
        return out

    # --- execution --------------------------------------------------------------------------
    def execute(self, q_path: np.ndarray, target_cell: tuple[int, int], times: np.ndarray | None = None,
                robot=None, velocity_scale: float = 1.0, contact_tolerance: float = 0.0005,
                seat_tolerance: float = 0.004, settle_time: float = 1.5,
                level_tilt: float = LEVEL_TILT,
                frame_callback=None, frame_every: float = 0.0, grasp_at: float | None = None,
                release_at: float | None = None, feed_tile: np.ndarray | None = None) -> Outcome:
        """Plays a joint path and classifies the run (:func:`gco.outcome.classify_outcome`).

        Parameters
        ----------
        q_path : (N, dof) joint path; the robot starts at q_path[0] holding the tile.
        target_cell : (row, col) where the tile should end up.
        times : (N,) waypoint times, e.g. a plan file's ``trajectory.time``; default the same
            timing (gco.timing.trajectory within the robot description's limits), scaled by
            velocity_scale.
        robot : gco.Robot, used to retreat the tool straight down after the release; without
            it the tool's collisions with the tile are switched off instead.
        contact_tolerance : penetration (m) below which a touch is not a collision.
        seat_tolerance : m; contacts of the tile with flanges while within this distance of the
            seated pose are the intended seating contact.
        level_tilt : rad; a first grid contact, from below, of a tile tilted less than this is
            ``unable_to_pass`` (it cannot fit the opening) rather than ``collided``.
        frame_callback : called with (world, time) every frame_every seconds (rendering).
        grasp_at, release_at, feed_tile : a whole cycle (gco.cycle): the tile starts released
            at `feed_tile` (on the feed's rails) and is gripped at time `grasp_at`; it is released
            during the stop that starts at `release_at`, halfway through it, once the simulated
            arm (whose position control lags the trajectory) has come to rest; the path goes on
            (retract, transfer back) and the tile is judged after it. Contacts of the tile with
            the feed's rails while it is there are intended, as with the flanges at the seat.
        """
        p = self.p
        q_path = np.asarray(q_path, float)
        if q_path.ndim != 2 or q_path.shape[1] != len(self.joints) or len(q_path) < 2:
            raise ValueError(f"q_path: expected (N >= 2, {len(self.joints)}) joints, got {q_path.shape}")
        if not np.all(np.isfinite(q_path)):
            raise ValueError("q_path: non-finite joint values")
        if times is None:
            times = time_parameterize(q_path, self.limits, velocity_scale)
        times = np.asarray(times, float)
        target_tile = self.seat(target_cell)
        half = self.tile_size / 2
        corners = np.array([[sx * half[0], sy * half[1], -half[2]]
                            for sx in (-1, 1) for sy in (-1, 1)])
        corner_list = [tuple(float(v) for v in c) for c in corners]

        self.set_joints(q_path[0])
        cycle = grasp_at is not None
        if cycle:
            if feed_tile is None or release_at is None:
                raise ValueError("a cycle needs grasp_at, release_at and feed_tile")
            self.place_probe(np.asarray(feed_tile, float))
            release_stop = times[np.searchsorted(times, release_at, side="right")] - release_at
            release_time = release_at + 0.5 * max(release_stop, 0.0)
        else:
            self.grasp()
        gripped, released = not cycle, False
        contacts: list[Contact] = []
        max_low = -math.inf
        forces = [max(float(e), 1000.0) * 2 for e in self.effort_limits]
        n_steps = int(math.ceil(times[-1] / self.time_step))
        next_frame = 0.0
        k = 0
        for step in range(n_steps + 1):
            t = min(step * self.time_step, times[-1])
            if cycle and not gripped and t >= grasp_at:
                self.grasp()
                gripped = True
            if cycle and gripped and not released and t >= release_time:
                self.release()
                released = True
            while k < len(times) - 2 and times[k + 1] <= t:
                k += 1
            span = times[k + 1] - times[k]
            a = 0.0 if span <= 0 else min(1.0, (t - times[k]) / span)
            q = (1 - a) * q_path[k] + a * q_path[k + 1]
            qd = (q_path[k + 1] - q_path[k]) / span if span > 0 else np.zeros_like(q)
            self._call(p.setJointMotorControlArray, self.robot, self.joints, p.POSITION_CONTROL,
                       targetPositions=list(q), targetVelocities=list(qd), forces=forces,
                       positionGains=[0.3] * len(q), velocityGains=[1.0] * len(q))
            self._call(p.stepSimulation)
            tp = self.tile_pose()
            low = _lowest(tp, corner_list)
            max_low = max(max_low, low)
            offset = tp[:3] - target_tile[:3]
            # |offset| >= its largest component: far from the seat without the norm.
            near_seat = (float(np.max(np.abs(offset))) < seat_tolerance
                         and np.linalg.norm(offset) < seat_tolerance
                         and quat_angle(tp[3:], target_tile[3:]) < math.radians(3))
            at_feed = cycle and (not gripped or t < grasp_at + 1.0) and float(
                np.max(np.abs(tp[:3] - feed_tile[:3]))) < seat_tolerance + 0.06
            for c in self._contacts_now(k, t, contact_tolerance, tp):
                if near_seat and c.part == "tile" and c.body.endswith("_flange"):
                    continue
                if at_feed and c.part == "tile" and c.body.startswith("feed_"):
                    continue
                contacts.append(c)
            if frame_callback is not None and t >= next_frame:
                frame_callback(self, t)
                next_frame += frame_every if frame_every > 0 else math.inf
        # hold the last pose until the arm has converged
        for _ in range(0 if cycle else int(0.5 / self.time_step)):
            self._call(p.setJointMotorControlArray, self.robot, self.joints, p.POSITION_CONTROL,
                       targetPositions=list(q_path[-1]), targetVelocities=[0.0] * len(self.joints),
                       forces=forces, positionGains=[0.3] * len(self.joints))
            self._call(p.stepSimulation)
        if not cycle:  # a cycle released the tile and retracted on its path
            self.release()
            self._retreat(robot, forces)
        for _ in range(int(settle_time / self.time_step)):
            self._call(p.stepSimulation)
        out = classify_outcome(contacts, self.tile_pose(), target_tile, self.tile_size,
                               self.plane_height, level_tilt)
        out.max_tile_height = max_low
        out.duration = float(times[-1])
        return out

    def _retreat(self, robot, forces) -> None:
        """Moves the tool 0.15 m straight down away from the released tile."""
        p = self.p
        q_now = self.joint_positions()
        if robot is not None:
            down = self.tool_pose()
            down[2] -= 0.15
            res = robot.inverse_kinematics(down, q_now)
            if res.ok():
                steps = int(0.6 / self.time_step)
                for i in range(1, steps + 1):
                    q = q_now + (np.asarray(res.q) - q_now) * (i / steps)
                    self._call(p.setJointMotorControlArray, self.robot, self.joints,
                               p.POSITION_CONTROL, targetPositions=list(q), forces=forces,
                               positionGains=[0.3] * len(q))
                    self._call(p.stepSimulation)
                return
        for link in list(self.link_names):
            self._call(p.setCollisionFilterPair, self.robot, self.tile, link, -1, 0)

    # --- replay -----------------------------------------------------------------------------
    def replay(self, states: Sequence["State"], speed: float = 1.0) -> None:
        """Shows recorded states (:func:`record_execution`) without simulating: the robot and
        the tile are set to each state in turn, paced at `speed` x real time; states closer
        than a frame (1/30 s of wall time) are skipped, so a fast replay costs few calls."""
        import time

        if not (speed > 0 and math.isfinite(speed)):
            raise ValueError(f"speed must be a finite number > 0, got {speed}")
        self.release()
        t0 = time.monotonic()
        shown = -math.inf
        for i, st in enumerate(states):
            if st.time - shown < speed / 30.0 and i + 1 < len(states):
                continue
            shown = st.time
            self.set_joints(st.joints)
            self._call(self.p.resetBasePositionAndOrientation, self.tile, list(st.tile_pose[:3]),
                       list(st.tile_pose[3:]))
            time.sleep(max(0.0, t0 + st.time / speed - time.monotonic()))

    # --- rendering --------------------------------------------------------------------------
    def render(self, width: int = 320, height: int = 240, target=None, distance: float = 3.2,
               yaw: float = 35.0, pitch: float = 12.0) -> np.ndarray:
        """An RGB frame (height, width, 3) uint8 from TinyRenderer (works headless)."""
        p = self.p
        if target is None:
            target = self.tile_pose()[:3]
        view = p.computeViewMatrixFromYawPitchRoll(list(target), distance, yaw, pitch, 0, 2)
        proj = p.computeProjectionMatrixFOV(50, width / height, 0.05, 30)
        img = self._call(p.getCameraImage, width, height, view, proj, renderer=p.ER_TINY_RENDERER)
        rgba = np.reshape(np.asarray(img[2], dtype=np.uint8), (height, width, 4))
        return rgba[:, :, :3].copy()


def strip(frames: Sequence[np.ndarray], gap: int = 4) -> np.ndarray:
    """Frames side by side with white gaps (the paper's Fig. 24 layout)."""
    h = max(f.shape[0] for f in frames)
    cols = []
    for i, f in enumerate(frames):
        pad = np.full((h, f.shape[1], 3), 255, np.uint8)
        pad[: f.shape[0]] = f
        cols.append(pad)
        if i + 1 < len(frames):
            cols.append(np.full((h, gap, 3), 255, np.uint8))
    return np.concatenate(cols, axis=1)


def write_png(path: str | Path, rgb: np.ndarray) -> None:
    """Writes an RGB uint8 image as PNG (zlib only, atomic)."""
    from .atomic import write_bytes

    rgb = np.ascontiguousarray(rgb, dtype=np.uint8)
    h, w, _ = rgb.shape
    raw = b"".join(b"\x00" + rgb[y].tobytes() for y in range(h))

    def chunk(kind: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))

    png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
           + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))
    write_bytes(path, png)


def render_execution(worksite: Worksite, q_path: np.ndarray, target_cell, path: str | Path,
                     frames: int = 6, robot=None, width: int = 320, height: int = 240) -> Outcome:
    """Executes q_path in a headless world, grabbing `frames` evenly spread frames, and writes
    them as one strip PNG (Fig. 24). Returns the outcome."""
    with World(worksite) as world:
        times = time_parameterize(q_path, world.limits)
        grabbed: list[np.ndarray] = []
        centre = worksite.cell_center(*target_cell)
        target = [centre[0], centre[1], centre[2] - 0.5]

        def grab(w: World, t: float) -> None:
            grabbed.append(w.render(width, height, target=target))

        every = times[-1] / max(1, frames - 1)
        out = world.execute(q_path, target_cell, times=times, robot=robot, frame_callback=grab,
                            frame_every=every * 0.999)
        grabbed.append(world.render(width, height, target=target))
        write_png(path, strip(grabbed[:frames] if len(grabbed) > frames else grabbed))
        return out


@dataclass
class State:
    """The robot's joints and the tile's pose at one time of an execution."""

    time: float
    joints: np.ndarray
    tile_pose: np.ndarray


def record_execution(worksite: Worksite, q_path: np.ndarray, target_cell, robot=None,
                     rate: float = 30.0) -> tuple[Outcome, list[State]]:
    """Executes q_path in a headless world, recording the state `rate` times a simulated
    second and the settled end (for :meth:`World.replay`). Returns the outcome and the states."""
    with World(worksite) as world:
        states: list[State] = []

        def grab(w: World, t: float) -> None:
            states.append(State(t, w.joint_positions(), w.tile_pose()))

        out = world.execute(q_path, target_cell, robot=robot, frame_callback=grab,
                            frame_every=1.0 / rate)
        end = states[-1].time if states else 0.0
        states.append(State(end + 1.0 / rate, world.joint_positions(), world.tile_pose()))
        return out, states


def execute_tool_path(world: World, robot, poses: np.ndarray, target_cell, seed_q=None,
                      rng_seed: int = 0, **execute_kwargs) -> Outcome:
    """IK (gco.Robot.inverse_kinematics_path) for a tcp pose path, then World.execute.

    Returns an ``ik_failed`` outcome, with the first failing waypoint, when any waypoint has no
    converged solution (nothing is executed then)."""
    poses = np.asarray(poses, float)
    if seed_q is None:
        seed_q = robot.nominal_configuration()
    ik = robot.inverse_kinematics_path(poses, np.asarray(seed_q, float),
                                       options=_core().IkOptions(rng_seed=int(rng_seed)))
    if not ik.ok():
        target_tile = world.seat(target_cell)
        return Outcome(status=IK_FAILED, target_tile_pose=target_tile,
                       ik_failure=int(ik.first_failure),
                       message=f"IK failed at waypoint {ik.first_failure}: "
                               f"{ik.status[ik.first_failure]}")
    return world.execute(np.asarray(ik.q), target_cell, robot=robot, **execute_kwargs)


def a1_seed(robot, worksite: Worksite, tool_pose: np.ndarray) -> np.ndarray:
    """The robot's nominal configuration with a1 turned toward the tool pose: the IK seed of
    :func:`seed_configuration`."""
    q0 = np.asarray(robot.nominal_configuration(), float).copy()
    d = np.asarray(tool_pose, float)[:2] - worksite.base_pose[:2]
    # a1 turns about -z in the KUKA convention; the base yaw rotates the whole arm
    yaw = 2.0 * math.atan2(worksite.base_pose[5], worksite.base_pose[6])
    q0[0] = -(math.atan2(d[1], d[0]) - yaw)
    q0[0] = (q0[0] + math.pi) % (2 * math.pi) - math.pi
    return q0


def seed_configuration(robot, worksite: Worksite, tool_pose: np.ndarray, rng_seed: int = 0) -> np.ndarray:
    """Joint values reaching `tool_pose`, solved from the robot's nominal configuration with a1
    turned toward the target, so every path starts in the same (elbow-up) arm posture.
    RuntimeError when IK does not converge."""
    tool_pose = np.asarray(tool_pose, float)
    q0 = a1_seed(robot, worksite, tool_pose)
    res = robot.inverse_kinematics(tool_pose, q0,
                                   options=_core().IkOptions(rng_seed=int(rng_seed) % (2**63)))
    if not res.ok():
        raise RuntimeError(f"IK failed at the start pose: {res.status}")
    return np.asarray(res.q)
