"""The multiscale bookkeeping: how big the face is against the reference, and a big face's photos
read reduced by an integer factor and its results scaled back up.

Reduced pixel ``i`` is the photo's pixels ``g * i`` to ``g * i + g - 1``, its centre
``g * i + (g - 1) / 2``.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import cv2
import numpy as np

from ..warp.tps import ThinPlateSpline
from .blocks import for_row_blocks
from .params import RobustParams

if TYPE_CHECKING:
    from .inputs import Inputs


def scale_of(face_span: float, params: RobustParams) -> float:
    """How much bigger than the reference (``params.face_reference``) a face is.

    Every blur of the robust acquisition is multiplied by it, so a 4000 px photo of a face reads
    like a 1350 px one, and a small crop like it too.

    Parameters
    ----------
    face_span : float
        The landmarks' span in pixels (:func:`~wrinkles.acquisition.masks.face_span`).
    params : RobustParams
        ``face_reference``, ``small_face`` and ``min_scale`` are read.

    Returns
    -------
    float
        The scale: the span over the reference at or above it; 1 from ``small_face`` of the
        reference up to it; smaller faces scale down, to at least ``min_scale``.
    """
    s = float(face_span) / params.face_reference
    if s >= 1.0:
        return s
    return 1.0 if s >= params.small_face else max(params.min_scale, s)


def work_factor(scale: float, params: RobustParams) -> int:
    """The integer factor a big face's photos are reduced by before the robust method reads them.

    ``scale`` (:func:`scale_of`) over ``params.work_reduction``, rounded, and at least 1: the reduced
    face is then within two thirds and one and a half times the reference, where the defaults were
    chosen (the literal method always reads the photos' own pixels).
    """
    return max(1, round(scale / params.work_reduction))


def field_factor(scale: float) -> float:
    """How many of a photo's pixels make a pixel of the valley fields: they are read where the face
    is the reference's size (area average by an integer factor; a smaller face scaled up to it)."""
    return float(max(1, round(scale))) if scale >= 1.0 else scale


class ReducedMap:
    """A thin-plate map between photos reduced by ``factor``, in the reduced photos' pixels."""

    def __init__(self, tps: ThinPlateSpline, factor: int) -> None:
        self.tps, self.factor, self.control = tps, factor, tps.control

    def __call__(self, points: np.ndarray) -> np.ndarray:
        """Reduced pixels of the neutral to reduced pixels of the expression, ``(N, 2)``."""
        g, c = float(self.factor), (self.factor - 1) / 2.0
        return (self.tps(np.asarray(points, dtype=np.float64) * g + c) - c) / g


def reduce_image(image: np.ndarray, g: int) -> np.ndarray:
    """``image`` averaged over ``g x g`` blocks, its last rows and columns repeated to a multiple of ``g``."""
    h, w = image.shape[:2]
    ph, pw = -h % g, -w % g
    if ph or pw:
        image = cv2.copyMakeBorder(np.ascontiguousarray(image), 0, ph, 0, pw, cv2.BORDER_REPLICATE)
    return cv2.resize(np.ascontiguousarray(image), ((w + pw) // g, (h + ph) // g), interpolation=cv2.INTER_AREA)


def enlarge_image(image: np.ndarray, g: int, shape: tuple[int, int]) -> np.ndarray:
    """The inverse of :func:`reduce_image`: ``image`` scaled up ``g`` times (bilinear), cropped to ``shape``."""
    h, w = image.shape[:2]
    up = cv2.resize(np.ascontiguousarray(image), (w * g, h * g), interpolation=cv2.INTER_LINEAR)
    return up if up.shape[:2] == tuple(shape) else np.ascontiguousarray(up[: shape[0], : shape[1]])


def reduced_inputs(inputs: Inputs, g: int) -> Inputs:
    """``inputs`` with both photos, the mask, the ``nz`` map and the base reduced ``g`` times
    (:func:`reduce_image`) and the landmarks in the reduced photos' pixels."""
    c = (g - 1) / 2.0
    return replace(
        inputs,
        neutral=reduce_image(inputs.neutral, g),
        expression=reduce_image(inputs.expression, g),
        points_neutral=(inputs.points_neutral - c) / g,
        points_expression=(inputs.points_expression - c) / g,
        user_mask=None if inputs.user_mask is None else reduce_image(inputs.user_mask, g),
        nz=inputs.nz if isinstance(inputs.nz, float) else reduce_image(inputs.nz, g),
        base=None if inputs.base is None else reduce_image(inputs.base, g),
    )


def enlarge_map(map_x: np.ndarray, map_y: np.ndarray, g: int, shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """A map between photos reduced ``g`` times at the photos' ``shape``, in their pixels."""
    c = np.float32((g - 1) / 2.0)
    return tuple(enlarge_image(m * np.float32(g) + c, g, shape) for m in (map_x, map_y))  # type: ignore[return-value]


def enlarge_normals(normals: np.ndarray, g: int, shape: tuple[int, int]) -> np.ndarray:
    """Normals computed on photos reduced ``g`` times, at the photos' ``shape``: scaled up
    (:func:`enlarge_image`), z again from x and y, so that every normal is unit."""
    out = enlarge_image(normals, g, shape)

    def block(r0: int, r1: int) -> None:
        o = out[r0:r1]
        x, y = o[..., 0], o[..., 1]
        z = np.float32(1.0) - x * x
        z -= y * y
        np.maximum(z, 0.0, out=z)
        o[..., 2] = np.sqrt(z, out=z)

    for_row_blocks(shape[0], block)
    return out
