"""Masks of the region where details are extracted: user masks and landmark hulls, feathered.

A mask is ``(H, W)`` float32 in [0, 1]; 1 keeps the extracted normal, 0 gives the flat normal.
"""

from __future__ import annotations

import cv2
import numpy as np

WORK_SIZE = 1024  # masks are smooth: they are feathered at this resolution, then scaled up


def face_span(points: np.ndarray) -> float:
    """The size of the face in pixels: the square root of the landmarks' convex hull area."""
    hull = cv2.convexHull(np.asarray(points, dtype=np.float32))
    return float(np.sqrt(max(cv2.contourArea(hull), 1.0)))


def default_feather(points: np.ndarray) -> float:
    """Feather width in pixels for a landmark hull: 4 % of the square root of its area."""
    return 0.04 * face_span(points)


def _work_scale(shape) -> float:
    return min(1.0, WORK_SIZE / max(shape[:2]))


def hull_mask(points: np.ndarray, shape: tuple[int, int], feather: float | None = None) -> np.ndarray:
    """The convex hull of ``points`` (x, y), feathered inward over ``feather`` pixels (smoothstep)."""
    h, w = shape[:2]
    feather = default_feather(points) if feather is None else float(feather)
    s = _work_scale(shape)
    sh, sw = max(1, round(h * s)), max(1, round(w * s))
    hull = cv2.convexHull(((np.asarray(points, dtype=np.float64) + 0.5) * s - 0.5).astype(np.float32))
    inside = np.zeros((sh, sw), dtype=np.uint8)
    cv2.fillConvexPoly(inside, np.round(hull * 16).astype(np.int32), 1, lineType=cv2.LINE_AA, shift=4)
    if feather * s < 0.5:
        small = inside.astype(np.float32)
    else:
        dist = cv2.distanceTransform(inside, cv2.DIST_L2, 5)
        t = np.clip(dist / (feather * s), 0.0, 1.0)
        small = t * t * (3.0 - 2.0 * t)
    if (sh, sw) == (h, w):
        return small.astype(np.float32)
    return np.clip(cv2.resize(small.astype(np.float32), (w, h), interpolation=cv2.INTER_LINEAR), 0, 1)


def feather_mask(mask: np.ndarray, feather: float) -> np.ndarray:
    """Soften a user mask's border with a Gaussian of ``feather / 2`` pixels."""
    m = np.clip(mask.astype(np.float32), 0.0, 1.0)
    if feather <= 0:
        return m
    h, w = m.shape
    s = _work_scale(m.shape)
    if s < 1.0:
        small = cv2.resize(m, (max(1, round(w * s)), max(1, round(h * s))), interpolation=cv2.INTER_AREA)
        small = cv2.GaussianBlur(small, (0, 0), max(0.5 * feather * s, 0.3))
        soft = cv2.resize(small, (w, h), interpolation=cv2.INTER_LINEAR)
    else:
        soft = cv2.GaussianBlur(m, (0, 0), 0.5 * feather)
    return np.clip(soft, 0.0, 1.0).astype(np.float32)
