"""Timing: the limits of the robot description, and our C++ timing against TOPP-RA (a second
library, time-optimal) on smooth paths, where the polyline through the samples and TOPP-RA's
spline are the same path."""

import numpy as np
import pytest

from gco.timing import JointLimits, limits_of, toppra_duration, trajectory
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
