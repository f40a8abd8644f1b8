"""The preview of a fitted reference pose: the character at rest and in the fitted pose, side by side,
with the landmarks' wanted motion (from the photos) and the motion the fitted bones give, magnified."""

from __future__ import annotations

import numpy as np

from .renderer import Renderer
from .scene import has_real_texture
from .uvlandmarks import SKIN, project

WANTED = (80, 220, 90)  # the photos' motion, less the head's
FITTED = (255, 90, 60)  # what the fitted bones do


def _arrows(image: np.ndarray, camera, rest: np.ndarray, motion: np.ndarray, color, gain: float) -> None:
    import cv2

    size = (image.shape[1], image.shape[0])
    a = project(camera, rest, size)
    b = project(camera, rest + gain * np.c_[motion, np.zeros(len(motion))], size)
    for (x0, y0), (x1, y1) in zip(a, b, strict=True):
        p, q = (round(float(x0) * 16), round(float(y0) * 16)), (round(float(x1) * 16), round(float(y1) * 16))
        cv2.arrowedLine(image, p, q, color, 1, cv2.LINE_AA, shift=4, tipLength=0.3)


def fit_preview(ctx, character, fit, pose, size: int = 640) -> np.ndarray:
    """``(H, W, 3)`` uint8: the rest pose with the wanted motion, and ``pose`` (the fitted one, resolved)
    with the fitted motion over the wanted; arrows magnified so the largest is a tenth of the face.

    Parameters
    ----------
    ctx : moderngl.Context
        The GL context (passed in).
    character : Character
        The rig.
    fit : PoseFit
        What :func:`wrinkles.rig.fitting.fit_pose` returned.
    pose : Pose
        The fitted pose, resolved.
    size : int
        Pixels of each of the two panels.

    Returns
    -------
    (H, W, 3) uint8
        The two panels side by side.
    """
    from ..acquisition.preview import side_by_side

    plain = None if has_real_texture(character) else SKIN
    with Renderer(ctx, character, None, [], size=(size, size), samples=4, plain_color=plain) as r:
        r.set_camera(0.0, points=r.framing_points("face"), margin=1.1)
        before, after = r.render(character.skeleton.rest_pose()), r.render(pose)
        camera = r.camera
    face = float(np.ptp(fit.rest_points, axis=0)[:2].max())
    longest = float(np.linalg.norm(fit.target, axis=1).max()) or 1.0
    gain = max(1.0, 0.1 * face / longest)
    _arrows(before, camera, fit.rest_points, fit.target, WANTED, gain)
    _arrows(after, camera, fit.rest_points, fit.target, WANTED, gain)
    _arrows(after, camera, fit.rest_points, fit.fitted, FITTED, gain)
    return side_by_side(
        [(f"rest: photo motion x{gain:.0f} (green)", before), (f"fitted pose: bones' motion (red) x{gain:.0f}", after)],
        height=size,
    )
