"""Adversarial cases over the bound API and their judges, shared by the hypothesis test
(tests/py/test_fuzz.py) and the long campaign (bench/fuzz.py).

A case draws its inputs from a `Source` (hypothesis data or a numpy generator), calls one
function and classifies what happened: ``ok`` (a finite result that agrees with an independent
oracle: PyBullet FK, scipy's quaternion mean, a brute-force DTW, Monte Carlo volumes, or the
documented definition), ``clean`` (a ValueError with a message, or pybind11's TypeError for an
argument of the wrong Python type), ``wrong`` (a non-finite result, an input outside the
documented domain accepted, or a disagreement with the oracle) and ``traceback`` (any other
exception)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

import gco

URDF = Path(__file__).resolve().parents[2] / "assets" / "urdf" / "kuka_kr120r2500pro.urdf"

FLOATS = [0.0, -0.0, 1.0, -1.0, 0.5, 1e-3, 3.0, 1e6, 1e7, 1e-308, 5e-324, 1e308, -1e308,
          float("nan"), float("inf"), float("-inf"), 2.0**31]
INTS = [0, 1, 2, 3, 7, -1, -5, 64, 4096, 4097, 10**4, 10**6, 2**31, 2**63 - 1, 10**23]
ODD = [1 + 1j, "abc", None, [], True, object()]


class Wrong(AssertionError):
    """A silent wrong result: what the judge found."""


class Source:
    """Where a case's choices come from."""

    def __init__(self, integer, uniform):
        self._integer = integer  # (lo, hi) -> int in [lo, hi]
        self._uniform = uniform  # (lo, hi) -> float

    @classmethod
    def from_rng(cls, rng: np.random.Generator) -> "Source":
        return cls(lambda lo, hi: int(rng.integers(lo, hi + 1)),
                   lambda lo, hi: float(rng.uniform(lo, hi)))

    @classmethod
    def from_hypothesis(cls, data) -> "Source":
        from hypothesis import strategies as st

        return cls(lambda lo, hi: data.draw(st.integers(lo, hi)),
                   lambda lo, hi: data.draw(st.floats(lo, hi, allow_nan=False)))

    def integer(self, lo: int, hi: int) -> int:
        return self._integer(lo, hi)

    def uniform(self, lo: float, hi: float) -> float:
        return self._uniform(lo, hi)

    def choice(self, seq):
        return seq[self.integer(0, len(seq) - 1)]

    def chance(self, p: float) -> bool:
        return self.uniform(0.0, 1.0) < p

    def array(self, shape, lo=-1.0, hi=1.0) -> np.ndarray:
        n = int(np.prod(shape))
        return np.array([self.uniform(lo, hi) for _ in range(n)]).reshape(shape)

    def spoil(self, a: np.ndarray):
        """`a` made adversarial: a special value, another dtype, another shape or no array."""
        kind = self.integer(0, 5)
        a = np.array(a, dtype=float)
        if kind == 0 and a.size:
            a.flat[self.integer(0, a.size - 1)] = self.choice(FLOATS)
            return a
        if kind == 1:
            return a + 1j * self.choice([0.0, 1.0])
        if kind == 2:
            with np.errstate(all="ignore"):
                return a.astype(self.choice([bool, object, str, np.float32, np.int64]))
        if kind == 3:
            return a.reshape(-1) if a.ndim > 1 else a[:, None]
        if kind == 4:
            return a[: self.integer(0, max(len(a) - 1, 0))]
        return self.choice(ODD)


class Context:
    """What the cases need, built once per process: a robot, PyBullet with the same URDF, a
    small aligned set, its cylinder and a demonstration."""

    def __init__(self):
        import pybullet as p

        self.robot = gco.Robot.from_urdf_file(str(URDF))
        self.p = p
        self.client = p.connect(p.DIRECT)
        self.body = p.loadURDF(str(URDF), useFixedBase=True, physicsClientId=self.client)
        self.joint = {}
        for i in range(p.getNumJoints(self.body, physicsClientId=self.client)):
            info = p.getJointInfo(self.body, i, physicsClientId=self.client)
            self.joint[info[1].decode()] = i
            if info[12].decode() == self.robot.tip_link:
                self.tip = i
        rng = np.random.default_rng(0)
        s = np.linspace(0, 1, 40)
        P = np.stack([np.stack([s, 0.1 * k + 0.05 * np.sin(3 * s), s**2], 1)
                      for k in range(4)]) + rng.normal(0, 1e-3, (4, 40, 3))
        Q = np.tile([0, 0, 0, 1.0], (4, 40, 1))
        self.aligned = gco.AlignedSet(P, Q)
        self.gc = gco.GeneralizedCylinder.encode(P, Q)
        self.demo = gco.Demonstration(np.linspace(0, 4, 40), P[0], Q[0])

    def bullet_fk(self, q: np.ndarray) -> np.ndarray:
        p = self.p
        for name, v in zip(self.robot.joint_names, q):
            p.resetJointState(self.body, self.joint[name], float(v), physicsClientId=self.client)
        st = p.getLinkState(self.body, self.tip, computeForwardKinematics=True,
                            physicsClientId=self.client)
        return np.array([*st[4], *st[5]])


def _finite(x) -> None:
    if not np.all(np.isfinite(np.asarray(x, dtype=float))):
        raise Wrong(f"non-finite result {x!r}"[:200])


def _angle(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    chord = min(np.linalg.norm(a - b), np.linalg.norm(a + b))
    return 4.0 * math.asin(min(chord / 2.0, 1.0))


# --------------------------------------------------------------------------------- the cases
def case_fk(ctx: Context, src: Source) -> None:
    lo, hi = ctx.robot.lower_limits, ctx.robot.upper_limits
    q = np.array([src.uniform(a, b) for a, b in zip(lo, hi)])
    if src.chance(0.4):
        return _expect_clean(lambda: ctx.robot.forward_kinematics(src.spoil(q)), may_pass=True,
                             judge=_finite)
    got = ctx.robot.forward_kinematics(q)
    want = ctx.bullet_fk(q)
    if np.linalg.norm(got[:3] - want[:3]) > 1e-6 or _angle(got[3:], want[3:]) > 1e-6:
        raise Wrong(f"FK {got} != PyBullet {want} at q={q}")


def case_average_quaternion(ctx: Context, src: Source) -> None:
    from scipy.spatial.transform import Rotation

    n = src.integer(1, 8)
    # A cluster, so the average is well conditioned (scipy and Markley agree then).
    q = np.array([Rotation.from_rotvec(0.3 * src.array(3)).as_quat() for _ in range(n)])
    w = np.array([src.uniform(0.1, 2.0) for _ in range(n)]) * src.choice([1.0, 1e-300, 1e300])
    if src.chance(0.4):
        bad_q, bad_w = (src.spoil(q), w) if src.chance(0.5) else (q, src.spoil(w))
        return _expect_clean(lambda: gco.average_quaternion(bad_q, bad_w), may_pass=True,
                             judge=_finite)
    got = gco.average_quaternion(q, w)
    _finite(got)
    want = Rotation.from_quat(q).mean(weights=w / w.max()).as_quat()
    if _angle(got, want) > 1e-6:
        raise Wrong(f"average {got} != scipy {want}")


def _brute_force_dtw(a: np.ndarray, b: np.ndarray) -> float:
    """The least cost over every monotone path of (1,1), (1,0), (0,1) steps: enumerated."""
    n, m = len(a), len(b)
    best = math.inf
    for steps in _paths(n - 1, m - 1):
        i = j = 0
        cost = float(np.linalg.norm(a[0] - b[0]))
        for di, dj in steps:
            i, j = i + di, j + dj
            cost += float(np.linalg.norm(a[i] - b[j]))
        best = min(best, cost)
    return best


def _paths(n: int, m: int):
    if n == 0 and m == 0:
        yield ()
        return
    for di, dj in ((1, 1), (1, 0), (0, 1)):
        if di <= n and dj <= m:
            for rest in _paths(n - di, m - dj):
                yield ((di, dj),) + rest


def case_dtw(ctx: Context, src: Source) -> None:
    a = src.array((src.integer(1, 5), 3))
    b = src.array((src.integer(1, 5), 3))
    if src.chance(0.4):
        bad = (src.spoil(a), b) if src.chance(0.5) else (a, src.spoil(b))
        return _expect_clean(lambda: gco.dtw(*bad), may_pass=True,
                             judge=lambda r: _finite(r[0]))
    cost, _ = gco.dtw(a, b)
    want = _brute_force_dtw(a, b)
    if not abs(cost - want) <= 1e-9 * max(1.0, want):
        raise Wrong(f"DTW cost {cost} != brute force {want}")


def _random_box(src: Source, name: str):
    from scipy.spatial.transform import Rotation

    size = np.array([src.uniform(0.05, 1.0) for _ in range(3)])
    pose = np.concatenate([src.array(3, -0.5, 0.5), Rotation.from_rotvec(src.array(3, -3, 3))
                           .as_quat()])
    return size, pose


def case_volume(ctx: Context, src: Source) -> None:
    from scipy.spatial.transform import Rotation

    (sa, pa), (sb, pb) = _random_box(src, "a"), _random_box(src, "b")
    if src.chance(0.4):
        size = src.spoil(sa) if src.chance(0.5) else sa * src.choice(FLOATS)
        return _expect_clean(lambda: gco.OrientedBox("a", size, pa).volume(), may_pass=True,
                             judge=lambda v: _check_volume(v, size))
    a, b = gco.OrientedBox("a", sa, pa), gco.OrientedBox("b", sb, pb)
    got = gco.intersection_volume(a, b)
    _finite(got)
    # Monte Carlo: uniform points in a, the fraction inside b.
    rng = np.random.default_rng(src.integer(0, 2**31))
    n = 20000
    local = (rng.random((n, 3)) - 0.5) * sa
    world = Rotation.from_quat(pa[3:]).apply(local) + pa[:3]
    in_b = np.all(np.abs(Rotation.from_quat(pb[3:]).inv().apply(world - pb[:3])) <= sb / 2, 1)
    va = float(np.prod(sa))
    frac = in_b.mean()
    sigma = va * math.sqrt(max(frac * (1 - frac), 1.0 / n) / n)
    if abs(got - va * frac) > 5 * sigma + 1e-12:
        raise Wrong(f"intersection {got} != Monte Carlo {va * frac} +- {sigma}")


def _check_volume(v, size) -> None:
    _finite(v)
    if not math.isclose(v, math.prod(float(s) for s in np.asarray(size, float)), rel_tol=1e-12):
        raise Wrong(f"volume {v} of size {size}")


def case_threshold(ctx: Context, src: Source) -> None:
    size = np.array([src.uniform(0.01, 2.0) for _ in range(3)])
    if src.chance(0.5):
        size = src.spoil(size)

    def judge(t):
        s = np.asarray(size, float)
        if not (np.all(s > 0) and np.all(np.isfinite(s))):
            raise Wrong(f"threshold {t} accepted size {size!r}")
        if not math.isclose(t, s.max() * s.min() * 0.005, rel_tol=1e-12):
            raise Wrong(f"threshold {t} of {s}")
        _finite(t)

    return _expect_clean(lambda: gco.volumetric_threshold(size), may_pass=True, judge=judge)


# Every documented range, stated independently of the code (PlannerOptions docs, headers).
PLANNER_DOMAIN = {
    "component_half_diagonal": lambda v: math.isfinite(v) and v >= 0,
    "minimum_radius": lambda v: math.isfinite(v) and 0 < v <= 1e6,
    "coplanar_tolerance": lambda v: math.isfinite(v) and v >= 0,
    "connection_spacing": lambda v: math.isfinite(v) and v >= 0,
    "shift_ratio": lambda v: 0 <= v <= 1,
    "ik_position_tolerance": lambda v: math.isfinite(v) and v > 0,
    "ik_orientation_tolerance": lambda v: math.isfinite(v) and v > 0,
    "max_joint_step": lambda v: math.isfinite(v) and v > 0,
    "ik_max_iterations": lambda v: 1 <= v <= 100000,
    "ik_restarts": lambda v: 0 <= v <= 10000,
    "k": lambda v: v >= 0,
    "guide": lambda v: v >= -1,
}


def case_planner_options(ctx: Context, src: Source) -> None:
    key = src.choice(sorted(PLANNER_DOMAIN))
    value = src.choice(FLOATS + INTS + ODD)

    def judge(o):
        got = getattr(o, key)
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            if not PLANNER_DOMAIN[key](value):
                raise Wrong(f"PlannerOptions({key}={value!r}) accepted")
        elif not isinstance(value, bool):
            raise Wrong(f"PlannerOptions({key}={value!r}) accepted as {got!r}")

    return _expect_clean(lambda: gco.PlannerOptions(**{key: value}), may_pass=True, judge=judge)


def case_sizes(ctx: Context, src: Source) -> None:
    """Counts and sizes: resample n, mesh resolution, connection spacing, RDP and idle eps; the
    bounds of issue 26 (a huge size is a clean ValueError, a valid one a correct result):
    orientation_profile n, the DTW band, place_keys and critical k, time_parameterize's shape,
    seat_symmetry, the sweep resolution, the demonstrations of a cylinder and of preprocess,
    and empty orientations."""
    which = src.integer(0, 13)
    big = [10**6 + 1, 2**30, 2**30 + 1, 2**62, -2**63]  # around the bounds, and beyond
    if which == 0:
        n = src.choice(INTS)

        def judge(d):
            if not 2 <= n <= 10**6 or len(d.time) != n:
                raise Wrong(f"resample({n}) gave {len(d.time)} samples")
            _finite(d.positions)
        return _expect_clean(lambda: gco.resample(ctx.demo, n), may_pass=True, judge=judge)
    if which == 1:
        k = src.choice(INTS)

        def judge(m):
            if not 3 <= k <= 4096 or m.shape != (ctx.gc.sections * k, 3):
                raise Wrong(f"mesh({k}) gave {m.shape}")
            _finite(m)
        return _expect_clean(lambda: ctx.gc.mesh(k), may_pass=True, judge=judge)
    if which == 2:
        spacing = src.choice(FLOATS)
        start = np.array([1.0, 1.0, -1.0, 0, 0, 0, 1])

        def judge(s):
            rows = np.asarray(s.positions).shape[1] - 40
            if not (math.isfinite(spacing) and spacing > 0) or rows > 10000:
                raise Wrong(f"connect_start(spacing={spacing}) gave {rows} line samples")
            _finite(s.positions)
        return _expect_clean(lambda: gco.connect_start(ctx.aligned, start, spacing),
                             may_pass=True, judge=judge)
    if which in (3, 4):
        eps = src.choice(FLOATS)
        fn = gco.rdp_keypoints if which == 3 else gco.remove_idle

        def judge(r):
            if not (math.isfinite(eps) and eps >= 0):
                raise Wrong(f"{fn.__name__}(eps={eps}) accepted")
        return _expect_clean(lambda: fn(ctx.demo, eps, 0.01), may_pass=True, judge=judge)

    def about_z(angle):
        return np.array([0.0, 0.0, math.sin(angle / 2), math.cos(angle / 2)])

    if which == 5:  # orientation_profile: n in [1, 10^6]; the slerp from start to final
        n = src.choice(INTS + big)
        none = gco.CriticalOrientations([], np.zeros((0, 4)))

        def judge(p):
            p = np.asarray(p)
            if not 1 <= n <= 10**6 or p.shape != (n, 4):
                raise Wrong(f"orientation_profile({n}) gave {p.shape}")
            _finite(p)
            for i in {0, n // 3, n - 1}:
                t = i / (n - 1) if n > 1 else 0.0
                if _angle(p[i], about_z(t)) > 1e-9:
                    raise Wrong(f"orientation_profile({n}) row {i} is {p[i]}, not at {t} rad")
        return _expect_clean(lambda: gco.orientation_profile(n, about_z(0), none, about_z(1.0)),
                             may_pass=True, judge=judge)
    if which == 6:  # the DTW band: < 0 (none) or in [0, 2^30]; an optimal path within it
        a = src.array((src.integer(1, 5), 3))
        b = src.array((src.integer(1, 5), 3))
        band = src.choice(INTS + big)

        def judge(r):
            cost, path = r
            path = np.asarray(path)
            if not (band < 0 or band <= 2**30):
                raise Wrong(f"dtw(band={band}) accepted")
            n, m = len(a), len(b)
            w = max(n, m) if band < 0 else max(band, abs(n - m))
            steps = {tuple(s) for s in np.diff(path, axis=0)}
            if (tuple(path[0]) != (0, 0) or tuple(path[-1]) != (n - 1, m - 1)
                    or not steps <= {(1, 1), (1, 0), (0, 1)}
                    or np.any(np.abs(path[:, 0] - path[:, 1]) > w)):
                raise Wrong(f"dtw(band={band}) path {path.tolist()} is not admissible")
            along = sum(float(np.linalg.norm(a[i] - b[j])) for i, j in path)
            best = _brute_force_dtw(a, b)
            tol = 1e-9 * max(1.0, best)
            if abs(cost - along) > tol or cost < best - tol or \
                    (w >= max(n, m) - 1 and abs(cost - best) > tol):
                raise Wrong(f"dtw(band={band}) cost {cost} (path {along}, optimum {best})")
        return _expect_clean(lambda: gco.dtw(a, b, band), may_pass=True, judge=judge)
    if which == 7:  # place_keys: k in [0, 10^6]; at most k keys, all of them candidates
        k = src.choice(INTS + big)
        ref = np.array([about_z(src.uniform(-1.0, 1.0)) for _ in range(12)])
        candidates = list(range(1, 11))

        def judge(keys):
            keys = list(keys)
            if not 0 <= k <= 10**6:
                raise Wrong(f"place_keys(k={k}) accepted")
            if keys != sorted(set(keys)) or not set(keys) <= set(candidates) or len(keys) > k:
                raise Wrong(f"place_keys(k={k}) gave {keys}")
        return _expect_clean(lambda: gco.place_keys(ref, candidates, k, ref[0], ref[-1]),
                             may_pass=True, judge=judge)
    if which == 8:  # NearPlane k in [0, 10^6]; k >= the near-plane count takes them all
        k = src.choice(INTS + big)

        def near(k):
            return gco.critical_orientations(ctx.gc, gco.CriticalPolicy.NearPlane, k,
                                             [0, 0, 0.5], [0, 0, 1], 0.2)

        def judge(c):
            if not 0 <= k <= 10**6:
                raise Wrong(f"critical_orientations(k={k}) accepted")
            idx, every = list(c.indices), list(near(0).indices)
            if idx != sorted(set(idx)) or not set(idx) <= set(every) or \
                    (k >= len(every) and idx != every):
                raise Wrong(f"critical_orientations(k={k}) gave {idx} of {every}")
            _finite(c.orientations)
        return _expect_clean(lambda: near(k), may_pass=True, judge=judge)
    if which == 9:  # time_parameterize: 1..10^6 waypoints of >= 1 joint
        rows = src.choice([0, 1, 2, 5, 10**6 + 1])
        dof = src.choice([0, 1, 2])
        q = np.cumsum(src.array((min(rows, 5), dof), -0.5, 0.5), axis=0) if rows <= 5 \
            else np.zeros((rows, dof))

        def judge(t):
            t = np.asarray(t)
            if not (1 <= rows <= 10**6 and dof >= 1):
                raise Wrong(f"time_parameterize of a ({rows}, {dof}) path accepted")
            _finite(t)
            if len(t) != rows or t[0] != 0 or np.any(np.diff(t) < 0):
                raise Wrong(f"times {t} of a ({rows}, {dof}) path")
        return _expect_clean(lambda: gco.time_parameterize(q, np.ones(dof), np.ones(dof)),
                             may_pass=True, judge=judge)
    if which == 10:  # seat_symmetry in [1, 360]: each equivalent yaw is tried
        v = src.choice(INTS + [360, 361])

        def judge(o):
            if not 1 <= v <= 360 or o.seat_symmetry != v:
                raise Wrong(f"PlannerOptions(seat_symmetry={v}) gave {o.seat_symmetry}")
        return _expect_clean(lambda: gco.PlannerOptions(seat_symmetry=v), may_pass=True,
                             judge=judge)
    if which == 11:  # the sweep resolution: finite and >= 1e-6 m
        v = src.choice(FLOATS + [1e-6, 1e-7, 1e-4])

        def set_resolution():
            scene = gco.Scene()
            scene.resolution = v
            return scene

        def judge(scene):
            if not (math.isfinite(v) and v >= 1e-6) or scene.resolution != v:
                raise Wrong(f"Scene.resolution = {v} gave {scene.resolution}")
        return _expect_clean(set_resolution, may_pass=True, judge=judge)
    if which == 12:  # a cylinder of 3..200 demonstrations (evenly on a circle: exact); no empty
        if src.chance(0.3):  # orientations given but empty are an error, never "without"
            empty = src.choice([[], (), np.zeros((0, 4)), np.zeros((0, 40, 4))])
            return _expect_clean(lambda: gco.GeneralizedCylinder.encode(ctx.aligned.positions,
                                                                        empty),
                                 may_pass=False, judge=None)
        m, r = src.choice([0, 1, 2, 3, 4, 7, 200, 201, 1000]), 0.05
        ang = 2 * np.pi * np.arange(m) / max(m, 1)
        z = np.linspace(0.0, 1.0, 3)
        P = np.stack([np.c_[np.full(3, r * math.cos(t)), np.full(3, r * math.sin(t)), z]
                      for t in ang]) if m else np.zeros((0, 3, 3))

        def judge(gc):
            if not 3 <= m <= 200 or gc.sections != 3:
                raise Wrong(f"a cylinder of {m} demonstrations accepted")
            if not np.allclose(gc.areas, math.pi * r * r, rtol=1e-9, atol=0):
                raise Wrong(f"{m} demonstrations on a circle of area {math.pi * r * r}: "
                            f"{gc.areas}")
        return _expect_clean(lambda: gco.GeneralizedCylinder.encode(P), may_pass=True,
                             judge=judge)
    # preprocess of 1..200 demonstrations (every pair aligned by DTW)
    m = src.choice([0, 1, 3, 200, 201, 1000])
    options = gco.PreprocessOptions(samples=8)

    def judge(pre):
        if not 1 <= m <= 200:
            raise Wrong(f"preprocess of {m} demonstrations accepted")
        if (pre.aligned.demonstrations, pre.aligned.samples) != (m, 8):
            raise Wrong(f"preprocess of {m} gave {pre.aligned.demonstrations} x "
                        f"{pre.aligned.samples}")
        _finite(pre.positions)
    return _expect_clean(lambda: gco.preprocess([ctx.demo] * m, options), may_pass=True,
                         judge=judge)


def case_time_parameterize(ctx: Context, src: Source) -> None:
    q = np.cumsum(src.array((src.integer(1, 6), 2), -0.5, 0.5), axis=0)
    v = np.array([src.uniform(0.1, 3) for _ in range(2)])
    a = np.array([src.uniform(0.1, 3) for _ in range(2)])
    scale = src.choice([1.0, 0.5, 1e-308, 5e-324, 0.0, -1.0, float("nan"), 1e-3])
    if src.chance(0.3):
        q = src.spoil(q)

    def judge(t):
        _finite(t)
        t = np.asarray(t)
        if not (0 < scale <= 1):
            raise Wrong(f"velocity_scale {scale} accepted")
        if len(t) != len(q) or np.any(np.diff(t) < 0):
            raise Wrong(f"times {t} not non-decreasing")
        dt = np.diff(t)
        dq = np.abs(np.diff(np.asarray(q, float), axis=0))
        moving = dt > 0
        if np.any(dq[~moving] > 1e-9):  # below 1e-9 rad a step is rounding (documented)
            raise Wrong("a joint moves in zero time")
        if np.any(dq[moving] / dt[moving, None] > v * scale * (1 + 1e-6)):
            raise Wrong("a velocity limit is exceeded")
    return _expect_clean(lambda: gco.time_parameterize(q, v, a, scale), may_pass=True,
                         judge=judge)


CASES = {f.__name__[5:]: f for f in (case_fk, case_average_quaternion, case_dtw, case_volume,
                                      case_threshold, case_planner_options, case_sizes,
                                      case_time_parameterize)}


# The file surfaces, each in a module of its own (they import Source and Wrong from here).
from fuzz_planfiles import CASES as _PLAN_CASES  # noqa: E402
from fuzz_scenes import CASES as _SCENE_CASES  # noqa: E402
from fuzz_demofiles import CASES as _DEMO_CASES  # noqa: E402

CASES.update(_PLAN_CASES)
CASES.update(_DEMO_CASES)
CASES.update({k: v for k, v in _SCENE_CASES.items() if k != "check_scene_cli"})
#: the slow one (a subprocess per case): bench/fuzz.py runs it, test_fuzz_scenes.py a few
SLOW_CASES = {"check_scene_cli": _SCENE_CASES["check_scene_cli"]}


def _expect_clean(call, may_pass: bool, judge) -> str:
    """Runs `call`: "clean" on a clean error, else `judge` sees the result (raising Wrong)."""
    try:
        result = call()
    except ValueError as exc:
        if not str(exc):
            raise Wrong("ValueError without a message") from None
        return "clean"
    except TypeError as exc:
        if "incompatible function arguments" in str(exc) or "incompatible constructor" in str(exc):
            return "clean"  # pybind11's own check of a Python argument type
        raise
    if not may_pass:
        raise Wrong(f"accepted: {result!r}"[:200])
    judge(result)
    return "ok"


def classify(ctx: Context, name: str, src: Source, cases: dict | None = None) -> tuple[str, str]:
    """(outcome, detail) of one case of `cases` (default CASES): ok, clean, wrong or
    traceback."""
    try:
        outcome = (CASES if cases is None else cases)[name](ctx, src) or "ok"
    except Wrong as exc:
        return "wrong", str(exc)
    except ValueError as exc:
        return "clean", str(exc)
    except TypeError as exc:
        if "incompatible function arguments" in str(exc):
            return "clean", str(exc)
        return "traceback", f"{type(exc).__name__}: {exc}"
    except Exception as exc:  # noqa: BLE001 - that is the outcome being counted
        return "traceback", f"{type(exc).__name__}: {exc}"
    return outcome, ""

