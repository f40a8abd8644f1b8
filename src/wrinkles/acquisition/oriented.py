"""Smoothing along the creases: a Gaussian long along each pixel's crease and narrow across it.

Arrays in, arrays out; the axis ``(axis_x, axis_y)`` is across the crease, in the normal frame
(x right, y up), as :func:`wrinkles.acquisition.valleys.crease_axis` gives it.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from .ratio import blur


def _oriented_kernel(theta: float, along: float, across: float) -> np.ndarray:
    r = math.ceil(3.0 * max(along, across))
    yy, xx = np.mgrid[-r : r + 1, -r : r + 1].astype(np.float64)
    u = xx * math.cos(theta) + yy * math.sin(theta)
    v = -xx * math.sin(theta) + yy * math.cos(theta)
    k = np.exp(-0.5 * (u / along) ** 2 - 0.5 * (v / across) ** 2)
    return (k / k.sum()).astype(np.float32)


def oriented_blur(
    image: np.ndarray,
    axis_x: np.ndarray,
    axis_y: np.ndarray,
    along: float,
    across: float,
    *,
    orientations: int,
) -> np.ndarray:
    """``image`` blurred by a Gaussian ``along`` pixels long in the direction normal to the axis
    (along the crease) and ``across`` wide along it, per pixel: the filter at the two nearest of
    ``orientations`` directions (``RobustParams.orientations``), interpolated."""
    if along <= across:
        return blur(image, across)
    # the crease's direction in the image frame (y down), modulo pi, in units of the step
    pos = ((np.arctan2(-axis_y, axis_x) + np.pi / 2) % np.pi) * (orientations / np.pi)
    out = np.zeros_like(image)
    for k in range(orientations):
        d = np.abs(pos - k)
        w = np.clip(1.0 - np.minimum(d, orientations - d), 0.0, 1.0).astype(np.float32)
        if w.any():
            kernel = _oriented_kernel(k * np.pi / orientations, along, across)
            out += w * cv2.filter2D(image, -1, kernel, borderType=cv2.BORDER_REFLECT)
    return out


def reduced_oriented_blur(
    image: np.ndarray,
    axis_x: np.ndarray,
    axis_y: np.ndarray,
    along: float,
    across: float,
    g: int,
    *,
    pre_blur: float,
    orientations: int,
) -> np.ndarray:
    """:func:`oriented_blur` computed on every ``g``-th pixel: the image blurred round by
    ``pre_blur`` (at most ``across``), every ``g``-th pixel kept, the rest of the smoothing there
    (the variances add up to ``along`` and ``across``), and the result read back at every pixel
    bicubically. For smoothings at least 2 px wide, which keep nothing finer; ``g`` 1: as is."""
    if g <= 1:
        return oriented_blur(image, axis_x, axis_y, along, across, orientations=orientations)
    pre = min(pre_blur, across)
    small = np.ascontiguousarray(blur(image, pre)[::g, ::g])
    a = math.sqrt(max(along * along - pre * pre, 0.0)) / g  # the rest of the smoothing, in reduced pixels
    c = max(math.sqrt(max(across * across - pre * pre, 0.0)) / g, 0.25)
    ax, ay = np.ascontiguousarray(axis_x[::g, ::g]), np.ascontiguousarray(axis_y[::g, ::g])
    small = oriented_blur(small, ax, ay, a, c, orientations=orientations)
    h, w = image.shape
    mx, my = np.meshgrid(np.arange(w, dtype=np.float32) / g, np.arange(h, dtype=np.float32) / g)
    return cv2.remap(small, mx, my, cv2.INTER_CUBIC, borderMode=cv2.BORDER_REPLICATE)
