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


def inverse(a: np.ndarray) -> np.ndarray:
    qi = quat_conj(a[3:])
    return pose(-quat_rotate(qi, a[:3]), qi)
