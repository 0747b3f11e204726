"""Orientation constraint bindings against scipy (same method, independent code)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import gco


def same_rotation(a, b, tol=1e-9):
    a = np.asarray(a) / np.linalg.norm(a)
    b = np.asarray(b) / np.linalg.norm(b)
    return abs(abs(float(np.dot(a, b))) - 1.0) < tol


@pytest.mark.parametrize("seed", range(8))
def test_average_matches_scipy_mean_weighted(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 30))
    # A cluster around a random rotation plus spread, so the top eigenvalue is well separated.
    centre = Rotation.random(random_state=seed)
    rots = centre * Rotation.from_rotvec(rng.normal(scale=0.6, size=(n, 3)))
    q = rots.as_quat()
    w = rng.uniform(0.1, 3.0, size=n)
    ours = gco.average_quaternion(q, w)
    ref = Rotation.from_quat(q).mean(weights=w).as_quat()
    assert ours.shape == (4,)
    assert np.isclose(np.linalg.norm(ours), 1.0)
    assert same_rotation(ours, ref, 1e-8)
    unweighted = Rotation.from_quat(q).mean().as_quat()
    assert same_rotation(gco.average_quaternion(q), unweighted, 1e-8)


@pytest.mark.parametrize("seed", range(5))
def test_average_unchanged_by_sign_flips(seed):
    rng = np.random.default_rng(100 + seed)
    q = Rotation.random(12, random_state=seed).as_quat()
    w = rng.uniform(0.5, 2.0, size=12)
    base = gco.average_quaternion(q, w)
    for i in range(len(q)):
        flipped = q.copy()
        flipped[i] = -flipped[i]
        assert same_rotation(gco.average_quaternion(flipped, w), base, 1e-10)
    flipped = q * rng.choice([-1.0, 1.0], size=(12, 1))
    np.testing.assert_allclose(gco.average_quaternion(flipped, w), base, atol=1e-10)


def test_average_errors_name_the_problem():
    with pytest.raises(ValueError, match="empty"):
        gco.average_quaternion(np.zeros((0, 4)))
    q = Rotation.random(3, random_state=1).as_quat()
    with pytest.raises(ValueError, match="weight"):
        gco.average_quaternion(q, [1.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="weight"):
        gco.average_quaternion(q, [1.0, -1.0, 1.0])
    with pytest.raises(ValueError, match="weights"):
        gco.average_quaternion(q, [1.0, 1.0])
    with pytest.raises(ValueError, match="q"):
        gco.average_quaternion(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="non-finite"):
        gco.average_quaternion([[0.0, 0.0, np.nan, 1.0]])
    with pytest.raises(ValueError, match="zero"):
        gco.average_quaternion([[0.0, 0.0, 0.0, 0.0]])


def pinched_tube(n=300, m=4, r=0.05):
    """Demos on a circle around the z axis, pinched at u = 0.4 and meeting at the end;
    orientations rotate about z by 0.5 u with a symmetric per-demo spread (average: 0.5 u)."""
    u = np.linspace(0.0, 1.0, n)
    radius = r * (1 - 0.6 * np.exp(-(((u - 0.4) / 0.05) ** 2))) * np.minimum(1.0, (1 - u) / 0.03)
    pos = np.empty((m, n, 3))
    quat = np.empty((m, n, 4))
    for i in range(m):
        th = 0.2 + 2 * np.pi * i / m
        pos[i] = np.c_[radius * np.cos(th), radius * np.sin(th), 1.5 * u]
        quat[i] = Rotation.from_rotvec(np.c_[0 * u, 0 * u, 0.5 * u + 0.05 * (i - (m - 1) / 2)]).as_quat()
    return pos, quat, u, radius


def test_insertion_point_and_policies():
    pos, quat, u, radius = pinched_tube()
    gc = gco.GeneralizedCylinder.encode(pos, quat)
    s_hat = gco.insertion_point(gc)
    assert abs(s_hat - np.argmin(radius[15:285]) - 15) <= 1
    assert gco.insertion_point(gc, begin=0.0, end=1.0) >= 290
    with pytest.raises(ValueError, match="window"):
        gco.insertion_point(gc, begin=0.6, end=0.5)

    single = gco.critical_orientations(gc)
    assert list(single.indices) == [s_hat] and single.insertion == s_hat
    truth = Rotation.from_rotvec([0, 0, 0.5 * u[s_hat]]).as_quat()
    assert same_rotation(single.orientations[0], truth)

    near = gco.critical_orientations(
        gc, policy=gco.CriticalPolicy.NearPlane, plane_point=[0, 0, 1.2], plane_normal=[0, 0, 1],
        component_half_diagonal=0.15)
    brute = set(np.nonzero(np.abs(gc.axis[:, 2] - 1.2) <= 0.15)[0]) | {s_hat}
    assert set(near.indices.tolist()) == brute
    assert near.orientations.shape == (len(brute), 4)
    for k in (10, 100):
        some = gco.critical_orientations(
            gc, policy=gco.CriticalPolicy.NearPlane, k=k, plane_point=[0, 0, 1.2],
            component_half_diagonal=0.15)
        assert len(set(some.indices.tolist()) - {s_hat}) == min(k, len(brute - {s_hat}))
    every = gco.critical_orientations(gc, policy=gco.CriticalPolicy.EverySection)
    assert len(every) == gc.sections
    ref = Rotation.from_quat(quat[:, 123]).mean().as_quat()
    assert same_rotation(every.orientations[123], ref)

    rep = gco.reproduce(gc, pos[0, 100] * 0.5, start=100)
    on_rep = gco.critical_orientations(gc, policy=gco.CriticalPolicy.Single, trajectory=rep)
    assert on_rep.insertion == s_hat - 100

    prof = gco.orientation_profile(gc.sections, [0, 0, 0, 1], near, quat[0, -1])
    assert prof.shape == (gc.sections, 4)
    for j, i in enumerate(near.indices):
        assert same_rotation(prof[i], near.orientations[j])
    assert same_rotation(prof[0], [0, 0, 0, 1]) and same_rotation(prof[-1], quat[0, -1])
    with pytest.raises(ValueError, match="start"):
        gco.orientation_profile(10, [0, 0, 0], single, [0, 0, 0, 1])
    with pytest.raises(ValueError, match="critical index"):
        gco.orientation_profile(10, [0, 0, 0, 1], single, [0, 0, 0, 1])
    with pytest.raises(ValueError, match="plane_normal"):
        gco.critical_orientations(gc, policy=gco.CriticalPolicy.NearPlane, plane_normal=[0, 0, 0])
    no_q = gco.GeneralizedCylinder.encode(pos)
    with pytest.raises(ValueError, match="without orientations"):
        gco.critical_orientations(no_q)


@settings(max_examples=200, deadline=None)
@given(
    q=arrays(np.float64, st.tuples(st.integers(0, 6), st.integers(3, 5)),
             elements=st.floats(allow_nan=True, allow_infinity=True, width=64)),
    w=st.one_of(st.none(), arrays(np.float64, st.integers(0, 6),
                                  elements=st.one_of(st.floats(-2, 2), st.just(float("nan"))))),
)
def test_average_random_inputs_never_crash(q, w):
    try:
        out = gco.average_quaternion(q, w)
    except ValueError:
        return
    assert out.shape == (4,) and np.isfinite(out).all()
    assert abs(np.linalg.norm(out) - 1.0) < 1e-9


@settings(max_examples=200, deadline=None)
@given(
    n=st.integers(-2, 30),
    idx=st.lists(st.integers(-3, 35), max_size=5),
    start=arrays(np.float64, 4, elements=st.floats(-1, 1)),
)
def test_profile_random_inputs_never_crash(n, idx, start):
    crit = gco.CriticalOrientations(idx, np.tile([0.0, 0.0, 0.0, 1.0], (len(idx), 1)))
    try:
        out = gco.orientation_profile(n, start, crit, [0, 0, 1, 0])
    except ValueError:
        return
    assert out.shape == (n, 4) and np.isfinite(out).all()
    np.testing.assert_allclose(np.linalg.norm(out, axis=1), 1.0, atol=1e-9)
