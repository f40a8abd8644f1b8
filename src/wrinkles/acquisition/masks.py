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


SKIN_WORK_SIZE = 512  # the skin test runs at about this many pixels on the long side


def _chromaticity(linear_rgb: np.ndarray, sigma: float) -> np.ndarray:
    c = cv2.GaussianBlur(linear_rgb, (0, 0), sigma)
    return c / np.maximum(c.sum(axis=-1, keepdims=True), 1e-4)


def skin_mask(
    neutral_rgb: np.ndarray,
    expression_rgb: np.ndarray,
    weight: np.ndarray,
    limits: tuple[float, float],
    sigma: float,
) -> np.ndarray:
    """Where both photos show skin: 1 there, 0 on hair, eyes, lips, background or clothing, in either.

    ``neutral_rgb``, ``expression_rgb``: linear RGB ``(h, w, 3)`` float32 of the two photos,
    registered (the expression warped onto the neutral), at any working resolution; ``weight``:
    where to take the skin's colour (the median chromaticity where ``weight > 0.5``). A white flash
    scales all three channels alike, so shading and creases leave a pixel's chromaticity alone; the
    L1 distance of each photo's chromaticity from the skin's fades the mask from 1 to 0 between
    ``limits``, the chromaticity blurred by ``sigma`` pixels (the robust method passes
    ``RobustParams.skin_distance`` and ``skin_blur``).
    """
    cn, ce = _chromaticity(neutral_rgb, sigma), _chromaticity(expression_rgb, sigma)
    sel = weight > 0.5
    skin = np.median(cn[sel] if sel.any() else cn.reshape(-1, 3), axis=0).astype(np.float32)
    d = np.maximum(np.abs(cn - skin).sum(axis=-1), np.abs(ce - skin).sum(axis=-1))
    t = np.clip((limits[1] - d) / (limits[1] - limits[0]), 0.0, 1.0)
    return (t * t * (3.0 - 2.0 * t)).astype(np.float32)
