"""Generalized-cylinder bindings: shapes, errors, analytic circles, and no crash on any input."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import gco

R = 0.05


def circle_tube(n=200, m=4, phase=0.3, r=R):
    """m demos on a circle of radius r around an arc of radius 0.5 m in the xz plane."""
    u = np.linspace(0.0, 1.0, n)
    ang = 0.5 * np.pi * u
    centre = np.c_[0.5 * np.cos(ang), np.zeros(n), 0.5 * np.sin(ang)]
    tangent = np.c_[-np.sin(ang), np.zeros(n), np.cos(ang)]
    a = np.cross(tangent, [0.0, 1.0, 0.0])
    b = np.cross(tangent, a)
    pos = np.stack([centre + r * (np.cos(phase + 2 * np.pi * i / m) * a
                                  + np.sin(phase + 2 * np.pi * i / m) * b) for i in range(m)])
    return pos, centre


def test_encode_shapes_and_circle_truth():
    pos, centre = circle_tube()
    quat = np.zeros(pos.shape[:2] + (4,))
    quat[..., 3] = 1.0
    gc = gco.GeneralizedCylinder.encode(pos, quat, minimum_radius=1e-4)
    assert gc.sections == len(gc) == 200
    assert gc.axis.shape == (200, 3)
    np.testing.assert_allclose(gc.axis, centre, atol=1e-12)
    assert gc.areas.shape == (200,)
    np.testing.assert_allclose(gc.areas, np.pi * R**2, rtol=0.02)
    assert gc.frame(5).shape == (3, 3) and gc.frames().shape == (200, 3, 3)
    F = gc.frames()
    np.testing.assert_allclose(np.einsum("sji,sjk->sik", F, F), np.broadcast_to(np.eye(3), F.shape), atol=1e-9)
    angles = np.linspace(-np.pi, np.pi, 17)
    radii = gc.boundary_radius(10, angles)
    assert radii.shape == (17,)
    np.testing.assert_allclose(radii, R, rtol=0.01)
    assert isinstance(gc.boundary_radius(10, 0.3), float)
    assert gc.boundary_radius(10, np.float32(0.3)) == pytest.approx(gc.boundary_radius(10, 0.3), rel=1e-6)
    assert gc.boundary_point(10, 0.3).shape == (3,)
    assert gc.mesh(12).shape == (200 * 12, 3)
    assert gc.positions.shape == (4, 200, 3) and gc.orientations.shape == (4, 200, 4)
    assert gc.sample(7, seed=3).shape == (3,)
    np.testing.assert_array_equal(gc.sample(7, seed=3), gc.sample(7, seed=3))
    assert gc.contains(centre[50]) and gc.section_of(centre[50]) == 50
    assert not gc.contains(centre[50] + [0.0, 2 * R, 0.0]) and gc.section_of(centre[50] + [0, 2 * R, 0]) is None
    inside = gc.contains(np.array([centre[60], centre[60] + [0, 2 * R, 0]]))
    assert inside.dtype == bool and inside.tolist() == [True, False]
    # Also as a list of (n, 3) arrays.
    gc2 = gco.GeneralizedCylinder.encode(list(pos))
    np.testing.assert_allclose(gc2.areas, gc.areas)
    assert gc2.orientations is None


def test_reproduce_half_ratio():
    pos, centre = circle_tube()
    gc = gco.GeneralizedCylinder.encode(pos)
    p0 = centre[0] + 0.5 * (pos[1, 0] - centre[0])
    rep = gco.reproduce(gc, p0)
    assert rep.positions.shape == (200, 3) and rep.start_section == 0
    assert abs(rep.similarity_ratio - 0.5) < 1e-6
    np.testing.assert_allclose(np.linalg.norm(rep.positions - centre, axis=1), 0.5 * R, rtol=0.01)
    later = gco.reproduce(gc, centre[50], start=50)
    assert later.positions.shape == (150, 3) and later.similarity_ratio == 0.0
    np.testing.assert_allclose(later.positions, centre[50:], atol=1e-12)


def test_reproduce_vertex_case_uses_the_first_waypoint():
    # Demos fan out from one vertex: section 0 collapses, η comes from the waypoint on section 1.
    n = 60
    scale = np.minimum(1.0, np.arange(n) / 10.0)
    pos = np.stack([np.c_[R * scale * np.cos(t), R * scale * np.sin(t), 0.01 * np.arange(n)]
                    for t in np.arange(4) * np.pi / 2])
    gc = gco.GeneralizedCylinder.encode(pos)
    w1 = gc.axis[1] + 0.5 * (gc.boundary_point(1, 0.4) - gc.axis[1])
    rep = gco.reproduce(gc, [0.0, 0.0, 0.0], first_waypoint=w1)
    assert rep.similarity_ratio == pytest.approx(0.5)
    np.testing.assert_allclose(rep.positions[0], 0.0, atol=1e-15)
    np.testing.assert_allclose(rep.positions[1], w1, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(rep.positions[10:] - gc.axis[10:], axis=1), 0.5 * R, rtol=0.01)
    with pytest.raises(ValueError, match="first_waypoint"):
        gco.reproduce(gc, [0, 0, 0], start=n - 1, first_waypoint=w1)


def test_value_errors_name_the_problem():
    pos, _ = circle_tube(n=20)
    with pytest.raises(ValueError, match="at least 3 demonstrations"):
        gco.GeneralizedCylinder.encode(pos[:2])
    with pytest.raises(ValueError, match=r"positions must have shape \(m, n, 3\)"):
        gco.GeneralizedCylinder.encode(pos[..., :2])
    with pytest.raises(ValueError, match="positions"):
        gco.GeneralizedCylinder.encode("not an array")
    with pytest.raises(ValueError, match="at least 2 samples"):
        gco.GeneralizedCylinder.encode(np.zeros((4, 0, 3)))
    bad = pos.copy()
    bad[1, 3, 2] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        gco.GeneralizedCylinder.encode(bad)
    with pytest.raises(ValueError, match="samples"):
        gco.GeneralizedCylinder.encode([pos[0], pos[1], pos[2, :10]])
    with pytest.raises(ValueError, match="orientations"):
        gco.GeneralizedCylinder.encode(pos, np.zeros((4, 20, 4)))
    with pytest.raises(ValueError, match="minimum_radius"):
        gco.GeneralizedCylinder.encode(pos, minimum_radius=0.0)
    with pytest.raises(ValueError, match="tangent_span"):
        gco.GeneralizedCylinder.encode(pos, tangent_span=-1.0)
    gc = gco.GeneralizedCylinder.encode(pos)
    with pytest.raises(ValueError, match="section"):
        gc.area(20)
    with pytest.raises(ValueError, match="start section"):
        gco.reproduce(gc, [0, 0, 0], start=-1)
    with pytest.raises(ValueError, match="p0"):
        gco.reproduce(gc, [0, 0])
    with pytest.raises(ValueError, match="p"):
        gc.contains([0, 0, np.inf])


def test_empty_orientations_are_rejected_alike_and_none_means_without():
    """[] used to drop the orientations silently while a (0, 4) array was an error: an explicitly
    given but empty orientation set is one error, whatever its form; None is "without"."""
    pos, _ = circle_tube(n=20)
    messages = set()
    for empty in ([], (), np.zeros((0, 4)), np.zeros((0, 20, 4)), np.zeros(0)):
        with pytest.raises(ValueError, match="orientations is empty") as info:
            gco.GeneralizedCylinder.encode(pos, empty)
        assert "None" in str(info.value)
        messages.add(str(info.value).replace("(0,)", "(0, 4)").replace("(0, 20, 4)", "(0, 4)"))
    assert len(messages) == 1, messages  # one message, only the shape differs
    assert gco.GeneralizedCylinder.encode(pos, None).orientations is None
    assert gco.GeneralizedCylinder.encode(pos).orientations is None
    quat = np.tile([0.0, 0.0, 0.0, 1.0], (4, 20, 1))
    assert gco.GeneralizedCylinder.encode(pos, list(quat)).orientations.shape == (4, 20, 4)


def test_accepts_an_aligned_set():
    if not hasattr(gco, "AlignedSet"):
        pytest.skip("gco.AlignedSet is bound by the preprocessing area (not merged here yet)")
    pos, _ = circle_tube(n=40)
    quat = np.zeros(pos.shape[:2] + (4,))
    quat[..., 3] = 1.0
    gc = gco.GeneralizedCylinder.encode(gco.AlignedSet(pos, quat))
    np.testing.assert_allclose(gc.areas, gco.GeneralizedCylinder.encode(pos, quat).areas)
    assert gc.orientations.shape == (4, 40, 4)
    with pytest.raises(ValueError, match="orientations must be None"):
        gco.GeneralizedCylinder.encode(gco.AlignedSet(pos, quat), quat)


def test_identical_demos_are_the_documented_degenerate_tube():
    pos, _ = circle_tube(n=30)
    same = np.stack([pos[0]] * 3)
    gc = gco.GeneralizedCylinder.encode(same, minimum_radius=2e-3)
    np.testing.assert_allclose(gc.areas, np.pi * 4e-6)
    assert all(gc.degenerate(s) for s in range(gc.sections))
    assert gc.boundary_radius(3, 1.0) == pytest.approx(2e-3)
    rep = gco.reproduce(gc, pos[0, 0] + 1e-3)
    assert np.isfinite(rep.positions).all()


finite = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False, width=64)
anything = st.floats(allow_nan=True, allow_infinity=True, width=64)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    data=st.one_of(
        arrays(np.float64, st.tuples(st.integers(0, 6), st.integers(0, 8), st.integers(2, 4)), elements=finite),
        arrays(np.float64, st.tuples(st.integers(3, 5), st.integers(2, 6), st.just(3)), elements=anything),
        arrays(np.float64, st.tuples(st.integers(3, 5), st.integers(2, 6), st.just(3)),
               elements=st.sampled_from([0.0, 1.0, -1.0, 1e-9, 1e-3])),
    ),
    p0=arrays(np.float64, 3, elements=finite),
    angle=st.floats(-10, 10),
)
def test_random_inputs_never_crash(data, p0, angle):
    try:
        gc = gco.GeneralizedCylinder.encode(data)
    except ValueError:
        return
    assert np.isfinite(gc.areas).all() and (gc.areas > 0).all()
    assert np.isfinite(gc.frames()).all()
    for s in range(gc.sections):
        r = gc.boundary_radius(s, angle)
        assert np.isfinite(r) and r >= gc.minimum_radius
        assert np.isfinite(gc.sample(s, seed=1)).all()
    rep = gco.reproduce(gc, p0)
    assert np.isfinite(rep.positions).all() and np.isfinite(rep.similarity_ratio)
    gc.contains(p0)
    assert np.isfinite(gc.mesh(5)).all()
