"""Timing: the limits of the robot description; our C++ timing against TOPP-RA (a second
library, time-optimal) on smooth paths, where the polyline through the samples and TOPP-RA's
spline are the same path, and on real GCOT plans; the limits checked at every sample, from the
samples alone (finite differences written here, not the library's)."""

import numpy as np
import pytest

from gco.timing import (LIMIT_TOLERANCE, JointLimits, TimedTrajectory, limit_ratios, limit_violation,
                        limits_of, sampled_rates, slowdown, toppra_duration, toppra_trajectory,
                        trajectory)
from gco.worksite import load_worksite


def test_limits_come_from_the_description(tmp_path):
    ws = load_worksite()
    robot = ws.robot()
    lim = limits_of(ws.urdf, robot)
    assert lim.joint_names == list(robot.joint_names)
    np.testing.assert_allclose(lim.acceleration, 2 * np.asarray(robot.velocity_limits), rtol=1e-9)
    text = ws.urdf.read_text()
    broken = tmp_path / "r.urdf"
    broken.write_text(text.replace('<limits joint="joint_a5"', '<limits joint="joint_x5"'))
    with pytest.raises(ValueError, match="joint_a5"):
        limits_of(broken, robot)
    broken.write_text(text.replace('joint="joint_a2" acceleration="', 'joint="joint_a2" acceleration="-'))
    with pytest.raises(ValueError, match="positive"):
        limits_of(broken, robot)


@pytest.mark.parametrize("seed", range(4))
def test_within_ten_percent_of_toppra_on_smooth_paths(seed):
    ws = load_worksite()
    robot = ws.robot()
    lim = limits_of(ws.urdf, robot)
    rng = np.random.default_rng(seed)
    a, f, ph = rng.uniform(0.2, 1.0, 6), rng.uniform(0.3, 1.5, 6), rng.uniform(0, np.pi, 6)
    u = np.linspace(0, 1, 1500)[:, None]
    q = a * np.sin(2 * np.pi * f * u + ph) + np.asarray(robot.nominal_configuration())
    ours = trajectory(q, lim)
    optimum = toppra_duration(q, lim)
    assert 0.97 * optimum <= ours.duration <= 1.10 * optimum
    assert np.all(np.abs(ours.velocities) <= lim.velocity * (1 + 1e-6))
    assert np.all(np.abs(ours.accelerations) <= lim.acceleration * (1 + 1e-6))


def test_velocity_scale_slows_the_whole_motion():
    lim = JointLimits(["a", "b"], np.array([1.0, 2.0]), np.array([3.0, 1.0]))
    q = np.column_stack([np.linspace(0, 1, 200) ** 2, np.sin(np.linspace(0, 2, 200))])
    full, half = trajectory(q, lim), trajectory(q, lim, velocity_scale=0.5)
    assert half.duration == pytest.approx(2 * full.duration, rel=1e-6)
    assert half.limits.velocity_scale == 0.5
    np.testing.assert_allclose(half.velocities, full.velocities / 2, atol=1e-9)


# ------------------------------------------------------------------ checking at the samples
def _finite_differences(t, q):
    """Segment velocities and, per waypoint, the velocity change over the half segments beside
    it (at rest before the start and after the end), by a plain loop."""
    v = [(q[k + 1] - q[k]) / (t[k + 1] - t[k]) for k in range(len(t) - 1)]
    a = []
    for k in range(len(t)):
        left = t[k] - t[k - 1] if k > 0 else 0.0
        right = t[k + 1] - t[k] if k + 1 < len(t) else 0.0
        vl = v[k - 1] if k > 0 else 0 * q[0]
        vr = v[k] if k + 1 < len(t) else 0 * q[0]
        a.append((vr - vl) / (0.5 * (left + right)))
    return np.array(v), np.array(a)


def test_sampled_rates_by_hand():
    t, q = np.array([0.0, 1, 2, 4]), np.array([[0.0], [1], [3], [3]])
    v, a = sampled_rates(t, q)
    np.testing.assert_allclose(v[:, 0], [1, 2, 0])
    np.testing.assert_allclose(a[:, 0], [2, 1, -2 / 1.5, 0])
    # a repeated sample counts once, and the second copy has the first one's acceleration
    v, a = sampled_rates([0, 1, 1, 2], [[0.0], [1], [1], [2]])
    np.testing.assert_allclose(v[:, 0], [1, 0, 1])
    np.testing.assert_allclose(a[:, 0], [2, 0, 0, -2])
    with pytest.raises(ValueError, match="no time"):
        sampled_rates([0, 1, 1], [[0.0], [1], [2]])
    lim = JointLimits(["a"], np.array([3.0]), np.array([2.0]))
    tr = TimedTrajectory(t, q, np.zeros((4, 1)), np.zeros((4, 1)), lim)
    assert limit_violation(tr) == ""   # 2 rad/s^2 at the start is the limit, not over it
    tr.time = t / 1.1                  # 1.1^2 x the accelerations: over, at the start
    assert "sampled accelerations" in limit_violation(tr) and "waypoint 0" in limit_violation(tr)
    assert slowdown(tr) == pytest.approx(1.1)
    tr.time = t[::-1].copy()
    assert "do not start at 0" in limit_violation(tr)


@pytest.fixture(scope="module")
def gcot_plans():
    """Real GCOT plans (two phase-2 target cells), with their plan records."""
    import gco
    from gco.planfile import plan_record
    from gco.skill import learn_bundle, nearest_skill, planner_options
    from gco.starts import phase2_starts
    from gco.demos import default_bundle

    ws = load_worksite()
    robot = ws.robot()
    planner = gco.Planner(robot, ws.fcl_scene(robot))
    skills = learn_bundle(default_bundle())
    out = []
    for cell in [tuple(c) for c in ws.target_cells][:2]:
        start = phase2_starts(ws, cell, 1, 0)[0]
        plan = planner.plan(nearest_skill(skills, ws, cell).aligned, start,
                            ws.cell_target(*cell)[1], planner_options("GCOT", ws, 0))
        assert plan.status == gco.PlanStatus.Ok
        out.append(plan_record(plan, ws, cell, start, robot=robot))
    return ws, robot, out


def test_plan_files_timing_is_within_the_limits_at_every_sample(gcot_plans, tmp_path):
    """What a plan file holds, PyBullet plays and the exporters write: our timing, within the
    URDF's velocity limits and the declared acceleration limits at every sample (recorded rates
    and finite differences of the samples, 1e-6 relative), within 10 % of TOPP-RA's optimum."""
    from gco.planfile import load_plan, save_plan
    from gco.sim import time_parameterize

    ws, robot, recs = gcot_plans
    lim = limits_of(ws.urdf, robot)     # read again from the description
    tol = 1 + LIMIT_TOLERANCE
    for k, rec in enumerate(recs):
        tr = load_plan(save_plan(tmp_path / f"p{k}.npz", rec)).trajectory
        assert tr.timing == "gco.timed_trajectory"
        assert tr.positions.tobytes() == rec.joints.tobytes()   # the validated waypoints
        np.testing.assert_array_equal(tr.time, time_parameterize(rec.joints, lim))  # PyBullet's
        assert tr.time[0] == 0 and np.all(np.diff(tr.time) > 0)
        assert not tr.velocities[0].any() and not tr.velocities[-1].any()
        assert np.all(np.abs(tr.velocities) <= lim.velocity * tol)
        assert np.all(np.abs(tr.accelerations) <= lim.acceleration * tol)
        v, a = _finite_differences(tr.time, tr.positions)
        assert np.all(np.abs(v) <= lim.velocity * tol)
        assert np.all(np.abs(a) <= lim.acceleration * tol)
        assert (np.abs(a) / lim.acceleration).max() >= 0.99   # and it uses them
        assert limit_violation(tr) == ""
        assert tr.duration <= 1.10 * toppra_duration(rec.joints, lim)


def test_toppras_timing_sampled_at_the_waypoints(gcot_plans):
    """TOPP-RA's solution at the waypoints: TOPP-RA's own trajectory sampled there, within the
    limits there; slowed by slowdown() it is within the limits between the samples too."""
    ws, robot, recs = gcot_plans
    lim = limits_of(ws.urdf, robot)
    for rec in recs[:1]:
        tr = toppra_trajectory(rec.joints, lim)
        assert tr.timing == "toppra" and tr.positions.tobytes() == rec.joints.tobytes()
        assert tr.duration == pytest.approx(toppra_duration(rec.joints, lim), rel=0.03)
        r = limit_ratios(tr)
        assert r["velocities"].max() <= 1 + 1e-6 and r["accelerations"].max() <= 1 + 1e-6
        assert not tr.velocities[0].any() and not tr.velocities[-1].any()
        # TOPP-RA's own trajectory of the same problem passes through the waypoints at these
        # times, with these velocities and (its path acceleration on the following piece)
        # these accelerations, to a fraction of the limits
        from gco.timing import _toppra

        own = _toppra(rec.joints, lim, 1.0, 1e-4, True)[0].compute_trajectory(0, 0)
        assert own.duration == pytest.approx(tr.duration, rel=1e-9)
        np.testing.assert_allclose(own(tr.time), tr.positions, rtol=0, atol=1e-9)
        np.testing.assert_allclose(own(tr.time, 1), tr.velocities, rtol=0, atol=1e-9)
        after = np.minimum(tr.time + 1e-9, tr.duration)
        assert np.all(np.abs(own(after, 2) - tr.accelerations) <= 0.01 * lim.acceleration)
        c = slowdown(tr)
        fixed = TimedTrajectory(tr.time * c * (1 + 1e-9), tr.positions, tr.velocities / c,
                                tr.accelerations / c ** 2, tr.limits)
        assert limit_violation(fixed) == ""
        if c > 1 + 1e-6:
            assert limit_violation(tr) != ""
