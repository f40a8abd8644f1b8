"""Registration and the detail mask: the expression photo mapped onto the neutral by a thin-plate
warp on the landmarks (optionally refined by optical flow), and where details are kept."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ..warp import dense_map, fit_tps, inside, warp_image
from ..warp.refine import refine_map
from ..warp.tps import ThinPlateSpline
from . import masks as _masks
from .inputs import Inputs
from .multiscale import ReducedMap
from .params import RobustParams
from .ratio import chroma_feature, linear_rgb


@dataclass
class Registration:
    """The thin-plate warp and its dense map (neutral pixel -> where to sample the expression).

    Attributes
    ----------
    tps : ThinPlateSpline
        The warp, in the photos' own pixels.
    map_x, map_y : (H, W) float32
        Where each neutral pixel samples the expression photo.
    valid : (H, W) bool
        The map lands inside the expression photo.
    """

    tps: ThinPlateSpline
    map_x: np.ndarray
    map_y: np.ndarray
    valid: np.ndarray


def register(
    points_neutral: np.ndarray,
    points_expression: np.ndarray,
    shape: tuple[int, int],
    expression_shape: tuple[int, ...],
    smoothing: float,
    grid_step: int | None = None,
    factor: int = 1,
) -> Registration:
    """Thin-plate warp from the neutral's landmarks to the expression's, as a dense map of ``shape``.

    Parameters
    ----------
    points_neutral, points_expression : (N, 2) float64
        Corresponding landmarks, in the photos' own pixels.
    shape, expression_shape : tuple
        The (reduced) neutral's and expression's sizes, rows first.
    smoothing : float
        Thin-plate regularisation (0 interpolates).
    grid_step : int, optional
        Spacing of the coarse grid the warp is evaluated on.
    factor : int
        The photos are read reduced by this integer factor
        (:func:`~wrinkles.acquisition.multiscale.reduced_inputs`); the map is the reduced photos'.

    Returns
    -------
    Registration
    """
    tps = fit_tps(points_neutral, points_expression, smoothing=smoothing)
    map_x, map_y = dense_map(tps if factor == 1 else ReducedMap(tps, factor), shape, grid_step)
    return Registration(tps, map_x, map_y, inside(map_x, map_y, (expression_shape[0], expression_shape[1])))


def detail_mask(
    inputs: Inputs, valid: np.ndarray, feather: float | None
) -> tuple[np.ndarray, dict[str, np.ndarray] | None]:
    """Where details are kept (soft 0..1, 0 where the warp left the photo) and the zones, if any."""
    shape = inputs.neutral.shape[:2]
    zones = None
    if inputs.regions:
        from ..landmarks.regions import region_masks

        zones = region_masks(inputs.points_neutral, shape, inputs.regions)
        m = np.maximum.reduce(list(zones.values())).astype(np.float32)
    elif inputs.user_mask is not None:
        m = _masks.feather_mask(inputs.user_mask, feather if feather is not None else 0.01 * min(shape))
    else:
        m = _masks.hull_mask(inputs.points_neutral, shape, feather)
    m *= valid
    return m, zones


def skin_test(inputs: Inputs, reg: Registration, mask: np.ndarray, linear: bool, params: RobustParams) -> np.ndarray:
    """:func:`.masks.skin_mask` of the two photos, registered, at about :data:`.masks.SKIN_WORK_SIZE`
    pixels on the long side, scaled up to the neutral's size; ``mask`` says where the skin's colour is
    taken."""
    h, w = inputs.neutral.shape[:2]
    step = max(1, -(-max(h, w) // _masks.SKIN_WORK_SIZE))
    mx, my = reg.map_x[::step, ::step], reg.map_y[::step, ::step]
    size = (mx.shape[1], mx.shape[0])
    neutral = np.ascontiguousarray(inputs.neutral[..., :3])
    if step > 1:
        neutral = cv2.resize(neutral, size, interpolation=cv2.INTER_AREA)
    expression = warp_image(
        np.ascontiguousarray(inputs.expression[..., :3]), np.ascontiguousarray(mx), np.ascontiguousarray(my)
    )
    keep = _masks.skin_mask(
        linear_rgb(neutral, linear),
        linear_rgb(expression, linear),
        mask[::step, ::step],
        params.skin_distance,
        params.skin_blur,
    )
    return keep if step == 1 else cv2.resize(keep, (w, h), interpolation=cv2.INTER_LINEAR)


def refine_registration(
    inputs: Inputs, reg: Registration, mask: np.ndarray, scale: float
) -> tuple[Registration, np.ndarray]:
    """``reg`` refined by the optical flow of the photos' chromaticity (:func:`.ratio.chroma_feature`,
    :func:`wrinkles.warp.refine.refine_map`) over ``mask``, and the mask less where the refined map
    leaves the expression photo; ``scale``: the face's size over the reference's (the flow runs at
    the reference's resolution)."""
    feature = chroma_feature(inputs.neutral, mask)
    mx, my, _ = refine_map(reg.map_x, reg.map_y, inputs.neutral, inputs.expression, mask, feature, scale)
    refined = Registration(reg.tps, mx, my, reg.valid & inside(mx, my, inputs.expression.shape[:2]))
    return refined, mask * refined.valid
