"""A registration refined by dense optical flow on chromaticity.

Under a white flash, shading (a crease's walls, the face's shape) scales the three colour channels
alike, so a pixel's chromaticity moves with the skin's texture (freckles, vessels, stubble, the
colour of pores) and not with its creases. After the landmark warp, the optical flow (DIS) from the
neutral photo's chromaticity to the warped expression's measures what the landmarks missed; smoothed
over a few pixels and capped, it is composed into the map.

The feature the flow follows is the caller's (:func:`wrinkles.acquisition.ratio.chroma_feature`:
the log-chromaticity of the code values, projected on the neutral photo's main axis of colour
variation, which shading leaves alone).

Convention: a map ``(map_x, map_y)`` gives, for each neutral pixel, where to sample the expression
photo (``cv2.remap``'s convention), float32 ``(H, W)``.
"""

from __future__ import annotations

from collections.abc import Callable

import cv2
import numpy as np

FLOW_SMOOTHING = 4.0  # sigma (working pixels) of the flow's smoothing, weighted by the mask
MAX_SHIFT = 6.0  # working pixels: a larger correction is capped at this length


def to_bytes(neutral: np.ndarray, warped: np.ndarray, weight: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two feature images ``(H, W)`` stretched alike so the neutral's 1st to 99th percentiles where
    ``weight > 0.5`` span 0 to 255: uint8 images for the flow."""
    sel = weight > 0.5
    lo, hi = np.percentile(neutral[sel] if sel.sum() >= 16 else neutral, (1.0, 99.0))
    k = np.float32(255.0 / max(float(hi - lo), 1e-9))
    return tuple(np.clip((x - np.float32(lo)) * k, 0, 255).astype(np.uint8) for x in (neutral, warped))  # type: ignore[return-value]


def smooth_flow(flow: np.ndarray, weight: np.ndarray, sigma: float, cap: float) -> np.ndarray:
    """``flow`` ``(H, W, 2)`` blurred by ``sigma`` pixels weighted by ``weight`` (0 where the weight is
    nowhere near), each vector capped at length ``cap``."""
    wt = weight.astype(np.float32)
    den = cv2.GaussianBlur(wt, (0, 0), sigma)
    out = np.empty_like(flow)
    for i in range(2):
        num = cv2.GaussianBlur(flow[..., i] * wt, (0, 0), sigma)
        out[..., i] = np.where(den > 1e-3, num / np.maximum(den, 1e-3), 0.0)
    length = np.sqrt((out * out).sum(axis=-1, keepdims=True))
    return out * np.minimum(1.0, cap / np.maximum(length, 1e-6))


def refine_map(
    map_x: np.ndarray,
    map_y: np.ndarray,
    neutral: np.ndarray,
    expression: np.ndarray,
    weight: np.ndarray,
    feature: Callable[[np.ndarray], np.ndarray],
    scale: float = 1.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The map ``(map_x, map_y)`` (neutral pixel -> expression pixel) refined by the optical flow
    of ``feature`` (a photo's pixels ``(h, w, 3)`` to a float32 image ``(h, w)`` that follows the
    skin's texture, not its shading: a chromaticity) between ``neutral`` and ``expression`` (RGB
    photos, any dtype), where ``weight > 0.5`` (the skin).

    ``scale``: the face's size over the reference's; the flow runs at ``1 / round(scale)`` of the
    resolution, so its smoothing and cap are pixels of a reference-sized face. Returns the refined
    map and the correction (``(H, W, 2)`` float32, neutral pixels: where the map was read).
    """
    h, w = map_x.shape
    f = max(1, round(scale))
    size = (max(1, w // f), max(1, h // f))
    if f > 1:
        sx = cv2.resize(map_x, size, interpolation=cv2.INTER_AREA)
        sy = cv2.resize(map_y, size, interpolation=cv2.INTER_AREA)
        wt = cv2.resize(weight.astype(np.float32), size, interpolation=cv2.INTER_AREA)
        small_n = cv2.resize(np.ascontiguousarray(np.asarray(neutral)[..., :3]), size, interpolation=cv2.INTER_AREA)
    else:
        sx, sy, wt, small_n = map_x, map_y, weight.astype(np.float32), np.asarray(neutral)[..., :3]
    # the expression sampled where the map sends each working pixel (a pixel's footprint is f wide)
    expr = np.asarray(expression)[..., :3]
    if f > 1:
        expr = cv2.GaussianBlur(np.ascontiguousarray(expr), (0, 0), 0.5 * f)
    warped = cv2.remap(np.ascontiguousarray(expr), sx, sy, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    g0, g1 = to_bytes(feature(small_n), feature(warped), wt)
    dis = cv2.DISOpticalFlow.create(cv2.DISOPTICAL_FLOW_PRESET_MEDIUM)
    flow = smooth_flow(dis.calc(g0, g1, None), wt, FLOW_SMOOTHING, MAX_SHIFT)
    if f > 1:
        flow = cv2.resize(flow, (w, h), interpolation=cv2.INTER_LINEAR) * np.float32(f)
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    px, py = xx + flow[..., 0], yy + flow[..., 1]
    del xx, yy
    new_x = cv2.remap(map_x, px, py, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    new_y = cv2.remap(map_y, px, py, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    return new_x, new_y, flow
