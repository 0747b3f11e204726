"""The fast kernels against independent oracles: DTW (positions and poses) against a brute-force
DTW written here, the batched quaternion average against scipy's Rotation.mean, and FK/IK called
from several Python threads against the serial results (bit for bit)."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import gco


def brute_dtw(cost: np.ndarray) -> tuple[float, list[tuple[int, int]]]:
    """Full-matrix DTW over a local-cost matrix (test_preprocessing's textbook reference)."""
    from test_preprocessing import dtw_reference

    return dtw_reference(cost[:, :1], cost[0][:, None], cost)


def corpus(seed: int, n: int) -> gco.Demonstration:
    """A resampled tile-like demonstration: lift, tilt in place, rise; its own timing and noise."""
    rng = np.random.default_rng(seed)
    s = np.linspace(0, 1, 400) ** rng.uniform(0.7, 1.4)
    pos = np.c_[0.4 * np.sin(2 * s), 0.2 * s**2, 1.0 + 1.5 * s] + rng.normal(0, 2e-3, (400, 3))
    tilt = np.clip((s - 0.3) * 3, 0, 1)
    quat = Rotation.from_rotvec(np.outer(0.7 * tilt, [0.6, 0.8, 0]) + rng.normal(0, 0.01, (400, 3))).as_quat()
    demo = gco.Demonstration(np.linspace(0, 4, 400), pos, quat)
    return gco.resample(demo, n)


@pytest.mark.parametrize("seeds,n", [((0, 1), 120), ((2, 3), 120), ((4, 5), 260)])
def test_dtw_on_a_demonstration_corpus_is_the_brute_force_path(seeds, n):
    # Sizes where the pruned DP skips most cells: the path and cost must still be the brute force's.
    a, b = (corpus(s, n + 7 * s) for s in seeds)
    pa, pb = np.asarray(a.positions), np.asarray(b.positions)
    want_cost, want_path = brute_dtw(np.linalg.norm(pa[:, None] - pb[None], axis=2))
    cost, path = gco.dtw(pa, pb)
    assert cost == pytest.approx(want_cost, rel=1e-12)
    assert [tuple(p) for p in path.tolist()] == want_path


@pytest.mark.parametrize("band", [-1, 0, 5, 30])
def test_dtw_on_poses_weighs_the_rotation_angle_as_preprocessing(band):
    a, b = corpus(6, 90), corpus(7, 110)
    pa, pb = np.asarray(a.positions), np.asarray(b.positions)
    qa, qb = np.asarray(a.orientations), np.asarray(b.orientations)
    scale = 0.3
    # Angle between every pair, from scipy: |rotvec of qa_i^-1 qb_j|.
    rel = Rotation.from_quat(np.repeat(qa, len(qb), 0)).inv() * Rotation.from_quat(np.tile(qb, (len(qa), 1)))
    angle = np.linalg.norm(rel.as_rotvec(), axis=1).reshape(len(qa), len(qb))
    cost = np.linalg.norm(pa[:, None] - pb[None], axis=2) + scale * angle
    if band >= 0:
        w = max(band, abs(len(pa) - len(pb)))
        i, j = np.indices(cost.shape)
        cost = np.where(np.abs(i - j) <= w, cost, np.inf)
    want_cost, want_path = brute_dtw(cost)
    got_cost, got_path = gco.dtw(np.c_[pa, qa], np.c_[pb, -qb], band=band, angle_scale=scale)  # signs free
    assert got_cost == pytest.approx(want_cost, rel=1e-9)
    assert [tuple(p) for p in got_path.tolist()] == want_path
    # angle_scale 0 is the positions-only DTW.
    c0, p0 = gco.dtw(np.c_[pa, qa], np.c_[pb, qb], band=band, angle_scale=0.0)
    c3, p3 = gco.dtw(pa, pb, band=band)
    assert c0 == c3 and np.array_equal(p0, p3)


def test_dtw_pose_errors_are_value_errors():
    p = np.c_[np.zeros((4, 3)), np.tile([0, 0, 0, 1.0], (4, 1))]
    with pytest.raises(ValueError, match="angle_scale"):
        gco.dtw(p, p, angle_scale=-1.0)
    with pytest.raises(ValueError, match="zero or not finite"):
        gco.dtw(p, np.c_[np.zeros((4, 3)), np.zeros((4, 4))])


def random_sets(seed: int, sets: int, k: int, spread: float) -> np.ndarray:
    rng = np.random.default_rng(seed)
    centre = Rotation.random(sets, random_state=seed)
    out = np.empty((sets, k, 4))
    for i in range(k):
        out[:, i] = (centre * Rotation.from_rotvec(rng.normal(0, spread, (sets, 3)))).as_quat()
    return out * rng.choice([-1.0, 1.0], (sets, k, 1))  # signs must not matter


@pytest.mark.parametrize("spread", [1e-4, 0.3, 1.2])
def test_batched_quaternion_average_matches_scipy(spread):
    q = random_sets(int(spread * 10), 300, 5, spread)
    w = np.random.default_rng(1).uniform(0.1, 3.0, q.shape[:2])
    got, got_w = gco.average_quaternion(q), gco.average_quaternion(q, w)
    assert got.shape == (300, 4)
    for s in range(len(q)):
        for g, weights in ((got[s], None), (got_w[s], w[s])):
            want = Rotation.from_quat(q[s]).mean(weights=weights).as_quat()
            assert abs(abs(np.dot(g, want)) - 1.0) < 1e-9
            assert g[3] >= 0 and np.linalg.norm(g) == pytest.approx(1.0, abs=1e-12)
    # Each row is exactly the one-set call.
    assert np.array_equal(got[17], gco.average_quaternion(q[17]))
    assert np.array_equal(got_w[5], gco.average_quaternion(q[5], w[5]))


def test_batched_quaternion_average_errors_name_the_set():
    q = random_sets(0, 4, 3, 0.1)
    q[2, 1] = 0.0
    with pytest.raises(ValueError, match="set 2"):
        gco.average_quaternion(q)
    with pytest.raises(ValueError, match="weights"):
        gco.average_quaternion(random_sets(0, 4, 3, 0.1), np.ones((4, 2)))
    with pytest.raises(ValueError, match="set 1, weight 0"):
        gco.average_quaternion(random_sets(0, 4, 3, 0.1), np.array([[1, 1, 1], [-1, 1, 1], [1] * 3, [1] * 3]))


def test_fk_and_ik_from_threads_equal_the_serial_results():
    from gco.worksite import load_worksite

    robot = load_worksite().robot()
    rng = np.random.default_rng(3)
    lo, hi = robot.lower_limits, robot.upper_limits
    q = lo + (hi - lo) * rng.uniform(0.35, 0.65, (200, robot.dof))
    poses = robot.forward_kinematics(q)

    def work(_):
        return (robot.forward_kinematics(q), robot.inverse_kinematics_path(poses, q[0]).q,
                np.array([robot.inverse_kinematics(p, robot.nominal_configuration()).q for p in poses[::20]]))

    serial = work(None)
    with ThreadPoolExecutor(4) as ex:
        for got in ex.map(work, range(20)):  # 4 threads x 5 rounds
            for a, b in zip(got, serial):
                assert np.array_equal(a, b)


@pytest.mark.parametrize("quats", [
    [[0, 0, 0, 1], [1, 0, 0, 0]],                       # top eigenvalue repeated: any mix is an average
    [[0, 0, 0, 1], [0, 0, 0, 1], [0, 1, 0, 0], [0, 1, 0, 0]],
    [[0, 0, 0, 1]] * 3,                                 # rank one
    [[1e-9, 0, 0, 1], [0, 1e-9, 0, 1], [0, 0, 1e-9, 1]],  # nearly identical
])
def test_quaternion_average_is_a_top_eigenvector_in_degenerate_sets(quats):
    q = np.asarray(quats, float)
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    M = q.T @ q
    for got in (gco.average_quaternion(q), gco.average_quaternion(q[None])[0]):
        assert np.linalg.norm(got) == pytest.approx(1.0, abs=1e-12)
        assert got @ M @ got == pytest.approx(np.linalg.eigvalsh(M)[-1], abs=1e-12)
