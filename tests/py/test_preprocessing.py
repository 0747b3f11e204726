"""Preprocessing bindings: shapes, errors as ValueError, and no input crashes the process."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from scipy.spatial.transform import Rotation, Slerp

import gco


def helix(u: np.ndarray) -> np.ndarray:
    return np.stack([0.3 * np.cos(4 * u), 0.3 * np.sin(4 * u), 0.5 * u], axis=-1)


def make_demo(seed: int, raw: int = 1200, noise: float = 2e-4) -> gco.Demonstration:
    """The helix at a random speed profile, idle start, tilting about y as it goes."""
    rng = np.random.default_rng(seed)
    idle = int(rng.integers(20, 80))
    s = np.concatenate([np.zeros(idle), np.linspace(0, 1, raw - idle) ** rng.uniform(0.6, 1.4)])
    pos = helix(s)
    pos[idle:] += rng.normal(0, noise, size=(raw - idle, 3))
    quat = Rotation.from_rotvec(np.outer(0.8 * s, [0, 1, 0])).as_quat()  # (x, y, z, w)
    return gco.Demonstration(np.linspace(0, raw / 100, raw), pos, quat)


def dtw_reference(a: np.ndarray, b: np.ndarray, cost: np.ndarray | None = None) -> tuple[float, list[tuple[int, int]]]:
    """Textbook O(nm) DTW; ties: diagonal, then up, then left (as documented). Local cost: the
    Euclidean distance, or cost[i, j] when given (n x m, inf outside a band)."""
    n, m = len(a), len(b)
    d = np.full((n + 1, m + 1), np.inf)
    d[0, 0] = 0
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            c = np.linalg.norm(a[i - 1] - b[j - 1]) if cost is None else cost[i - 1, j - 1]
            d[i, j] = c + min(d[i - 1, j - 1], d[i - 1, j], d[i, j - 1])
    i, j, path = n, m, []
    while True:
        path.append((i - 1, j - 1))
        if i == 1 and j == 1:
            break
        dg, up, lf = d[i - 1, j - 1], d[i - 1, j], d[i, j - 1]
        if dg <= up and dg <= lf:
            i, j = i - 1, j - 1
        elif up <= lf:
            i -= 1
        else:
            j -= 1
    return float(d[n, m]), path[::-1]


# ---------------------------------------------------------------- shapes and values
def test_preprocess_shapes_and_report():
    demos = [make_demo(s) for s in range(4)]
    out = gco.preprocess(demos, gco.PreprocessOptions(samples=300))
    assert out.positions.shape == (4, 300, 3)
    assert out.orientations.shape == (4, 300, 4)
    assert isinstance(out.aligned, gco.AlignedSet)
    assert out.aligned.demonstrations == 4 and out.aligned.samples == 300
    np.testing.assert_allclose(np.linalg.norm(out.orientations, axis=-1), 1.0, atol=1e-9)
    r = out.report
    np.testing.assert_array_equal(r.raw_samples, [len(d) for d in demos])
    assert r.idle_removed.shape == (4,) and np.all(r.idle_removed >= 19)
    assert r.keypoints.shape == (4,) and np.all(r.keypoints >= 2)
    assert r.dtw_costs.shape == (4,) and r.dtw_costs[r.reference] == 0.0
    assert 0 <= r.reference < 4
    # Aligned: at each index the demos show nearly the same point on the helix.
    spread = np.linalg.norm(out.positions - out.positions[r.reference], axis=-1).max()
    assert spread < 0.02


def test_default_options_are_the_papers():
    o = gco.PreprocessOptions()
    assert o.samples == 1500 and o.reference == gco.AlignmentReference.Medoid
    o.samples = 10
    o.reference = gco.AlignmentReference.First
    assert o.samples == 10 and o.reference == gco.AlignmentReference.First
    with pytest.raises(TypeError):
        gco.PreprocessOptions(300)  # keyword-only


def test_first_reference_and_band():
    demos = [make_demo(s, raw=600) for s in range(3)]
    opts = gco.PreprocessOptions(samples=200, reference=gco.AlignmentReference.First, band=30)
    out = gco.preprocess(demos, opts)
    assert out.report.reference == 0
    assert out.positions.shape == (3, 200, 3)


def test_dtw_matches_reference_and_returns_int_path():
    rng = np.random.default_rng(5)
    for _ in range(5):
        a = rng.normal(size=(int(rng.integers(1, 25)), 3))
        b = rng.normal(size=(int(rng.integers(1, 25)), 3))
        cost, path = gco.dtw(a, b)
        ref_cost, ref_path = dtw_reference(a, b)
        assert cost == pytest.approx(ref_cost, rel=1e-12)
        assert path.dtype == np.int64 and path.shape == (len(ref_path), 2)
        assert [tuple(p) for p in path.tolist()] == ref_path


def test_resample_keeps_keypoints_and_matches_scipy_slerp():
    demo = make_demo(3, raw=500, noise=0.0)
    keys = gco.rdp_keypoints(demo, 1e-3, 0.01)
    assert keys.dtype == np.int64 and keys[0] == 0 and keys[-1] == len(demo) - 1
    out = gco.resample(demo, 250, keys)
    assert len(out) == 250
    for k in keys:  # every key point is an output sample
        assert np.min(np.linalg.norm(out.positions - demo.positions[k], axis=1)) < 1e-12
    # Orientation of each output sample = scipy's slerp of the raw data at the output's time
    # (position and time are interpolated with the same fraction as the orientation).
    slerp = Slerp(demo.time, Rotation.from_quat(demo.orientations))
    err = (slerp(out.time).inv() * Rotation.from_quat(out.orientations)).magnitude()
    assert err.max() < 1e-9


def test_aligned_set_roundtrip_and_pickle():
    rng = np.random.default_rng(1)
    pos = rng.normal(size=(3, 7, 3))
    quat = Rotation.random(21, random_state=2).as_quat().reshape(3, 7, 4)
    s = gco.AlignedSet(pos, quat)
    np.testing.assert_array_equal(s.positions, pos)
    np.testing.assert_allclose(s.orientations, quat, atol=1e-15)
    assert len(s) == 3 and s.samples == 7
    t = pickle.loads(pickle.dumps(s))
    np.testing.assert_array_equal(t.positions, pos)
    # Lists of per-demo arrays work too.
    u = gco.AlignedSet(list(pos), list(quat))
    np.testing.assert_array_equal(u.positions, pos)


# ---------------------------------------------------------------- errors
@pytest.mark.parametrize(
    ("pos_shape", "quat_shape", "match"),
    [
        ((3, 7), (3, 7, 4), r"positions must have shape \(m, n, 3\)"),
        ((3, 7, 2), (3, 7, 4), r"positions must have shape"),
        ((3, 7, 3), (3, 6, 4), r"orientations must have shape \(3, 7, 4\)"),
        ((3, 7, 3), (2, 7, 4), r"orientations must have shape"),
        ((0, 7, 3), (0, 7, 4), r"positions is empty"),
    ],
)
def test_aligned_set_rejects_bad_shapes(pos_shape, quat_shape, match):
    quat = np.zeros(quat_shape)
    if quat.size:
        quat[..., 3] = 1
    with pytest.raises(ValueError, match=match):
        gco.AlignedSet(np.zeros(pos_shape), quat)


def test_aligned_set_rejects_nan_and_non_unit():
    pos = np.zeros((2, 4, 3))
    quat = np.zeros((2, 4, 4))
    quat[..., 3] = 1
    bad = pos.copy()
    bad[1, 2, 0] = np.nan
    with pytest.raises(ValueError, match=r"positions has a non-finite value at \[1, 2, 0\]"):
        gco.AlignedSet(bad, quat)
    q = quat.copy()
    q[0, 3, 3] = 2.0
    with pytest.raises(ValueError, match=r"orientations\[0, 3\] is not a unit quaternion"):
        gco.AlignedSet(pos, q)
    with pytest.raises(ValueError, match="must be an array"):
        gco.AlignedSet(None, quat)


def test_value_errors_name_the_problem():
    demo = make_demo(0, raw=100)
    with pytest.raises(ValueError, match="no demonstrations"):
        gco.preprocess([])
    with pytest.raises(ValueError, match=r"demos\[1\] is not a gco.Demonstration"):
        gco.preprocess([demo, "x"])
    with pytest.raises(ValueError, match=r"samples must be in \[2, 10000\], got 1"):
        gco.preprocess([demo], gco.PreprocessOptions(samples=1))
    with pytest.raises(ValueError, match="eps_position must be finite and >= 0"):
        gco.rdp_keypoints(demo, -1.0, 0.01)
    with pytest.raises(ValueError, match="eps_angle must be finite and >= 0"):
        gco.rdp_keypoints(demo, 1e-3, float("nan"))
    with pytest.raises(ValueError, match="key point 100 is out of range"):
        gco.resample(demo, 50, [100])
    with pytest.raises(ValueError, match="must be integers"):
        gco.resample(demo, 50, [1.5])
    with pytest.raises(ValueError, match=r"n must be in \[2, 1000000\]"):
        gco.resample(demo, 1)
    with pytest.raises(ValueError, match=r"a must have shape \(N, 3\)"):
        gco.dtw(np.zeros((4, 2)), np.zeros((4, 3)))
    with pytest.raises(ValueError, match="b is empty"):
        gco.dtw(np.zeros((4, 3)), np.zeros((0, 3)))
    with pytest.raises(ValueError, match="a has a non-finite value"):
        gco.dtw(np.full((4, 3), np.nan), np.zeros((4, 3)))
    with pytest.raises(ValueError, match="non-finite"):
        gco.Demonstration([0, 1], [[0, 0, 0], [np.nan, 0, 0]], [[0, 0, 0, 1]] * 2)
    other = gco.resample(make_demo(1, raw=100), 40)
    with pytest.raises(ValueError, match="demonstration 1 has 40 positions"):
        gco.align([gco.resample(demo, 30), other])


def test_identical_demos_are_fine():
    demo = make_demo(2, raw=300)
    out = gco.preprocess([demo] * 3, gco.PreprocessOptions(samples=100))
    np.testing.assert_array_equal(out.report.dtw_costs, 0.0)
    np.testing.assert_allclose(out.positions[1], out.positions[0])


# ---------------------------------------------------------------- property tests: never crash
finite = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False, width=64)
anything = st.floats(allow_nan=True, allow_infinity=True, width=64)


@st.composite
def raw_demo_arrays(draw):
    n = draw(st.integers(0, 30))
    elements = draw(st.sampled_from([finite, anything, st.sampled_from([0.0, 1.0, -1.0])]))
    t = draw(hnp.arrays(np.float64, n, elements=elements))
    if draw(st.booleans()):
        t = np.sort(t)
    p = draw(hnp.arrays(np.float64, (n, 3), elements=elements))
    q = draw(hnp.arrays(np.float64, (n, 4), elements=elements))
    if draw(st.booleans()):
        with np.errstate(all="ignore"):
            q = q / np.linalg.norm(q, axis=1, keepdims=True)
    return t, p, q


def try_demo(arrays):
    try:
        return gco.Demonstration(*arrays)
    except ValueError:
        return None


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(raw_demo_arrays(), st.floats(allow_nan=True, width=64), st.floats(allow_nan=True, width=64),
       st.integers(-3, 60))
def test_random_demos_never_crash(arrays, eps_a, eps_b, n):
    demo = try_demo(arrays)
    if demo is None:
        return
    for call in (
        lambda: gco.rdp_keypoints(demo, eps_a, eps_b),
        lambda: gco.remove_idle(demo, abs(eps_a), abs(eps_b)),
        lambda: gco.resample(demo, n, [0, len(demo) - 1, n]),
        lambda: gco.resample(demo, n, None, abs(eps_a)),
        lambda: gco.preprocess([demo, demo], gco.PreprocessOptions(samples=n)),
    ):
        try:
            out = call()
        except ValueError:
            continue
        if isinstance(out, gco.Demonstration):
            assert np.isfinite(out.positions).all() and np.isfinite(out.orientations).all()
        if isinstance(out, gco.Preprocessed):
            assert np.isfinite(out.positions).all() and np.isfinite(out.orientations).all()


@st.composite
def demo_sets(draw):
    """Valid but degenerate demos: repeated poses, tiny motions, in-place rotations."""
    m = draw(st.integers(1, 4))
    demos = []
    for _ in range(m):
        n = draw(st.integers(2, 40))
        steps = draw(hnp.arrays(np.float64, (n, 3), elements=st.sampled_from([0.0, 1e-9, 1e-3, 0.1])))
        rot = draw(hnp.arrays(np.float64, (n, 3), elements=st.sampled_from([0.0, 1e-7, 0.05, 3.0])))
        quat = (Rotation.from_rotvec(np.cumsum(rot, axis=0) % 6.0)).as_quat()
        if draw(st.booleans()):
            quat[::2] *= -1  # sign flips: same rotations
        demos.append(gco.Demonstration(np.arange(n) * 0.1, np.cumsum(steps, axis=0), quat))
    return demos


@settings(max_examples=80, deadline=None)
@given(demo_sets(), st.integers(2, 80), st.integers(-1, 5),
       st.sampled_from([gco.AlignmentReference.Medoid, gco.AlignmentReference.First]))
def test_degenerate_demo_sets_preprocess_without_nan(demos, n, band, reference):
    opts = gco.PreprocessOptions(samples=n, band=band, reference=reference)
    # Random sets are no demonstrations of one target: numerics only, no consensus steps.
    opts.reject_outliers = False
    opts.max_disagreement = 0.0
    out = gco.preprocess(demos, opts)
    assert out.positions.shape == (len(demos), n, 3)
    assert np.isfinite(out.positions).all()
    np.testing.assert_allclose(np.linalg.norm(out.orientations, axis=-1), 1.0, atol=1e-9)


@settings(max_examples=100, deadline=None)
@given(hnp.arrays(np.float64, hnp.array_shapes(min_dims=0, max_dims=3, max_side=6), elements=anything),
       hnp.arrays(np.float64, hnp.array_shapes(min_dims=0, max_dims=3, max_side=6), elements=anything),
       st.integers(-5, 10))
def test_dtw_and_aligned_set_never_crash(a, b, band):
    try:
        cost, path = gco.dtw(a, b, band)
        assert np.isfinite(cost) and path.shape[1] == 2
    except ValueError:
        pass
    try:
        s = gco.AlignedSet(a, b)
        assert np.isfinite(s.positions).all()
    except ValueError:
        pass
