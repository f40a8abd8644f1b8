"""Rigid-body maths in NumPy: quaternions (x, y, z, w, as glTF), TRS <-> 4x4 matrices, slerp.

Every function is vectorised over leading axes.
"""

from __future__ import annotations

import numpy as np


def quat_normalize(q: np.ndarray) -> np.ndarray:
    """Quaternions ``(..., 4)`` scaled to unit length."""
    q = np.asarray(q, dtype=np.float64)
    n = np.sqrt(np.sum(q * q, axis=-1, keepdims=True))
    if np.all(n > 0):
        return q / n
    return np.where(n > 0, q / np.where(n > 0, n, 1), np.array([0, 0, 0, 1.0]))


def _quadratic_form() -> np.ndarray:
    """``T`` with ``R(q)[i, j] = sum_ab q_a q_b T[a, b, i, j]`` for a unit quaternion (x, y, z, w)."""
    t = np.zeros((4, 4, 3, 3))
    x, y, z, w = range(4)
    terms = {
        (0, 0): [(w, w, 1), (x, x, 1), (y, y, -1), (z, z, -1)],
        (1, 1): [(w, w, 1), (x, x, -1), (y, y, 1), (z, z, -1)],
        (2, 2): [(w, w, 1), (x, x, -1), (y, y, -1), (z, z, 1)],
        (0, 1): [(x, y, 2), (w, z, -2)],
        (1, 0): [(x, y, 2), (w, z, 2)],
        (0, 2): [(x, z, 2), (w, y, 2)],
        (2, 0): [(x, z, 2), (w, y, -2)],
        (1, 2): [(y, z, 2), (w, x, -2)],
        (2, 1): [(y, z, 2), (w, x, 2)],
    }
    for (i, j), ts in terms.items():
        for a, b, c in ts:
            t[a, b, i, j] += c
    return t.reshape(16, 9)


_QUAD = _quadratic_form()


def quat_to_matrix(q: np.ndarray, unit: bool = False) -> np.ndarray:
    """Quaternions ``(..., 4)`` (x, y, z, w) to rotation matrices ``(..., 3, 3)``.

    Written as one quadratic form (``q q^T`` times a constant table): two NumPy calls, which is
    what makes per-frame forward kinematics cheap. ``unit=True`` skips the normalisation.
    """
    q = np.asarray(q, dtype=np.float64) if unit else quat_normalize(q)
    outer = (q[..., :, None] * q[..., None, :]).reshape((*q.shape[:-1], 16))
    return (outer @ _QUAD).reshape((*q.shape[:-1], 3, 3))


def matrix_to_quat(m: np.ndarray) -> np.ndarray:
    """Rotation matrices ``(..., 3, 3)`` to unit quaternions (x, y, z, w), w >= 0."""
    m = np.asarray(m, dtype=np.float64)
    flat = m.reshape(-1, 3, 3)
    out = np.empty((len(flat), 4))
    for i, r in enumerate(flat):
        t = np.trace(r)
        if t > 0:
            s = np.sqrt(t + 1.0) * 2
            q = [(r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, 0.25 * s]
        elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
            s = np.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2]) * 2
            q = [0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s, (r[2, 1] - r[1, 2]) / s]
        elif r[1, 1] > r[2, 2]:
            s = np.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2]) * 2
            q = [(r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s, (r[0, 2] - r[2, 0]) / s]
        else:
            s = np.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1]) * 2
            q = [(r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s, (r[1, 0] - r[0, 1]) / s]
        out[i] = q
    out = quat_normalize(out)
    out[out[:, 3] < 0] *= -1
    return out.reshape((*m.shape[:-2], 4))


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product ``a * b`` (apply b, then a)."""
    ax, ay, az, aw = np.moveaxis(np.asarray(a, np.float64), -1, 0)
    bx, by, bz, bw = np.moveaxis(np.asarray(b, np.float64), -1, 0)
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )


def axis_angle_quat(axis, degrees) -> np.ndarray:
    """The quaternion ``(x, y, z, w)`` of a turn by ``degrees`` about ``axis``."""
    axis = np.asarray(axis, dtype=np.float64)
    axis = axis / np.linalg.norm(axis, axis=-1, keepdims=True)
    half = np.radians(np.asarray(degrees, dtype=np.float64))[..., None] / 2
    return np.concatenate([axis * np.sin(half), np.cos(half)], axis=-1)


def trs_to_matrix(t: np.ndarray, r: np.ndarray, s: np.ndarray, unit: bool = False) -> np.ndarray:
    """``T * R * S`` (glTF's order) as ``(..., 4, 4)`` matrices (``unit``: r is already unit)."""
    t, s = np.asarray(t, np.float64), np.asarray(s, np.float64)
    rot = quat_to_matrix(r, unit)
    m = np.zeros((*rot.shape[:-2], 4, 4))
    m[..., :3, :3] = rot * s[..., None, :]
    m[..., :3, 3] = t
    m[..., 3, 3] = 1.0
    return m


def matrix_to_trs(m: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    """Decompose one affine ``(4, 4)`` matrix into T, R (quaternion), S; the flag says exact."""
    m = np.asarray(m, dtype=np.float64)
    t = m[:3, 3].copy()
    a = m[:3, :3]
    s = np.linalg.norm(a, axis=0)
    if np.linalg.det(a) < 0:
        s[0] = -s[0]
    rot = a / np.where(s == 0, 1, s)
    q = matrix_to_quat(rot)
    exact = (
        bool(np.allclose(trs_to_matrix(t, q, s), m, atol=1e-6)) and abs(m[3, 3] - 1) < 1e-9 and np.allclose(m[3, :3], 0)
    )
    return t, q, s, exact


def slerp(q0: np.ndarray, q1: np.ndarray, u) -> np.ndarray:
    """Spherical interpolation between unit quaternions, the short way round."""
    q0, q1 = quat_normalize(q0), quat_normalize(q1)
    u = np.asarray(u, dtype=np.float64)[..., None]
    d = np.sum(q0 * q1, axis=-1, keepdims=True)
    q1 = np.where(d < 0, -q1, q1)
    d = np.abs(d)
    theta = np.arccos(np.clip(d, -1.0, 1.0))
    sin = np.sin(theta)
    small = sin < 1e-6
    w0 = np.where(small, 1 - u, np.sin((1 - u) * theta) / np.where(small, 1, sin))
    w1 = np.where(small, u, np.sin(u * theta) / np.where(small, 1, sin))
    return quat_normalize(w0 * q0 + w1 * q1)


def transform_points(m: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Apply ``(..., 4, 4)`` matrices to ``(..., 3)`` points (leading axes broadcast)."""
    p = np.asarray(p, dtype=np.float64)
    return np.einsum("...ij,...j->...i", m[..., :3, :3], p) + m[..., :3, 3]
