"""Dense coordinate maps from any point map, evaluated on a coarse grid; image warping.

Convention: a ``coord_map`` is a callable taking ``(N, 2)`` ``(x, y)`` points and returning
``(N, 2)`` points. Maps given to :func:`warp_image` go output -> input: for each output pixel,
where to sample the input image.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import cv2
import numpy as np

CoordMap = Callable[[np.ndarray], np.ndarray]


def default_step(height: int, width: int, n_points: int = 0) -> int:
    """Grid spacing for :func:`dense_map`: about 256 cells along the long side, 4 to 32 pixels, and
    coarser for splines with many control points (at most about 4 million kernel evaluations)."""
    step = max(4, round(max(height, width) / 256))
    if n_points:
        step = max(step, math.ceil(math.sqrt(height * width * n_points / 4e6)))
    return int(min(32, step))


def dense_map(coord_map: CoordMap, shape: tuple[int, int], step: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Evaluate ``coord_map`` at every pixel of an ``(H, W)`` image, through a coarse grid.

    The map is evaluated on nodes ``step`` pixels apart (one node beyond each border) and its
    displacement from the identity is interpolated bilinearly in between. For a smooth warp this is
    exact to a small fraction of a pixel (the tests state how small) and far cheaper than
    evaluating the map at every pixel.

    Returns
    -------
    map_x, map_y : (H, W) float32
        Where each pixel goes under ``coord_map``.
    """
    h, w = int(shape[0]), int(shape[1])
    step = int(step or default_step(h, w, len(getattr(coord_map, "control", ()))))
    gw, gh = math.ceil(w / step) + 2, math.ceil(h / step) + 2
    # Node i sits at (i - 1) * step + (step - 1) / 2: then cv2.resize by `step` (which maps output
    # pixel X to source (X + 0.5) / step - 0.5) interpolates exactly between nodes, and the crop
    # below removes the extra node ring.
    xs = (np.arange(gw) - 1) * step + (step - 1) / 2.0
    ys = (np.arange(gh) - 1) * step + (step - 1) / 2.0
    gx, gy = np.meshgrid(xs, ys)
    nodes = np.stack([gx.ravel(), gy.ravel()], axis=1)
    disp = (np.asarray(coord_map(nodes), dtype=np.float64) - nodes).reshape(gh, gw, 2).astype(np.float32)
    maps = []
    for c, ramp in ((0, np.arange(w, dtype=np.float32)[None, :]), (1, np.arange(h, dtype=np.float32)[:, None])):
        up = cv2.resize(np.ascontiguousarray(disp[..., c]), (gw * step, gh * step), interpolation=cv2.INTER_LINEAR)
        maps.append(np.add(up[step : step + h, step : step + w], ramp))
    return maps[0], maps[1]


def inside(map_x: np.ndarray, map_y: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Where the map lands inside an input image of ``(H, W)`` (bool, the output's shape)."""
    h, w = shape[:2]
    return (map_x >= 0) & (map_x <= w - 1) & (map_y >= 0) & (map_y <= h - 1)


def warp_image(
    image: np.ndarray, map_x: np.ndarray, map_y: np.ndarray, fill: float = 0.0, cubic: bool = False
) -> np.ndarray:
    """Sample ``image`` at ``(map_x, map_y)`` (output -> input map); ``fill`` outside. Bilinear, or
    with ``cubic`` bicubic, which smooths what lies between the pixels less (a pore, a crease's
    wall) and may overshoot next to a sharp edge (below 0 beside black: clip what must be positive)."""
    img = np.ascontiguousarray(image)
    how = cv2.INTER_CUBIC if cubic else cv2.INTER_LINEAR
    return cv2.remap(img, map_x, map_y, how, borderMode=cv2.BORDER_CONSTANT, borderValue=fill)
