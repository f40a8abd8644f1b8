"""Eq. 7 and 8: wrinkle maps blended over the neutral normal map, per pixel.

Normals are tangent-space unit vectors, OpenGL frame (see :mod:`wrinkles.conventions`).
"""

from __future__ import annotations

import numpy as np

from ..choices import BLENDS

METHODS = BLENDS


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    flat = np.zeros_like(v)
    flat[..., 2] = 1.0
    return np.where(n > 1e-12, v / np.where(n > 1e-12, n, 1.0), flat)


def weighted_wrinkle(normal: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Eq. 7: ``eta = (0, 0, 1) + w * (n - (0, 0, 1))``."""
    eta = np.asarray(normal, dtype=np.float64) * w[..., None]
    eta[..., 2] += 1.0 - w
    return eta


def rnm(base: np.ndarray, detail: np.ndarray) -> np.ndarray:
    """Reoriented normal mapping (Barre-Brisebois and Hill 2012): ``detail`` carried onto ``base``."""
    t = np.asarray(base, dtype=np.float64).copy()
    t[..., 2] += 1.0
    u = np.asarray(detail, dtype=np.float64) * np.array([-1.0, -1.0, 1.0])
    r = t * (np.sum(t * u, axis=-1, keepdims=True) / t[..., 2:3]) - u
    return _unit(r)


def blend_normals(base, wrinkle_maps, coefficients, method: str = "whiteout") -> np.ndarray:
    """Blend ``K`` wrinkle maps over a base normal map with per-pixel coefficients.

    ``whiteout`` is Eq. 8 as the paper's notes (``shared/paper/NOTES.md``, not in this repository) read it, without the stray rho: ``normalize(n.xy + sum eta_i.xy, n.z * prod eta_i.z)``
    with ``eta_i`` from Eq. 7. ``rnm`` applies each weighted wrinkle normal in turn with reoriented
    normal mapping. All-zero coefficients return the (normalised) base.

    Parameters
    ----------
    base : (..., 3) float, unit normals
    wrinkle_maps : (K, ..., 3) float, unit normals
    coefficients : (K, ...) float in [0, 1]

    Returns
    -------
    (..., 3) float64, unit
    """
    if method not in METHODS:
        raise ValueError(f"unknown blend method {method!r} (use one of: {', '.join(METHODS)})")
    n = np.asarray(base, dtype=np.float64)
    maps = np.asarray(wrinkle_maps, dtype=np.float64)
    w = np.clip(np.asarray(coefficients, dtype=np.float64), 0.0, 1.0)
    if maps.shape[0] != w.shape[0]:
        raise ValueError(f"{maps.shape[0]} wrinkle maps but {w.shape[0]} coefficient sets")
    etas = [weighted_wrinkle(maps[i], w[i]) for i in range(maps.shape[0])]
    if method == "whiteout":
        out = n.copy()
        for eta in etas:
            out[..., :2] += eta[..., :2]
            out[..., 2] *= eta[..., 2]
        return _unit(out)
    out = _unit(n)
    for eta in etas:
        out = rnm(out, _unit(eta))
    return out
