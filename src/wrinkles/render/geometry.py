"""Mesh attributes the renderer needs and files may lack: vertex normals, tangents from UVs."""

from __future__ import annotations

import numpy as np


def vertex_normals(positions: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Area-weighted vertex normals, ``(V, 3)`` float32 (``(0, 0, 1)`` for unused vertices)."""
    p = np.asarray(positions, dtype=np.float64)
    t = np.asarray(triangles)
    fn = np.cross(p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]])
    n = np.zeros_like(p)
    for k in range(3):
        np.add.at(n, t[:, k], fn)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    out = np.where(length > 0, n / np.where(length > 0, length, 1), [0.0, 0.0, 1.0])
    return out.astype(np.float32)


def tangents_from_uvs(positions, normals, uvs, triangles) -> np.ndarray:
    """Per-vertex tangents ``(V, 4)`` from the UV layout (Lengyel's method), w = handedness.

    Convention: the tangent follows +U; the bitangent ``cross(N, T) * w`` points toward
    decreasing V, which is image-up in a glTF texture (V grows downward), the +Y of an OpenGL
    normal map.
    """
    p = np.asarray(positions, dtype=np.float64)
    n = np.asarray(normals, dtype=np.float64)
    uv = np.asarray(uvs, dtype=np.float64)
    t = np.asarray(triangles)
    e1, e2 = p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]]
    d1, d2 = uv[t[:, 1]] - uv[t[:, 0]], uv[t[:, 2]] - uv[t[:, 0]]
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    r = np.where(np.abs(det) > 1e-20, 1.0 / np.where(np.abs(det) > 1e-20, det, 1), 0.0)[:, None]
    sdir = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * r  # dP/du
    tdir = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * r  # dP/dv
    tan1 = np.zeros_like(p)
    tan2 = np.zeros_like(p)
    for k in range(3):
        np.add.at(tan1, t[:, k], sdir)
        np.add.at(tan2, t[:, k], tdir)
    tt = tan1 - n * np.sum(n * tan1, axis=1, keepdims=True)
    length = np.linalg.norm(tt, axis=1, keepdims=True)
    # a vertex with no usable UV gradient: any vector perpendicular to the normal
    fallback = np.cross(n, np.where(np.abs(n[:, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]]))
    tt = np.where(
        length > 1e-12,
        tt / np.where(length > 1e-12, length, 1),
        fallback / np.linalg.norm(fallback, axis=1, keepdims=True),
    )
    # bitangent = cross(N, T) * w must point along -dP/dv (image up)
    w = np.where(np.sum(np.cross(n, tt) * (-tan2), axis=1) < 0.0, -1.0, 1.0)
    return np.concatenate([tt, w[:, None]], axis=1).astype(np.float32)
