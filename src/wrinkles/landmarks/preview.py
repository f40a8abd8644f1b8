"""Pictures: landmarks and mesh over the photo; region masks in colour over the photo."""

from __future__ import annotations

import cv2
import numpy as np

from ..io.images import to_uint8

COLOURS = [
    (230, 80, 60),
    (250, 170, 40),
    (60, 170, 240),
    (40, 120, 230),
    (120, 210, 90),
    (70, 180, 60),
    (220, 90, 200),
    (180, 60, 170),
    (240, 230, 70),
    (90, 220, 220),
]


def _rgb(img):
    img = to_uint8(img)
    return np.repeat(img[..., None], 3, 2) if img.ndim == 2 else np.ascontiguousarray(img[..., :3])


def landmarks_preview(image: np.ndarray, points: np.ndarray, max_side: int = 1200) -> np.ndarray:
    """The photo with the face mesh's edges and points drawn.

    Parameters
    ----------
    image : (H, W, 3) or (H, W) array
        The photo.
    points : (478, 2) float
        Its landmarks.
    max_side : int
        The picture's long side, at most.

    Returns
    -------
    (h, w, 3) uint8
    """
    from .scheme import COUNT

    img = _rgb(image)
    s = min(1.0, max_side / max(img.shape[:2]))
    out = (
        cv2.resize(img, (round(img.shape[1] * s), round(img.shape[0] * s)), interpolation=cv2.INTER_AREA)
        if s < 1
        else img.copy()
    )
    p = np.round((np.asarray(points) + 0.5) * s * 16 - 8).astype(np.int32)
    if len(points) == COUNT:
        try:
            from mediapipe.python.solutions.face_mesh_connections import FACEMESH_TESSELATION

            for a, b in FACEMESH_TESSELATION:
                cv2.line(out, tuple(p[a]), tuple(p[b]), (90, 200, 255), 1, cv2.LINE_AA, shift=4)
        except ImportError:
            pass
    for q in p:
        cv2.circle(out, tuple(q), 16, (255, 60, 60), -1, cv2.LINE_AA, shift=4)
    return out


def regions_preview(image: np.ndarray, masks: dict[str, np.ndarray]) -> np.ndarray:
    """Each region tinted in its colour over the photo, with a legend.

    Parameters
    ----------
    image : (H, W, 3) or (H, W) array
        The photo.
    masks : dict of str to (H, W) float
        The zones (:func:`region_masks`).

    Returns
    -------
    (H, W, 3) uint8
    """
    img = _rgb(image).astype(np.float32)
    for k, m in enumerate(masks.values()):
        c = np.array(COLOURS[k % len(COLOURS)], np.float32)
        a = 0.55 * m[..., None]
        img = img * (1 - a) + c * a
    out = np.clip(img, 0, 255).astype(np.uint8)
    y = 24
    scale = max(0.5, out.shape[0] / 1400)
    for k, name in enumerate(masks):
        cv2.putText(
            out, name, (12, int(y)), cv2.FONT_HERSHEY_SIMPLEX, 0.7 * scale, COLOURS[k % len(COLOURS)], 2, cv2.LINE_AA
        )
        y += 28 * scale
    return out
