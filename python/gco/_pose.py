"""Small pose helpers for building scenes and scripted motions (7-vectors x, y, z, qx, qy, qz, qw).

These only assemble inputs (keyframes, box poses); every pipeline step runs in the C++ core.
"""

from __future__ import annotations

import math

import numpy as np


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a * b of (x, y, z, w) quaternions."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array([
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ])


def quat_conj(q: np.ndarray) -> np.ndarray:
    return np.array([-q[0], -q[1], -q[2], q[3]])


def quat_axis_angle(axis, angle: float) -> np.ndarray:
    axis = np.asarray(axis, dtype=float)
    axis = axis / np.linalg.norm(axis)
    s = math.sin(angle / 2.0)
    return np.array([axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2.0)])


def quat_rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll), radians."""
    return quat_mul(quat_axis_angle((0, 0, 1), yaw),
                    quat_mul(quat_axis_angle((0, 1, 0), pitch), quat_axis_angle((1, 0, 0), roll)))


def quat_rotate(q: np.ndarray, v) -> np.ndarray:
    qv = np.array([v[0], v[1], v[2], 0.0])
    return quat_mul(quat_mul(q, qv), quat_conj(q))[:3]


def quat_angle(a: np.ndarray, b: np.ndarray) -> float:
    """Rotation angle between two orientations (sign-invariant), radians."""
    d = abs(float(np.dot(a, b)))
    return 2.0 * math.acos(min(1.0, d))


def slerp(a: np.ndarray, b: np.ndarray, t: float) -> np.ndarray:
    d = float(np.dot(a, b))
    if d < 0.0:
        b, d = -b, -d
    if d > 0.9995:
        q = a + t * (b - a)
        return q / np.linalg.norm(q)
    th = math.acos(d)
    return (math.sin((1 - t) * th) * a + math.sin(t * th) * b) / math.sin(th)


def pose(position, quaternion=(0.0, 0.0, 0.0, 1.0)) -> np.ndarray:
    q = np.asarray(quaternion, dtype=float)
    return np.concatenate([np.asarray(position, dtype=float), q / np.linalg.norm(q)])


def compose(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a * b for 7-vector poses (b expressed in a's frame)."""
    return pose(a[:3] + quat_rotate(a[3:], b[:3]), quat_mul(a[3:], b[3:]))


def compose_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a * b row by row for (N, 7) poses, either side one pose (7,) broadcast to the other's
    rows: quat_mul and quat_rotate's arithmetic on the columns (they take (4, ...) arrays)."""
    a, b = np.atleast_2d(np.asarray(a, float)), np.atleast_2d(np.asarray(b, float))
    a, b = np.broadcast_arrays(a, b)
    qa, qb = a[:, 3:].T, b[:, 3:].T
    v = np.vstack([b[:, :3].T, np.zeros(len(b))])
    rotated = quat_mul(quat_mul(qa, v), np.vstack([-qa[:3], qa[3:]]))[:3]
    return np.column_stack([a[:, :3] + rotated.T, quat_mul(qa, qb).T])


def inverse(a: np.ndarray) -> np.ndarray:
    qi = quat_conj(a[3:])
    return pose(-quat_rotate(qi, a[:3]), qi)
