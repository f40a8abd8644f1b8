"""Least-squares similarities of point sets (Umeyama): the head's motion between two shots."""

from __future__ import annotations

import numpy as np


def similarity(src: np.ndarray, dst: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """The least-squares similarity ``dst ~ s R src + t`` (Umeyama, no reflection): ``(s, R, t)``."""
    ms, md = src.mean(0), dst.mean(0)
    a, b = src - ms, dst - md
    u, sv, vt = np.linalg.svd(b.T @ a)
    d = np.eye(len(sv))
    d[-1, -1] = np.sign(np.linalg.det(u @ vt)) or 1.0
    r = u @ d @ vt
    s = float((sv * np.diag(d)).sum() / max((a**2).sum(), 1e-30))
    return s, r, md - s * r @ ms


def apply_similarity(s: float, r: np.ndarray, t: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """``s R p + t`` for each point ``p`` of ``pts``."""
    return s * np.asarray(pts, np.float64) @ r.T + t


def trimmed_similarity(src: np.ndarray, dst: np.ndarray, keep: float = 0.5, rounds: int = 4):
    """The similarity ``dst ~ s R src + t`` fitted on the points that fit it best: fitted on all,
    then again on the ``keep`` share of least residual, ``rounds`` times. A face's stable points
    (its outline, the nose) carry the head's motion; the expression moves the others.

    Parameters
    ----------
    src, dst : (N, D) float
    keep : float
        The share of points kept.
    rounds : int
        Refits.

    Returns
    -------
    (s, R, t) and the (N,) bool of the points kept
    """
    src, dst = np.asarray(src, np.float64), np.asarray(dst, np.float64)
    used = np.ones(len(src), bool)
    s, r, t = similarity(src, dst)
    n = max(3, int(np.ceil(keep * len(src))))
    for _ in range(rounds):
        res = np.linalg.norm(apply_similarity(s, r, t, src) - dst, axis=1)
        used = np.zeros(len(src), bool)
        used[np.argsort(res)[:n]] = True
        s, r, t = similarity(src[used], dst[used])
    return (s, r, t), used
