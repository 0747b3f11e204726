"""Execution in PyBullet: expert demonstrations seat the tile; wrong motions fail in the right
class; time-parameterization; rendering."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import gco
from gco import demos
from gco._pose import pose, quat_axis_angle
from gco.sim import (COLLIDED, EXCEEDED_THRESHOLD, IK_FAILED, SUCCESS, UNABLE_TO_PASS, World,
                     execute_tool_path, render_execution, time_parameterize)

pytest.importorskip("pybullet")
DATA = Path(__file__).resolve().parents[2] / "data" / "demos"


@pytest.fixture(scope="module")
def ws(worksite):
    return worksite


@pytest.fixture(scope="module")
def world(ws):
    w = World(ws)
    yield w
    w.close()


@pytest.fixture(scope="module")
def bundle():
    return demos.load_bundle(DATA / "demos.npz")


@pytest.fixture(scope="module")
def ideal_bundle():
    """The ideal set: recorded without tracker noise, so a recording is a physical path."""
    return demos.load_bundle(DATA.with_name("demos_ideal") / "demos.npz")


def _poses(d):
    return np.column_stack([d.positions, d.orientations])


def _seed(ws, robot, tool_pose):
    q0 = np.asarray(robot.nominal_configuration(), float).copy()
    d = tool_pose[:2] - ws.base_pose[:2]
    q0[0] = -math.atan2(d[1], d[0])
    res = robot.inverse_kinematics(tool_pose, q0)
    assert res.ok()
    return np.asarray(res.q)


@pytest.mark.slow
def test_recorded_expert_demonstrations_seat_the_tile(ws, robot, world, ideal_bundle):
    """One recorded demonstration per cell, read back from data/demos_ideal, through IK and
    played with position control: seated, no contact, volumetric difference under the
    threshold. (The typical set's recordings carry tracker noise; its physical paths were
    verified the same way when it was generated.)"""
    for i in (0, 5, 10):
        d, cell = ideal_bundle.demonstrations[i], ideal_bundle.cells[i]
        P = _poses(d)
        out = execute_tool_path(world, robot, P, cell, seed_q=_seed(ws, robot, P[0]))
        assert out.status == SUCCESS, out.message
        assert out.contacts == []
        assert out.volumetric_difference <= out.threshold
        assert out.threshold == pytest.approx(0.595 * 0.015 * 0.005)
        # independent check of the seat: the settled tile sits on the flange tops, level
        tile, _ = ws.cell_target(*cell)
        assert abs(out.final_tile_pose[2] - tile[2]) < 1e-3
        assert np.linalg.norm(out.final_tile_pose[:2] - tile[:2]) < 2e-3
        assert out.max_tile_height > ws.plane_height


def _straight_up(ws, cell, orientation, n=200):
    _, tool = ws.cell_target(*cell)
    start = tool[:3] - [0, 0, 0.35]
    return np.array([pose(start + s * (tool[:3] - start), orientation) for s in np.linspace(0, 1, n)])


def test_level_tile_pushed_up_is_unable_to_pass(ws, robot, world):
    cell = ws.demonstration_cells[0]
    P = _straight_up(ws, cell, [0, 0, 0, 1])
    out = execute_tool_path(world, robot, P, cell, seed_q=_seed(ws, robot, P[0]))
    assert out.status == UNABLE_TO_PASS, out.message
    import json
    summary = json.loads(json.dumps(out.to_dict()))
    assert summary["status"] == UNABLE_TO_PASS and summary["first_contact"]["part"] == "tile"
    assert out.first_contact.part == "tile"
    assert out.first_contact.body.startswith(("main_tee", "cross_tee"))
    assert out.max_tile_height < ws.plane_height
    # the FCL scene finds the same collision before execution
    scene = ws.fcl_scene(robot)
    q = np.asarray(robot.inverse_kinematics_path(P, _seed(ws, robot, P[0])).q)
    rep = scene.sweep_joints(q, True, False)
    assert not rep.collision_free and rep.first.obstacle.startswith(("main_tee", "cross_tee"))


def test_tilt_about_a_tee_axis_collides(ws, robot, world):
    cell = ws.demonstration_cells[1]
    q = quat_axis_angle((1, 0, 0), math.radians(45))
    P = _straight_up(ws, cell, q)
    P[-1, 3:] = q  # stays tilted: it never gets the chance to seat
    out = execute_tool_path(world, robot, P, cell, seed_q=_seed(ws, robot, P[0]))
    assert out.status == COLLIDED, out.message
    assert out.first_contact.body.startswith(("main_tee", "cross_tee"))


@pytest.mark.slow
def test_seated_in_the_wrong_cell_exceeds_the_threshold(ws, robot, world, ideal_bundle):
    d, cell = ideal_bundle.demonstrations[0], ideal_bundle.cells[0]  # a physical recording
    P = _poses(d)
    wrong = (cell[0], cell[1] - 1)
    out = execute_tool_path(world, robot, P, wrong, seed_q=_seed(ws, robot, P[0]))
    assert out.status == EXCEEDED_THRESHOLD, out.message
    assert out.volumetric_difference == pytest.approx(0.595 * 0.595 * 0.015, rel=1e-6)


def test_unreachable_path_is_ik_failed(ws, robot, world):
    cell = ws.demonstration_cells[0]
    _, tool = ws.cell_target(*cell)
    P = np.array([pose(tool[:3] + [s * 3.0, 0, 0]) for s in np.linspace(0, 1, 30)])
    out = execute_tool_path(world, robot, P, cell)
    assert out.status == IK_FAILED
    assert 0 < out.ik_failure < 30


def test_time_parameterization_within_velocity_limits(ws, robot, bundle):
    P = _poses(bundle.demonstrations[3])
    q = np.asarray(robot.inverse_kinematics_path(P, _seed(ws, robot, P[0])).q)
    from gco.timing import limits_of

    vel = np.asarray(robot.velocity_limits)
    t = time_parameterize(q, limits_of(ws.urdf, robot))
    dt = np.diff(t)
    assert t[0] == 0 and np.all(dt >= 0)
    moving = dt > 0
    speed = np.abs(np.diff(q, axis=0))[moving] / dt[moving, None]
    assert np.all(speed <= vel * (1 + 1e-6))
    assert np.all(np.abs(np.diff(q, axis=0))[~moving] < 1e-12)


@pytest.mark.slow
def test_render_strip(tmp_path, ws, robot, ideal_bundle):
    d, cell = ideal_bundle.demonstrations[6], ideal_bundle.cells[6]  # a physical recording
    P = _poses(d)[::4]
    q = np.asarray(robot.inverse_kinematics_path(P, _seed(ws, robot, P[0])).q)
    path = tmp_path / "strip.png"
    out = render_execution(ws, q, cell, path, frames=4, robot=robot, width=160, height=120)
    assert out.status == SUCCESS
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    import struct
    import zlib
    w, h = struct.unpack(">II", data[16:24])
    assert (w, h) == (4 * 160 + 3 * 4, 120)
    # decode (filter type 0 rows) and check that the frames differ: the robot moved
    idat = data[data.index(b"IDAT") + 4:]
    raw = zlib.decompress(idat[: struct.unpack(">I", data[data.index(b"IDAT") - 4:data.index(b"IDAT")])[0]])
    img = np.frombuffer(raw, np.uint8).reshape(h, 1 + 3 * w)[:, 1:].reshape(h, w, 3)
    f0, f3 = img[:, :160], img[:, 3 * 164:3 * 164 + 160]
    assert np.mean(np.abs(f0.astype(int) - f3.astype(int))) > 1.0


@pytest.mark.slow
@pytest.mark.parametrize("seed", [101, 202])
def test_expert_demonstrations_pass_and_seat(ws, seed):
    """Fresh expert draws (seeds other than the bundled one): each kept demonstration is
    collision free in FCL, seats in PyBullet, and really tilts (>= 42 degrees) and twists."""
    from gco._pose import quat_angle
    from gco.expert import VerifiedExpert, expert_rng

    ex = VerifiedExpert(ws)
    try:
        for cell in ws.demonstration_cells:
            rng = expert_rng(seed, cell)
            T, P, out = ex.demonstrate(cell, rng, max_attempts=4)
            assert out.success and out.volumetric_difference <= out.threshold
            assert ws.fcl_scene().sweep_poses(P, True, False).collision_free
            tilts = [math.degrees(quat_angle(q, np.array([0, 0, 0, 1.0]))) for q in P[:, 3:]]
            assert max(tilts) >= 42.0
            # the tilt axis is twisted off the tees: the tile crosses the grid plane with
            # yaw (about the normal) well away from 0 and 90 degrees
            crossing = [i for i in range(len(P)) if abs(P[i, 2] - ws.plane_height) < 0.01
                        and tilts[i] > 20]
            assert crossing
        kept = [a for a in ex.attempts if a.stage == "kept"]
        assert len(kept) == len(ws.demonstration_cells)
    finally:
        ex.world.close()


@pytest.mark.slow
def test_ignoring_orientation_fails_as_the_papers_gc(ws, robot, world, bundle):
    """The worksite punishes ignoring orientation: the demonstrated positions with
    position-only IK (orientation left to the solver, the paper's GC baseline) never seat."""
    for i in (1, 6, 11):
        d, cell = bundle.demonstrations[i], bundle.cells[i]
        P = _poses(d)
        ik = robot.inverse_kinematics_path(P, _seed(ws, robot, P[0]),
                                            options=gco.IkOptions(orientation_weight=0.0))
        assert ik.ok()
        out = world.execute(np.asarray(ik.q), cell, robot=robot)
        assert out.status == UNABLE_TO_PASS, out.message


@pytest.mark.slow
def test_the_demonstrations_of_a_cell_agree_on_the_strategy(ws, robot, world, bundle):
    """The bundled set supports learning: for each cell, the mean of its four aligned
    demonstrations (gco.preprocess, positions averaged, orientations by gco.average_quaternion)
    is itself a collision-free installation that seats. (Demonstrations twisting opposite ways
    would average to a tee-parallel tilt, which never passes.)"""
    import gco
    from gco.sim import seed_configuration

    for cell in bundle.target_cells:
        pp = gco.preprocess(bundle.for_cell(cell))
        P = np.mean(np.asarray(pp.positions), axis=0)
        Q = np.array([np.asarray(gco.average_quaternion(np.asarray(pp.orientations)[:, i, :]))
                      for i in range(P.shape[0])])
        mean = np.column_stack([P, Q])
        assert ws.fcl_scene().sweep_poses(mean, True, False).collision_free, cell
        out = execute_tool_path(world, robot, mean, cell, seed_q=seed_configuration(robot, ws, mean[0]))
        assert out.status == SUCCESS, (cell, out.message)


def test_tile_swung_into_the_forearm_is_hit_robot(ws, robot, world):
    """The wrist folds the tile back into link_3 under the grid: PyBullet's contacts between the
    tile and the arm make it ``hit_robot``, and the FCL scene predicts it."""
    scene = ws.fcl_scene(robot)
    cell = ws.demonstration_cells[0]
    q0 = _seed(ws, robot, np.concatenate([ws.cell_center(*cell)[:2], [ws.plane_height - 0.5],
                                          [0, 0, 0, 1]]))
    folded = None
    for a5 in np.linspace(0.05, 2.2, 44):
        for sign in (1.0, -1.0):
            for a6 in np.linspace(0.0, 1.5, 6):
                q = q0.copy()
                q[4], q[5] = q0[4] + sign * a5, q0[5] + a6
                hit = scene.check_configuration(q)
                if hit is not None and hit.kind == "robot":
                    rep = scene.sweep_joints(np.linspace(q0, q, 200), True, False)
                    if rep.first.kind == "robot":
                        folded = q
                        break
            if folded is not None:
                break
        if folded is not None:
            break
    path = np.linspace(q0, folded, 200)
    rep = scene.sweep_joints(path, True, False)
    assert not rep.collision_free and rep.first.kind == "robot"
    out = world.execute(path, cell, robot=robot)
    assert out.status == "hit_robot", out.message
    assert out.first_contact.kind == "robot" and out.first_contact.part == "tile"


def test_replay_shows_the_recorded_states_without_simulating(ws, robot, world):
    from gco.sim import State

    q0 = np.asarray(robot.nominal_configuration(), float)
    q1 = q0 + 0.1
    tile = np.array([0.3, -0.2, 1.5, 0.0, 0.0, math.sin(0.2), math.cos(0.2)])
    states = [State(0.0, q0, tile + [0, 0, 0.1, 0, 0, 0, 0]), State(0.5, q1, tile)]
    world.replay(states, speed=1000.0)
    np.testing.assert_allclose(world.joint_positions(), q1, atol=1e-12)
    np.testing.assert_allclose(world.tile_pose(), tile, atol=1e-6)
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="speed"):
            world.replay(states, speed=bad)
    world.grasp()
