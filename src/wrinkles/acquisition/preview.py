"""Pictures of the acquisition for people: the ratio visualised, a side-by-side preview."""

from __future__ import annotations

import cv2
import numpy as np

from ..conventions import encode_normals
from ..io.images import to_uint8

RATIO_CONTRAST = 2.5  # the ratio shown as 0.5 + 2.5 * (R - 1): R from 0.8 to 1.2 spans black to white


def ratio_picture(ratio: np.ndarray) -> np.ndarray:
    """The ratio as a grey uint8 image: mid-grey is 1 (no change), darker is darker than neutral."""
    return to_uint8(np.clip(0.5 + RATIO_CONTRAST * (ratio - 1.0), 0.0, 1.0))


def normals_picture(normals: np.ndarray) -> np.ndarray:
    """Unit normals as an RGB picture, ``(n + 1) / 2`` in uint8 (OpenGL convention).

    Parameters
    ----------
    normals : (H, W, 3) float
        Unit normals.

    Returns
    -------
    (H, W, 3) uint8
    """
    return to_uint8(encode_normals(normals))


def _rgb(img: np.ndarray) -> np.ndarray:
    img = to_uint8(img)
    return np.repeat(img[..., None], 3, axis=2) if img.ndim == 2 else img[..., :3]


def side_by_side(panels: list[tuple[str, np.ndarray]], height: int = 360) -> np.ndarray:
    """Panels scaled to one height, left to right, each labelled; uint8 RGB.

    Parameters
    ----------
    panels : list of (str, array)
        Each panel's label and picture (grey or RGB, uint8 or floats in [0, 1]).
    height : int
        Pixels of every panel.

    Returns
    -------
    (height, W, 3) uint8
    """
    out = []
    for label, img in panels:
        img = _rgb(img)
        h, w = img.shape[:2]
        nw = max(1, round(w * height / h))
        small = cv2.resize(img, (nw, height), interpolation=cv2.INTER_AREA if h > height else cv2.INTER_LINEAR)
        small = np.ascontiguousarray(small)
        cv2.rectangle(small, (0, 0), (min(nw, 12 + 11 * len(label)), 26), (0, 0, 0), -1)
        cv2.putText(small, label, (6, 19), cv2.FONT_HERSHEY_SIMPLEX, 0.55, (255, 255, 255), 1, cv2.LINE_AA)
        out.append(small)
        out.append(np.full((height, 4, 3), 255, np.uint8))
    return np.concatenate(out[:-1], axis=1)
