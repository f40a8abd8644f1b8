"""Thin-plate spline warps between two landmark sets.

Convention: a fitted spline maps points of the *source* set's image to the *target* set's image,
``(N, 2)`` ``(x, y)`` in, ``(N, 2)`` out. Used as an inverse map (output pixel -> where to sample
the input) the source is the output image: for acquisition, neutral -> expression.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import WrinklesError
from ..limits import MAX_LANDMARKS

_CHUNK = 1 << 15


def check_landmarks(points, name: str = "landmarks") -> np.ndarray:
    """Validate one landmark set: a finite ``(N, 2)`` array of at least 3 distinct, non-collinear points."""
    try:
        pts = np.asarray(points, dtype=np.float64)
    except (TypeError, ValueError):
        raise WrinklesError(f"{name}: not an array of (x, y) numbers") from None
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise WrinklesError(f"{name}: expected an (N, 2) array of (x, y) points, got shape {pts.shape}")
    if len(pts) < 3:
        raise WrinklesError(f"{name}: {len(pts)} points; a thin-plate warp needs at least 3")
    if len(pts) > MAX_LANDMARKS:
        raise WrinklesError(f"{name}: {len(pts)} points, over the limit of {MAX_LANDMARKS} (MAX_LANDMARKS)")
    bad = ~np.isfinite(pts).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise WrinklesError(f"{name}: point {i} has a NaN or infinite coordinate {pts[i].tolist()}")
    order = np.lexsort((pts[:, 1], pts[:, 0]))
    sp = pts[order]
    same = np.all(np.abs(np.diff(sp, axis=0)) < 1e-6, axis=1)
    if same.any():
        k = int(np.flatnonzero(same)[0])
        i, j = sorted((int(order[k]), int(order[k + 1])))
        raise WrinklesError(f"{name}: points {i} and {j} are duplicates at {pts[i].tolist()}")
    centred = pts - pts.mean(axis=0)
    sv = np.linalg.svd(centred, compute_uv=False)
    if sv[0] == 0 or sv[-1] / sv[0] < 1e-6:
        raise WrinklesError(f"{name}: all {len(pts)} points are collinear; a 2-D warp needs points off one line")
    return pts


def drop_coincident(src, dst, tol: float = 1e-6) -> tuple[np.ndarray, np.ndarray, list[int]]:
    """Drop every pair whose point coincides with an earlier one's in either set, from both sets.

    Real templates hold coincident points (Psychomorph ``.tem`` files list some twice; closed lips
    put upper and lower lip points on one spot); a thin-plate spline cannot pass one point to two
    places, so the later of each coinciding pair goes, consistently from both sets. Returns the
    kept points and the dropped indices. Non-finite points are left for :func:`check_landmarks`.
    """
    a, b = np.asarray(src, dtype=np.float64), np.asarray(dst, dtype=np.float64)
    if a.ndim != 2 or b.ndim != 2 or a.shape != b.shape or a.shape[1] != 2:
        return a, b, []
    drop = np.zeros(len(a), bool)
    for pts in (a, b):
        key = np.round(pts / tol).astype(np.int64) if np.isfinite(pts).all() else None
        if key is None:
            continue
        _, first = np.unique(key, axis=0, return_index=True)
        seen = np.zeros(len(pts), bool)
        seen[first] = True
        drop |= ~seen
    keep = ~drop
    return a[keep], b[keep], np.flatnonzero(drop).tolist()


def check_landmark_pair(src, dst, src_name: str = "landmarks_neutral", dst_name: str = "landmarks_expression"):
    """Validate two corresponding landmark sets; returns both as float64 arrays."""
    a, b = check_landmarks(src, src_name), check_landmarks(dst, dst_name)
    if len(a) != len(b):
        raise WrinklesError(f"{dst_name} has {len(b)} points, {src_name} has {len(a)}; they must correspond one to one")
    return a, b


def _kernel(r2: np.ndarray) -> np.ndarray:
    """TPS radial function U = r^2 log r, written with r^2 (0 at r = 0)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        k = 0.5 * r2 * np.log(r2)
    k[r2 <= 0] = 0.0
    return k


def _sq_dist(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    d = np.sum(a * a, axis=1)[:, None] + np.sum(b * b, axis=1)[None, :] - 2.0 * (a @ b.T)
    return np.maximum(d, 0.0, out=d)


@dataclass
class ThinPlateSpline:
    """A fitted 2-D thin-plate spline; call it on ``(M, 2)`` points.

    Attributes
    ----------
    control : (N, 2) float64
        Source landmarks, normalised (centred and scaled to unit RMS radius).
    weights : (N, 2) float64
        Radial coefficients.
    affine : (3, 2) float64
        Affine part on ``[1, u, v]`` of the normalised coordinates.
    loo_residuals : (N,) float64
        Leave-one-out error of each landmark in target pixels: the distance between the landmark's
        target and where the spline fitted to the other N-1 points sends it (Rippa's formula).
    fit_residuals : (N,) float64
        Distance between each target and where this spline sends its source (0 without smoothing).
    """

    centre: np.ndarray
    scale: float
    control: np.ndarray
    weights: np.ndarray
    affine: np.ndarray
    smoothing: float
    loo_residuals: np.ndarray
    fit_residuals: np.ndarray

    def _normalise(self, pts: np.ndarray) -> np.ndarray:
        return (np.asarray(pts, dtype=np.float64) - self.centre) / self.scale

    def __call__(self, points: np.ndarray) -> np.ndarray:
        """The spline at ``points`` ``(N, 2)``: where each maps to, ``(N, 2)``."""
        pts = self._normalise(np.asarray(points, dtype=np.float64).reshape(-1, 2))
        out = np.empty_like(pts)
        for s in range(0, len(pts), _CHUNK):
            p = pts[s : s + _CHUNK]
            k = _kernel(_sq_dist(p, self.control))
            out[s : s + _CHUNK] = k @ self.weights + self.affine[0] + p @ self.affine[1:]
        return out


def fit_tps(src: np.ndarray, dst: np.ndarray, smoothing: float = 0.0) -> ThinPlateSpline:
    """Fit a thin-plate spline sending ``src`` points to ``dst`` points.

    Parameters
    ----------
    src, dst : (N, 2) float64
        Corresponding points, ``(x, y)``; validated with :func:`check_landmark_pair`.
    smoothing : float
        Regularisation added to the kernel diagonal (0 interpolates exactly). It acts on the
        normalised coordinates (unit RMS radius), so the same value suits any image size; 0.01 to 1
        relax the warp around noisy landmarks.
    """
    src, dst = check_landmark_pair(src, dst, "source points", "target points")
    if not np.isfinite(smoothing) or smoothing < 0:
        raise WrinklesError(f"smoothing must be a number >= 0, got {smoothing}")
    n = len(src)
    centre = src.mean(axis=0)
    scale = float(np.sqrt(np.mean(np.sum((src - centre) ** 2, axis=1)))) or 1.0
    u = (src - centre) / scale
    a = np.zeros((n + 3, n + 3))
    a[:n, :n] = _kernel(_sq_dist(u, u)) + smoothing * np.eye(n)
    a[:n, n] = 1.0
    a[:n, n + 1 :] = u
    a[n, :n] = 1.0
    a[n + 1 :, :n] = u.T
    b = np.zeros((n + 3, 2))
    b[:n] = dst
    try:
        a_inv = np.linalg.inv(a)
    except np.linalg.LinAlgError:
        raise WrinklesError("the landmarks give a singular thin-plate system (degenerate point layout)") from None
    coef = a_inv @ b
    if not np.all(np.isfinite(coef)):
        raise WrinklesError("the landmarks give a singular thin-plate system (degenerate point layout)")
    diag = np.diag(a_inv)[:n]
    with np.errstate(divide="ignore", invalid="ignore"):
        loo = coef[:n] / diag[:, None]
    loo_res = np.linalg.norm(loo, axis=1)
    tps = ThinPlateSpline(centre, scale, u, coef[:n], coef[n:], float(smoothing), loo_res, np.zeros(n))
    tps.fit_residuals = np.linalg.norm(tps(src) - dst, axis=1)
    return tps
